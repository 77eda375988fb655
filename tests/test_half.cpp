// The window's half floats and bfloat16 depths (denoise/half.h) against closed forms: every
// half exactly, float to half rounded to the nearest even at every tie, the lanes as the
// scalars, and F16C's conversions where the processor has them.
#include <bit>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "denoise/half.h"
#include "denoise/predict_detail.h"

using namespace mcnr;

namespace {

// The value of half bits h, from the format's definition.
double halfValue(uint16_t h) {
    const int e = (h >> 10) & 0x1f, m = h & 0x3ff;
    const double v = e == 0 ? std::ldexp(double(m), -24) : std::ldexp(double(1024 + m), e - 25);
    return h & 0x8000 ? -v : v;
}

bool finiteHalf(uint16_t h) {
    return ((h >> 10) & 0x1f) != 0x1f;
}

// The finite halves in order of value, from -65504 to 65504 (-0 and +0 both).
std::vector<uint16_t> orderedHalves() {
    std::vector<uint16_t> out;
    for (int h = 0x7bff; h >= 0x0000; --h) out.push_back(uint16_t(0x8000 | h));
    for (int h = 0x0000; h <= 0x7bff; ++h) out.push_back(uint16_t(h));
    return out;
}

#if defined(__x86_64__)
__attribute__((target("avx,f16c"))) uint16_t f16cFromFloat(float x) {
    return uint16_t(_mm_extract_epi16(_mm_cvtps_ph(_mm_set1_ps(x), _MM_FROUND_TO_NEAREST_INT), 0));
}
__attribute__((target("avx,f16c"))) float f16cToFloat(uint16_t h) {
    return _mm_cvtss_f32(_mm_cvtph_ps(_mm_set1_epi16(short(h))));
}
#endif

}  // namespace

TEST_CASE("every finite half converts to its exact value and back", "[half]") {
    int bad = 0;
    for (uint16_t h : orderedHalves()) {
        const float f = half::toFloat(h);
        if (double(f) != halfValue(h) || std::signbit(f) != bool(h & 0x8000) ||
            half::fromFloat(f) != h)
            ++bad;
    }
    CHECK(bad == 0);
}

TEST_CASE("float to half rounds to the nearest half, ties to the even one", "[half]") {
    const std::vector<uint16_t> halves = orderedHalves();
    int bad = 0;
    for (size_t i = 0; i + 1 < halves.size(); ++i) {
        const uint16_t lo = halves[i], hi = halves[i + 1];
        if (lo == 0x8000) continue;  // -0 and +0: no midpoint
        const double a = halfValue(lo), b = halfValue(hi), mid = 0.5 * (a + b);
        const float tie = float(mid);  // exact: a half's midpoint has 12 significant bits
        REQUIRE(double(tie) == mid);
        const uint16_t even = (lo & 1) == 0 ? lo : hi;
        if (half::fromFloat(tie) != even) ++bad;
        // Just either side of the tie.
        if (half::fromFloat(std::nextafter(tie, float(a))) != lo) ++bad;
        if (half::fromFloat(std::nextafter(tie, float(b))) != hi) ++bad;
    }
    CHECK(bad == 0);
    // Beyond the range: infinity (a finite float the half cannot hold), NaN stays NaN.
    CHECK(half::fromFloat(65519.99f) == 0x7bff);
    CHECK(half::fromFloat(65520.0f) == half::kInfinity);
    CHECK(half::fromFloat(-1e30f) == (0x8000 | half::kInfinity));
    CHECK(half::fromFloat(INFINITY) == half::kInfinity);
    CHECK(!half::finite(half::fromFloat(std::nanf(""))));
    CHECK((half::fromFloat(std::nanf("")) & 0x3ff) != 0);
    CHECK(half::finite(half::fromFloat(65504.0f)));
    // Below the smallest subnormal's half: zero, with the sign.
    CHECK(half::fromFloat(std::ldexp(1.0f, -25)) == 0x0000);
    CHECK(half::fromFloat(std::nextafter(std::ldexp(1.0f, -25), 1.0f)) == 0x0001);
    CHECK(half::fromFloat(-1e-30f) == 0x8000);
    CHECK(half::fromFloat(1e-40f) == 0x0000);  // a float subnormal
}

