include(Catch)

add_executable(mcnr_tests
    main.cpp
    test_animation.cpp
    test_block_mask.cpp
    test_bench.cpp
    test_camera.cpp
    test_chunk.cpp
    test_composition.cpp
    test_denoise_files.cpp
    test_denoiser.cpp
    test_denoiser_quality.cpp
    test_determinism.cpp
    test_exr.cpp
    test_frame_writer.cpp
    test_gltf.cpp
    test_half.cpp
    test_kernel.cpp
    test_metrics.cpp
    test_progress.cpp
    test_microfacet.cpp
    test_nonfinite.cpp
    test_reference.cpp
    reference_spatial_filter.cpp
    test_sampler.cpp
    test_scene_json.cpp
    test_spatial_filter.cpp
    test_shots.cpp
    test_supersample.cpp
    test_sphere_light.cpp
    test_wood.cpp)
target_link_libraries(mcnr_tests PRIVATE mcnr_tools Catch2::Catch2)
# test_half.cpp and test_spatial_filter.cpp work in denoise/simd.h's lanes, as denoise/CMakeLists.txt says: no -Wpsabi.
set_source_files_properties(test_half.cpp test_spatial_filter.cpp PROPERTIES COMPILE_OPTIONS -Wno-psabi)
target_compile_definitions(mcnr_tests PRIVATE MCNR_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                              MCNR_EXE="$<TARGET_FILE:mcnr>")
add_dependencies(mcnr_tests mcnr)
catch_discover_tests(mcnr_tests)

# Bit-identical frames in two output folders, for the shell tests of chunks and resume.
add_executable(mcnr_same_pixels same_pixels.cpp)
target_link_libraries(mcnr_same_pixels PRIVATE OpenImageIO::OpenImageIO)

# The executable's handling of bad input: one line, exit status 2, nothing written.
add_test(NAME cli_bad_input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_input.sh $<TARGET_FILE:mcnr>
                                    ${CMAKE_SOURCE_DIR})

# The command line as a person meets it: --version, help, typos, frame lists, -o, -D, progress.
add_test(NAME cli_usage COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_usage.sh $<TARGET_FILE:mcnr>
                                ${CMAKE_SOURCE_DIR})

# report.html in headless Chromium (skipped where it is not installed).
add_test(NAME report_browser COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report_browser.sh
                                     $<TARGET_FILE:mcnr> ${CMAKE_SOURCE_DIR})
set_tests_properties(report_browser PROPERTIES SKIP_RETURN_CODE 77)
# One writer per output folder, and a killed run's temporaries removed by the next.
add_test(NAME cli_output_dir COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_output_dir.sh $<TARGET_FILE:mcnr>
                                     ${CMAKE_SOURCE_DIR})
# Chunks (with their halos) and a killed, resumed run give one run's pixels and metrics.
add_test(NAME cli_chunks_resume COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_chunks_resume.sh $<TARGET_FILE:mcnr>
                                        ${CMAKE_SOURCE_DIR} $<TARGET_FILE:mcnr_same_pixels>)
# The EXRs as oiiotool, idiff and Blender see them (Blender's check is skipped without it).
add_test(NAME exr_tools COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/exr_tools.sh $<TARGET_FILE:mcnr>
                                ${CMAKE_SOURCE_DIR})
add_test(NAME exr_blender COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/blender_check.sh $<TARGET_FILE:mcnr>
                                  ${CMAKE_SOURCE_DIR})
set_tests_properties(exr_blender PROPERTIES SKIP_RETURN_CODE 77)
# The shell tests are the longest (cli_bad_input runs every command, a few of them on the full
# paper-gray): ctest -j starts them first, also in a fresh tree that has no timings yet.
set_tests_properties(cli_bad_input PROPERTIES COST 1000)
set_tests_properties(cli_chunks_resume cli_output_dir PROPERTIES COST 100)
