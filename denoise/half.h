// Half floats (IEEE binary16) and bfloat16 for the window's taps, converted in integer and float
// arithmetic so that every build (and clang, which has no _Float16 on x86) gives F16C's bits:
// half to float written once over a 32-bit word type, a scalar (uint32_t) or simd::Ints lanes;
// float to half, rounded to the nearest even as vcvtps2ph does, for a scalar (runs of values
// take F16C where the processor has it). Neither needs subnormal float arithmetic, so a thread
// with denormals-are-zero converts the same.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "denoise/simd.h"

namespace mcnr::half {

inline constexpr uint16_t kInfinity = 0x7c00;

namespace detail {
inline uint32_t asBits(float x) {
    return std::bit_cast<uint32_t>(x);
}
// (A cast between vector types of one size keeps the bits.)
[[gnu::always_inline]] inline simd::Floats asFloat(simd::Ints x) {
    return (simd::Floats)x;
}
[[gnu::always_inline]] inline simd::Ints asBits(simd::Floats x) {
    return (simd::Ints)x;
}
inline float toFloat(uint32_t x) {
    return float(x);
}
[[gnu::always_inline]] inline simd::Floats toFloat(simd::Ints x) {
    return __builtin_convertvector(x, simd::Floats);
}
}  // namespace detail

// Float to half bits. A finite float beyond the half range gives +-kInfinity, so the caller can
// tell; NaN gives a NaN.
inline uint16_t fromFloat(float f) {
    uint32_t x = std::bit_cast<uint32_t>(f);
    const uint32_t sign = (x >> 16) & 0x8000;
    x &= 0x7fffffff;
    uint32_t h;
    if (x >= 0x47800000) {
        h = x > 0x7f800000 ? 0x7e00 : kInfinity;
    } else if (x < 0x38800000) {
        // Below the normal range: adding 0.5 puts the half's subnormal bits at the bottom of the
        // float's mantissa, rounded by the float addition itself (to the nearest even).
        h = std::bit_cast<uint32_t>(std::bit_cast<float>(x) + 0.5f) - 0x3f000000;
    } else {
        // Normal halves: rebias the exponent (-112) and round the 13 bits dropped to the
        // nearest even.
        h = (x + 0xc8000fffu + ((x >> 13) & 1)) >> 13;
    }
    return uint16_t(h | sign);
}

// Half bits (the low 16 bits of each word, the others zero) to float bits, exactly, for finite
// halves: the subnormals through an exact integer-to-float conversion.
template <class Word>
[[gnu::always_inline]] inline Word toFloatBits(Word h) {
    using detail::asBits;
    using detail::toFloat;
    const Word magnitude = h & 0x7fff, sign = (h & 0x8000) << 16;
    const Word normal = (magnitude << 13) + (112 << 23);
    const Word subnormal = asBits(toFloat(magnitude) * 0x1p-24f);
    return (magnitude < 0x0400 ? subnormal : normal) | sign;
}

inline float toFloat(uint16_t h) {
    return std::bit_cast<float>(toFloatBits(uint32_t(h)));
}
inline bool finite(uint16_t h) {
    return (h & kInfinity) != kInfinity;
}

// n floats to halves and back, as fromFloat and toFloat do, by F16C where the processor has
// it (its rounding is the same; a NaN's payload may differ).
void fromFloats(const float* in, uint16_t* out, size_t n);
void toFloats(const uint16_t* in, float* out, size_t n);

// simd::kLanes halves from p, as floats (finite halves).
[[gnu::always_inline]] inline simd::Floats loadHalves(const uint16_t* p) {
    using Halves = uint16_t __attribute__((vector_size(2 * simd::kLanes)));
    Halves v;
    std::memcpy(&v, p, sizeof v);
    return detail::asFloat(toFloatBits(__builtin_convertvector(v, simd::Ints)));
}

// bfloat16: a float's upper 16 bits, rounded to the nearest even (finite inputs); back to a
// float it is those bits above 16 zeros (tapDepth). Its full exponent range keeps any depth;
// its 8 significant bits (within 2^-8 of the depth) use a fifth of the depth test's 2% at worst.
inline uint16_t bfloatFromFloat(float x) {
    const uint32_t b = std::bit_cast<uint32_t>(x);
    return uint16_t((b + 0x7fffu + ((b >> 16) & 1u)) >> 16);
}

}  // namespace mcnr::half
