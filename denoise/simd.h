// kLanes float lanes as one value, for kernels written once over the lanes (GCC's vector
// extensions): with GCC 16 lanes, one AVX-512 register, two AVX2 ones, four SSE ones, as the
// function that uses them is compiled (denoise/isa.h). Comparisons give masks (all bits set where
// true) that select() takes. Only what the kernels use is here.
#pragma once

#include <cstdint>
#include <cstring>

// Every function here is inlined into its caller's build: none is an ABI boundary, so GCC's
// -Wpsabi note (64-byte vector returns depend on AVX-512) does not apply; files that include
// this are compiled with -Wno-psabi (denoise/CMakeLists.txt).
namespace mcnr::simd {

#if defined(__clang__)
// clang (14) refuses 64-byte vector arguments and returns in a function built without AVX-512,
// inlined or not, which the plain build is: a clang build (the sanitizer tree) works 4 lanes
// wide, SSE's. The kernels are written over kLanes, so they are the same code either way.
inline constexpr int kLanes = 4;
#else
inline constexpr int kLanes = 16;
#endif
using Floats = float __attribute__((vector_size(4 * kLanes)));
using Ints = int32_t __attribute__((vector_size(4 * kLanes)));
using Mask = Ints;

// The operations, here for code built for the default target; each instruction set's region
// includes them again in its own `simd` namespace (denoise/isa.h), so that they are built with
// the region's target: inlined from here, GCC 12 built some selects of the AVX-512 tile kernel
// lane by lane.
#include "denoise/simd_ops.inc"

}  // namespace mcnr::simd