TEST_CASE("the half lanes convert to float as the scalars do", "[half]") {
    const std::vector<uint16_t> halves = orderedHalves();
    int bad = 0;
    for (size_t i = 0; i + simd::kLanes <= halves.size(); i += simd::kLanes) {
        const simd::Floats v = half::loadHalves(&halves[i]);
        for (int l = 0; l < simd::kLanes; ++l)
            if (std::bit_cast<uint32_t>(v[l]) !=
                std::bit_cast<uint32_t>(half::toFloat(halves[i + size_t(l)])))
                ++bad;
    }
    CHECK(bad == 0);
}

#if defined(__x86_64__)
TEST_CASE("the half conversions agree with F16C's", "[half]") {
    if (!__builtin_cpu_supports("avx2")) {  // every AVX2 processor has F16C
        WARN("no F16C here: not compared");
        return;
    }
    int bad = 0;
    for (uint16_t h : orderedHalves())
        if (std::bit_cast<uint32_t>(half::toFloat(h)) != std::bit_cast<uint32_t>(f16cToFloat(h)))
            ++bad;
    std::mt19937 rng(16);
    std::uniform_int_distribution<uint32_t> bits;
    for (int n = 0; n < 1000000; ++n) {
        const float x = std::bit_cast<float>(bits(rng));
        if (!std::isfinite(x)) continue;
        if (half::fromFloat(x) != f16cFromFloat(x) && finiteHalf(f16cFromFloat(x))) ++bad;
        // Where F16C overflows to infinity, so does the conversion.
        if (!finiteHalf(f16cFromFloat(x)) && half::finite(half::fromFloat(x))) ++bad;
    }
    CHECK(bad == 0);
}
#endif

TEST_CASE("a tap's bfloat16 depth is within 2^-8 of the depth, ties to even", "[half]") {
    std::mt19937 rng(17);
    std::uniform_real_distribution<float> mantissa(1.0f, 2.0f);
    std::uniform_int_distribution<int> exponent(-40, 60);
    double worst = 0.0;
    for (int n = 0; n < 100000; ++n) {
        const float z = std::ldexp(mantissa(rng), exponent(rng));
        TapValues t;
        t.v[kTapDepth] = half::bfloatFromFloat(z);
        worst = std::max(worst, std::fabs(double(detail::tapDepth(t)) - z) / z);
    }
    CHECK(worst <= std::ldexp(1.0, -8));
    CHECK(worst > std::ldexp(1.0, -9));  // it does round, not only truncate
    TapValues t;
    t.v[kTapDepth] = half::bfloatFromFloat(1.0f + std::ldexp(1.0f, -8));  // a tie: to 1
    CHECK(detail::tapDepth(t) == 1.0f);
    t.v[kTapDepth] = half::bfloatFromFloat(1.0f + 3.0f * std::ldexp(1.0f, -8));  // to even above
    CHECK(detail::tapDepth(t) == 1.0f + std::ldexp(1.0f, -6));
}

TEST_CASE("runs of halves convert as one half at a time does, the tail too", "[half]") {
    std::mt19937 rng(18);
    std::uniform_real_distribution<float> mantissa(1.0f, 2.0f);
    std::uniform_int_distribution<int> exponent(-30, 17);
    for (size_t n : {size_t(0), size_t(1), size_t(7), size_t(8), size_t(16), size_t(1000003)}) {
        std::vector<float> in(n), back(n);
        for (size_t i = 0; i < n; ++i)
            in[i] = std::ldexp(mantissa(rng), exponent(rng)) * (i % 3 == 0 ? -1.0f : 1.0f);
        if (n > 1) in[1] = 1e6f;  // beyond the range: infinity
        std::vector<uint16_t> out(n);
        half::fromFloats(in.data(), out.data(), n);
        half::toFloats(out.data(), back.data(), n);
        int bad = 0;
        for (size_t i = 0; i < n; ++i) {
            bad += out[i] != half::fromFloat(in[i]);
            if (half::finite(out[i])) bad += back[i] != half::toFloat(out[i]);
        }
        CHECK(bad == 0);
    }
}
