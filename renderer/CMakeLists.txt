add_library(mcnr_renderer
    animation.cpp
    camera.cpp
    embree_scene.cpp
    gltf_scene.cpp
    integrator.cpp
    lights.cpp
    microfacet.cpp
    node_animation.cpp
    scene.cpp
    scene_json.cpp
    texture.cpp
    wood.cpp
    wood_vbmi.cpp)
target_include_directories(mcnr_renderer PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(mcnr_renderer PUBLIC mcnr_denoise embree glm::glm TBB::tbb nlohmann_json::nlohmann_json
                                    OpenImageIO::OpenImageIO PRIVATE TinyGLTF::TinyGLTF)
# The integrator's loops over light samples vectorise only if floating-point operations may be
# evaluated where their result is then not used (no traps are enabled, so nothing changes), and
# must give the bits of the scalar code: no contraction into FMA on targets that have it.
target_compile_options(mcnr_renderer PRIVATE -fno-trapping-math -ffp-contract=off)
# Only called where the processor has these (wood.cpp asks): the noise's table lookups as byte
# shuffles. The file shares no out-of-line code with the others (wood_noise.h).
set_source_files_properties(wood_vbmi.cpp PROPERTIES COMPILE_OPTIONS
    "-mavx2;-mavx512f;-mavx512vl;-mavx512bw;-mavx512vbmi")
# A pixel's sample sums (152 bytes) are cleared for every pixel: with SSE stores, not the
# generic tuning's rep stos, which takes tens of cycles to start.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(integrator.cpp PROPERTIES COMPILE_OPTIONS
      "-mmemset-strategy=vector_loop:1024:noalign,libcall:-1:noalign")
endif()
