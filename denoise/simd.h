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

[[gnu::always_inline]] inline Floats load(const float* p) {
    Floats v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
[[gnu::always_inline]] inline Ints loadInts(const uint32_t* p) {
    Ints v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
[[gnu::always_inline]] inline void store(float* p, Floats v) {
    std::memcpy(p, &v, sizeof v);
}
[[gnu::always_inline]] inline Floats broadcast(float x) {
    return Floats{} + x;
}
[[gnu::always_inline]] inline Floats select(Mask m, Floats a, Floats b) {
    return m ? a : b;
}
[[gnu::always_inline]] inline Ints select(Mask m, Ints a, Ints b) {
    return m ? a : b;
}
[[gnu::always_inline]] inline Floats min(Floats a, Floats b) {
    return a < b ? a : b;
}
[[gnu::always_inline]] inline Floats max(Floats a, Floats b) {
    return a > b ? a : b;
}
[[gnu::always_inline]] inline Floats abs(Floats a) {
    return a < 0.0f ? -a : a;
}
[[gnu::always_inline]] inline Floats sqrt(Floats a) {
    Floats r;
    for (int l = 0; l < kLanes; ++l) r[l] = __builtin_sqrtf(a[l]);  // one vsqrtps
    return r;
}
// For |a| < 2^31.
[[gnu::always_inline]] inline Floats floor(Floats a) {
    const Floats t = __builtin_convertvector(__builtin_convertvector(a, Ints), Floats);
    return t > a ? t - 1.0f : t;
}
[[gnu::always_inline]] inline bool any(Mask m) {
    Ints folded = m;
    int32_t r = 0;
    for (int l = 0; l < kLanes; ++l) r |= folded[l];
    return r != 0;
}

// exp(-x) for x >= 0 (+inf included), to about 1e-4: 2^t as 2^floor(t) (the exponent bits)
// times a cubic in the fraction. Edge-stopping weights need a smooth fall, not libm's last bit.
[[gnu::always_inline]] inline Floats negativeExp(Floats x) {
    const Floats t = max(x * -1.44269504f, broadcast(-126.0f));
    const Floats whole = floor(t), fraction = t - whole;
    const Floats power =
        1.0f + fraction * (0.695556856f + fraction * (0.226173572f + fraction * 0.0781455737f));
    const Ints bits = __builtin_convertvector(whole + 127.0f, Ints) << 23;
    Floats scale;
    std::memcpy(&scale, &bits, sizeof scale);
    return scale * power;
}

}  // namespace mcnr::simd
