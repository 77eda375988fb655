// Builds the kernel file named by MCNR_KERNEL once per instruction set (denoise/isa.h), in
// namespaces avx512, avx2 and plain of the namespace this is included in.
#ifndef MCNR_KERNEL
#error "define MCNR_KERNEL as the kernel file to build"
#endif
MCNR_TARGET_REGION("GCC target(\"arch=x86-64-v4\")")
namespace avx512 {
#include MCNR_KERNEL
}  // namespace avx512
MCNR_END_TARGET_REGION
MCNR_TARGET_REGION("GCC target(\"arch=x86-64-v3\")")
namespace avx2 {
#include MCNR_KERNEL
}  // namespace avx2
MCNR_END_TARGET_REGION
namespace plain {
#include MCNR_KERNEL
}  // namespace plain
#undef MCNR_KERNEL
