#include "wood.h"

#include <xmmintrin.h>

#include <cmath>

#include "renderer/wood_noise.h"

namespace mcnr {
namespace {

// One float lane, for noiseAt.
struct ScalarLanes {
    using Float = float;
    using Int = int;
    static Float floor(Float x) { return std::floor(x); }
    static Int toInt(Float x) { return Int(x); }
    static Int perm(Int i) { return kPermutation32[i & 255]; }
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
    static const bool hasVbmi =
        __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
        __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vbmi");
    if (hasVbmi)
        noiseAtPointsVbmi(points.x, points.y, points.z, noise);
    else
        noiseAtPointsAuto(points, noise);
}

// Sum of |noise| over octaves, from the noise at p * 2^i, i < octaves: turbulence in [0, ~1].
float turbulenceFrom(const float* noise, int octaves) {
    float sum = 0.0f, scale = 1.0f, norm = 0.0f;
    for (int i = 0; i < octaves; ++i) {
        sum += std::fabs(noise[i]) / scale;
        norm += 1.0f / scale;
        scale *= 2.0f;
    }
    return sum / norm;
}

// glm::clamp and glm::smoothstep for a float, always without branches: the wood's rings put
// the clamps' outcomes at random, and the compiler branches on them. MAXSS(a, b) is
// a > b ? a : b and MINSS(a, b) a < b ? a : b, so these are glm's max(x, lo) = x < lo ? lo : x
// and min(x, hi) = hi < x ? hi : x, NaN and signed zeros included.
inline float clampNoBranch(float x, float lo, float hi) {
    const __m128 atLeastLo = _mm_max_ss(_mm_set_ss(lo), _mm_set_ss(x));
    return _mm_cvtss_f32(_mm_min_ss(_mm_set_ss(hi), atLeastLo));
}
inline float smoothstepNoBranch(float edge0, float edge1, float x) {
    const float t = clampNoBranch((x - edge0) / (edge1 - edge0), 0.0f, 1.0f);
    return t * t * (3.0f - 2.0f * t);
}

}  // namespace

float perlinNoise(const glm::vec3& p) {
    return noiseAt(ScalarLanes{}, p.x, p.y, p.z);
}

// Cloned for AVX2 for its floor (roundss: SSE4.1) and min/max; the same bits as the default.
__attribute__((target_clones("avx2", "default"))) glm::vec3 woodColor(
    const WoodTexture& wood, const glm::vec3& objectPoint) {
    const glm::vec3 q = objectPoint - wood.center;
    // Distance from the ring axis, displaced by turbulence so rings wander like real growth.
    const float along = glm::dot(q, wood.axis);
    const float radius = glm::length(q - along * wood.axis);
    // Fine grain: noise stretched along the axis.
    const glm::vec3 grainPoint = q * 60.0f - along * wood.axis * 55.0f;
    // The noise of the turbulence octaves and of the grain, together.
    constexpr int kOctaves = 4, kGrainLane = kOctaves;
    static_assert(kGrainLane < kNoiseLanes);
    NoisePoints points;
    const glm::vec3 turbulencePoint = q * wood.noiseScale + glm::vec3(17.3f);
    float scale = 1.0f;
    for (int i = 0; i < kOctaves; ++i) {
        points.set(i, turbulencePoint * scale);
        scale *= 2.0f;
    }
    points.set(kGrainLane, grainPoint);
    float noise[kNoiseLanes];
    noiseAtPoints(points, noise);
    const float displaced = radius + wood.turbulence * turbulenceFrom(noise, kOctaves);
    const float ring = displaced * wood.ringFrequency;
    // Sharpen the rings: light early wood, a narrower dark late wood band.
    float t = ring - std::floor(ring);
    t = smoothstepNoBranch(0.0f, 0.75f, t) * (1.0f - smoothstepNoBranch(0.8f, 1.0f, t));
    const float grain = wood.grain * noise[kGrainLane];
    const float mixAmount = clampNoBranch(1.0f - t + grain, 0.0f, 1.0f);
    return glm::mix(wood.lightColor, wood.darkColor, mixAmount);
}

glm::vec3 reflectanceAt(const Material& m, const glm::mat4& worldToObject,
                        const glm::vec3& worldPoint) {
    if (!m.hasWood) return m.baseColor;
    const glm::vec3 q(worldToObject * glm::vec4(worldPoint, 1.0f));
    return woodColor(m.wood, q);
}

}  // namespace mcnr
