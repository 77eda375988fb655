// Builds the kernel file named by MCNR_KERNEL once per instruction set (denoise/isa.h), in
// namespaces avx512, avx2 and plain of the namespace this is included in, each with its own
// build of denoise/simd.h's operations.
#ifndef MCNR_KERNEL
#error "define MCNR_KERNEL as the kernel file to build"
#endif
MCNR_TARGET_REGION("GCC target(\"arch=x86-64-v4\")")
namespace avx512 {
namespace simd {
using namespace ::mcnr::simd;
#include "denoise/simd_ops.inc"
}  // namespace simd
#include MCNR_KERNEL
}  // namespace avx512
MCNR_END_TARGET_REGION
MCNR_TARGET_REGION("GCC target(\"arch=x86-64-v3\")")
namespace avx2 {
namespace simd {
using namespace ::mcnr::simd;
#include "denoise/simd_ops.inc"
}  // namespace simd
#include MCNR_KERNEL
}  // namespace avx2
MCNR_END_TARGET_REGION
namespace plain {
namespace simd {
using namespace ::mcnr::simd;
#include "denoise/simd_ops.inc"
}  // namespace simd
#include MCNR_KERNEL
}  // namespace plain
#undef MCNR_KERNEL
