#include "wood.h"

#include <xmmintrin.h>

#include <algorithm>
#include <cmath>

#include "renderer/wood_noise.h"

namespace mcnr {
namespace {

// One float lane, for noiseAt and woodColorAt.
struct ScalarLanes {
    using Float = float;
    using Int = int;
    static Float floor(Float x) { return std::floor(x); }
    static Int toInt(Float x) { return Int(x); }
    static Int perm(Int i) { return kPermutation32[i & 255]; }
    static Float abs(Float x) { return std::fabs(x); }
    static Float sqrt(Float x) { return std::sqrt(x); }
    static Float clamp(Float x, float lo, float hi);
    // The noise at n <= kNoiseLanes points, together.
    template <int n>
    static void noise(const Float (&x)[n], const Float (&y)[n], const Float (&z)[n],
                      Float (&noise)[n]);
};

// Noise at kNoiseLanes points at once, the same bits as perlinNoise at each: the wood's
// turbulence octaves and grain in one go, 8 lanes with AVX-512 VBMI or AVX2 (no FMA: see the
// CMake file).
constexpr int kNoiseLanes = 8;  // as noiseAtPointsVbmi takes them
struct NoisePoints {
    float x[kNoiseLanes]{}, y[kNoiseLanes]{}, z[kNoiseLanes]{};
    void set(int lane, const glm::vec3& p) {
        x[lane] = p.x;
        y[lane] = p.y;
        z[lane] = p.z;
    }
};

__attribute__((target_clones("avx2", "default"))) void noiseAtPointsAuto(
    const NoisePoints& points, float (&noise)[kNoiseLanes]) {
    for (int i = 0; i < kNoiseLanes; ++i)
        noise[i] = noiseAt(ScalarLanes{}, points.x[i], points.y[i], points.z[i]);
}

// The VBMI lanes where the processor has them (the same bits either way): the auto-vectorised
// loop looks the permutation up one lane at a time.
void noiseAtPoints(const NoisePoints& points, float (&noise)[kNoiseLanes]) {
    static_assert(kNoiseLanes == kVbmiLanes);
    if (hasVbmi())
        noiseAtPointsVbmi(points.x, points.y, points.z, noise);
    else
        noiseAtPointsAuto(points, noise);
}

// glm::clamp for a float, always without branches: the wood's rings put the clamp's outcome
// at random, and the compiler branches on it. MAXSS(a, b) is a > b ? a : b and MINSS(a, b)
// a < b ? a : b, so this is glm's max(x, lo) = x < lo ? lo : x and min(x, hi) = hi < x ? hi : x,
// NaN and signed zeros included.
inline float ScalarLanes::clamp(float x, float lo, float hi) {
    const __m128 atLeastLo = _mm_max_ss(_mm_set_ss(lo), _mm_set_ss(x));
    return _mm_cvtss_f32(_mm_min_ss(_mm_set_ss(hi), atLeastLo));
}

template <int n>
void ScalarLanes::noise(const float (&x)[n], const float (&y)[n], const float (&z)[n],
                        float (&noise)[n]) {
    static_assert(n <= kNoiseLanes);
    NoisePoints points;
    for (int i = 0; i < n; ++i) points.set(i, {x[i], y[i], z[i]});
    float all[kNoiseLanes];
    noiseAtPoints(points, all);
    for (int i = 0; i < n; ++i) noise[i] = all[i];
}

WoodParams woodParams(const WoodTexture& wood) {
    WoodParams p;
    p.ringFrequency = wood.ringFrequency;
    p.turbulence = wood.turbulence;
    p.noiseScale = wood.noiseScale;
    p.grain = wood.grain;
    for (int c = 0; c < 3; ++c) {
        p.light[c] = wood.lightColor[c];
        p.dark[c] = wood.darkColor[c];
        p.axis[c] = wood.axis[c];
        p.center[c] = wood.center[c];
    }
    return p;
}

}  // namespace

bool hasVbmi() {
    static const bool has =
        __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
        __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vbmi");
    return has;
}

float perlinNoise(const glm::vec3& p) {
    return noiseAt(ScalarLanes{}, p.x, p.y, p.z);
}

// Cloned for AVX2 for its floor (roundss: SSE4.1); the same bits as the default.
__attribute__((target_clones("avx2", "default"))) glm::vec3 woodColor(
    const WoodTexture& wood, const glm::vec3& objectPoint) {
    float rgb[3];
    woodColorAt(ScalarLanes{}, woodParams(wood), objectPoint.x, objectPoint.y, objectPoint.z, rgb);
    return {rgb[0], rgb[1], rgb[2]};
}

void woodColors(const WoodTexture& wood, std::span<const glm::vec3> objectPoints,
                std::span<glm::vec3> colors) {
    if (!hasVbmi()) {
        for (size_t i = 0; i < objectPoints.size(); ++i)
            colors[i] = woodColor(wood, objectPoints[i]);
        return;
    }
    const WoodParams params = woodParams(wood);
    for (size_t first = 0; first < objectPoints.size(); first += kVbmiLanes) {
        const size_t count = std::min(objectPoints.size() - first, size_t(kVbmiLanes));
        float x[kVbmiLanes], y[kVbmiLanes], z[kVbmiLanes], r[kVbmiLanes], g[kVbmiLanes],
            b[kVbmiLanes];
        for (size_t i = 0; i < size_t(kVbmiLanes); ++i) {
            const glm::vec3& p = objectPoints[first + std::min(i, count - 1)];  // padded
            x[i] = p.x;
            y[i] = p.y;
            z[i] = p.z;
        }
        woodColorsVbmi(params, x, y, z, r, g, b);
        for (size_t i = 0; i < count; ++i) colors[first + i] = {r[i], g[i], b[i]};
    }
}

glm::vec3 toObjectSpace(const glm::mat4& worldToObject, const glm::vec3& worldPoint) {
    return glm::vec3(worldToObject * glm::vec4(worldPoint, 1.0f));
}

glm::vec3 reflectanceAt(const Material& m, const glm::mat4& worldToObject,
                        const glm::vec3& worldPoint) {
    if (!m.hasWood) return m.baseColor;
    return woodColor(m.wood, toObjectSpace(worldToObject, worldPoint));
}

}  // namespace mcnr
