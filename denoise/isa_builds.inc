// Builds the kernel file named by MCNR_KERNEL once per instruction set (denoise/isa.h), in
// namespaces avx512, avx2 and plain of the namespace this is included in, each with its own
// build of denoise/simd.h's operations. MCNR_ISA_LEVEL tells the kernel which intrinsics it
// may name (4: AVX-512, 3: AVX2, 0: none; GCC does not define __AVX512F__ in a C++ target
// region, and clang, which ignores the regions, builds the plain code in all three).
#ifndef MCNR_KERNEL
#error "define MCNR_KERNEL as the kernel file to build"
#endif
#if defined(__GNUC__) && !defined(__clang__)
#define MCNR_REGION_LEVEL(level) level
#else
#define MCNR_REGION_LEVEL(level) 0
#endif
MCNR_TARGET_REGION("GCC target(\"arch=x86-64-v4\")")
#define MCNR_ISA_LEVEL MCNR_REGION_LEVEL(4)
namespace avx512 {
namespace simd {
using namespace ::mcnr::simd;
#include "denoise/simd_ops.inc"
}  // namespace simd
#include MCNR_KERNEL
}  // namespace avx512
#undef MCNR_ISA_LEVEL
MCNR_END_TARGET_REGION
MCNR_TARGET_REGION("GCC target(\"arch=x86-64-v3\")")
#define MCNR_ISA_LEVEL MCNR_REGION_LEVEL(3)
namespace avx2 {
namespace simd {
using namespace ::mcnr::simd;
#include "denoise/simd_ops.inc"
}  // namespace simd
#include MCNR_KERNEL
}  // namespace avx2
#undef MCNR_ISA_LEVEL
MCNR_END_TARGET_REGION
#define MCNR_ISA_LEVEL 0
namespace plain {
namespace simd {
using namespace ::mcnr::simd;
#include "denoise/simd_ops.inc"
}  // namespace simd
#include MCNR_KERNEL
}  // namespace plain
#undef MCNR_ISA_LEVEL
#undef MCNR_REGION_LEVEL
#undef MCNR_KERNEL
