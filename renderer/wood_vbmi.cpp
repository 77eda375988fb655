// Perlin noise and the wood's colour in the lanes of an AVX-512 VBMI register (this file is
// built for it: see CMakeLists.txt), where the permutation lookups, which AVX2 does one lane at
// a time, are byte shuffles of the table held in registers.
#include <immintrin.h>

#include <cstring>

#include "renderer/wood_noise.h"

namespace mcnr {
namespace {

constexpr int kLanes = 8;

// Eight float lanes, for noiseAt.
struct VbmiLanes {
    using Float = float __attribute__((vector_size(4 * kLanes)));
    using Int = int32_t __attribute__((vector_size(4 * kLanes)));
    static_assert(sizeof(Float) == sizeof(__m256));
    __m512i table[4];  // the 256 permutation bytes, 64 to a register

    VbmiLanes() {
        for (int i = 0; i < 4; ++i) table[i] = _mm512_loadu_si512(kPermutation.data() + 64 * i);
    }
    [[gnu::always_inline]] static Float floor(Float x) { return Float(_mm256_floor_ps(__m256(x))); }
    [[gnu::always_inline]] static Float abs(Float x) {
        return Float(Int(x) & 0x7fffffff);  // fabs: the sign bit cleared
    }
    [[gnu::always_inline]] static Float sqrt(Float x) { return Float(_mm256_sqrt_ps(__m256(x))); }
    // glm::clamp: MAXPS(a, b) is a > b ? a : b, MINPS(a, b) a < b ? a : b, so glm's
    // max(x, lo) = x < lo ? lo : x and min(x, hi) = hi < x ? hi : x.
    [[gnu::always_inline]] static Float clamp(Float x, float lo, float hi) {
        const __m256 atLeastLo = _mm256_max_ps(_mm256_set1_ps(lo), __m256(x));
        return Float(_mm256_min_ps(_mm256_set1_ps(hi), atLeastLo));
    }
    template <int n>
    [[gnu::always_inline]] void noise(const Float (&x)[n], const Float (&y)[n], const Float (&z)[n],
                                      Float (&noise)[n]) const {
        for (int i = 0; i < n; ++i) noise[i] = noiseAt(*this, x[i], y[i], z[i]);
    }
    [[gnu::always_inline]] static Int toInt(Float x) {
        return __builtin_convertvector(x, Int);  // truncates, as int(float) does
    }
    // kPermutation[i & 255] in each 32-bit lane: the low byte of the lane picks from the
    // first or second 128 table bytes by its bit 7; the lane's other bytes are cleared.
    [[gnu::always_inline]] Int perm(Int i) const {
        // Widened with undefined upper lanes (dropped at the end).
        const __m512i index = _mm512_castsi256_si512(__m256i(i));
        constexpr __mmask64 kLowBytes = 0x1111111111111111ull;
        const __m512i low = _mm512_maskz_permutex2var_epi8(kLowBytes, table[0], index, table[1]);
        const __m512i high = _mm512_maskz_permutex2var_epi8(kLowBytes, table[2], index, table[3]);
        const __mmask64 fromHigh = _mm512_test_epi8_mask(index, _mm512_set1_epi8(char(0x80)));
        using Wide = int32_t __attribute__((vector_size(8 * kLanes)));
        const Wide found = Wide(_mm512_mask_blend_epi8(fromHigh, low, high));
        return __builtin_shufflevector(found, found, 0, 1, 2, 3, 4, 5, 6, 7);
    }
};

}  // namespace

void noiseAtPointsVbmi(const float* px, const float* py, const float* pz, float* noise) {
    using Float = VbmiLanes::Float;
    Float x, y, z;
    std::memcpy(&x, px, sizeof x);
    std::memcpy(&y, py, sizeof y);
    std::memcpy(&z, pz, sizeof z);
    const Float n = noiseAt(VbmiLanes{}, x, y, z);
    std::memcpy(noise, &n, sizeof n);
}

void woodColorsVbmi(const WoodParams& wood, const float* px, const float* py, const float* pz,
                    float* r, float* g, float* b) {
    using Float = VbmiLanes::Float;
    Float x, y, z, rgb[3];
    std::memcpy(&x, px, sizeof x);
    std::memcpy(&y, py, sizeof y);
    std::memcpy(&z, pz, sizeof z);
    woodColorAt(VbmiLanes{}, wood, x, y, z, rgb);
    std::memcpy(r, &rgb[0], sizeof x);
    std::memcpy(g, &rgb[1], sizeof x);
    std::memcpy(b, &rgb[2], sizeof x);
}

}  // namespace mcnr
