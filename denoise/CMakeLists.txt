# The paper's algorithm as a library; it knows nothing of Embree, OpenImageIO or the renderer.
add_library(mcnr_denoise denoiser.cpp frame.cpp half.cpp isa.cpp motion.cpp noise_estimate.cpp predict.cpp shadow_filter.cpp
                         spatial_filter.cpp supersample.cpp)
target_include_directories(mcnr_denoise PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(mcnr_denoise PUBLIC glm::glm TBB::tbb)
# shadow_filter.cpp has AVX-512, AVX2 and AVX clones that must give the same bits: no fused
# multiply-add there. predict.cpp's tile kernel (tile_kernel.inc) is built once per instruction set
# too, and the builds may differ from each other by rounding (a processor always runs the same
# one): FMA is welcome.
set_source_files_properties(shadow_filter.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
set_source_files_properties(predict.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=fast;-g;-Wno-psabi")
# The vectorised kernels (denoise/simd.h) pass 64-byte vectors between always-inlined functions
# inside each build of a kernel (denoise/isa.h); GCC's -Wpsabi note about their ABI without AVX-512 concerns
# calls across object files, of which there are none.
set_source_files_properties(spatial_filter.cpp noise_estimate.cpp half.cpp PROPERTIES COMPILE_OPTIONS "-Wno-psabi;-g")

