# mcnr's version, from project(VERSION): #include "tools/version.h".
configure_file(version.h.in ${CMAKE_BINARY_DIR}/generated/tools/version.h @ONLY)

# What the executables share: file formats, options, progress.
add_library(mcnr_tools bench.cpp bench_command.cpp chunk.cpp cli_help.cpp compare_command.cpp cryptomatte.cpp denoise_command.cpp frame_io.cpp frame_writer.cpp gather_command.cpp memory.cpp metrics.cpp output_dir.cpp output_folder.cpp pipeline.cpp progress.cpp
                       reference_command.cpp render_command.cpp render_options.cpp report.cpp resume.cpp run_command.cpp run_summary.cpp
                       svg_plot.cpp)
target_include_directories(mcnr_tools PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_compile_definitions(mcnr_tools PRIVATE MCNR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# Where `cmake --install` puts the scenes: the default scene of an installed mcnr.
set_source_files_properties(render_options.cpp PROPERTIES COMPILE_DEFINITIONS
                            MCNR_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/mcnr")
target_link_libraries(mcnr_tools PUBLIC mcnr_renderer OpenImageIO::OpenImageIO CLI11::CLI11
                                        nlohmann_json::nlohmann_json)

add_executable(mcnr main.cpp)
target_link_libraries(mcnr PRIVATE mcnr_tools)

if(MCNR_BUILD_BENCHMARKS)
  # Renderer throughput against Embree's ray-cast floor (Google Benchmark).
  add_executable(mcnr_bench bench_render.cpp)
  target_link_libraries(mcnr_bench PRIVATE mcnr_tools benchmark::benchmark)
  target_compile_definitions(mcnr_bench PRIVATE MCNR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

  # Denoiser milliseconds per frame (Google Benchmark).
  add_executable(mcnr_bench_denoise bench_denoise.cpp bench_push_floor.cpp)
  target_link_libraries(mcnr_bench_denoise PRIVATE mcnr_renderer benchmark::benchmark)
  target_include_directories(mcnr_bench_denoise PRIVATE ${CMAKE_SOURCE_DIR})
  target_compile_definitions(mcnr_bench_denoise PRIVATE MCNR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  # Its kernel-arithmetic floor multiplies and adds without FMA, as the denoiser does.
  set_source_files_properties(bench_denoise.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
endif()

# The stages of rendering one scene, timed (the glTF scale measurement, docs/bench/).
add_executable(mcnr_scene_timing scene_timing.cpp)
target_link_libraries(mcnr_scene_timing PRIVATE mcnr_renderer)
