#include "wood.h"

#include <array>
#include <cmath>

namespace mcnr {
namespace {

// Perlin's reference permutation, doubled to avoid index wrapping.
constexpr std::array<uint8_t, 256> kPermutation = {
    151, 160, 137, 91,  90,  15,  131, 13,  201, 95,  96,  53,  194, 233, 7,   225, 140, 36,  103,
    30,  69,  142, 8,   99,  37,  240, 21,  10,  23,  190, 6,   148, 247, 120, 234, 75,  0,   26,
    197, 62,  94,  252, 219, 203, 117, 35,  11,  32,  57,  177, 33,  88,  237, 149, 56,  87,  174,
    20,  125, 136, 171, 168, 68,  175, 74,  165, 71,  134, 139, 48,  27,  166, 77,  146, 158, 231,
    83,  111, 229, 122, 60,  211, 133, 230, 220, 105, 92,  41,  55,  46,  245, 40,  244, 102, 143,
    54,  65,  25,  63,  161, 1,   216, 80,  73,  209, 76,  132, 187, 208, 89,  18,  169, 200, 196,
    135, 130, 116, 188, 159, 86,  164, 100, 109, 198, 173, 186, 3,   64,  52,  217, 226, 250, 124,
    123, 5,   202, 38,  147, 118, 126, 255, 82,  85,  212, 207, 206, 59,  227, 47,  16,  58,  17,
    182, 189, 28,  42,  223, 183, 170, 213, 119, 248, 152, 2,   44,  154, 163, 70,  221, 153, 101,
    155, 167, 43,  172, 9,   129, 22,  39,  253, 19,  98,  108, 110, 79,  113, 224, 232, 178, 185,
    112, 104, 218, 246, 97,  228, 251, 34,  242, 193, 238, 210, 144, 12,  191, 179, 162, 241, 81,
    51,  145, 235, 249, 14,  239, 107, 49,  192, 214, 31,  181, 199, 106, 157, 184, 84,  204, 176,
    115, 121, 50,  45,  127, 4,   150, 254, 138, 236, 205, 93,  222, 114, 67,  29,  24,  72,  243,
    141, 128, 195, 78,  66,  215, 61,  156, 180};

// The permutation widened to 32 bits, as the vectorised lookups load it.
constexpr std::array<int32_t, 256> kPermutation32 = [] {
    std::array<int32_t, 256> p{};
    for (int i = 0; i < 256; ++i) p[i] = kPermutation[i];
    return p;
}();

inline int perm(int i) {
    return kPermutation32[i & 255];
}
inline float fade(float t) {
    return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f);
}
// Branch-free (| rather than ||), so that loops over noise points vectorise.
inline float grad(int hash, float x, float y, float z) {
    const int h = hash & 15;
    const float u = h < 8 ? x : y;
    const float v = h < 4 ? y : ((h == 12) | (h == 14) ? x : z);
    return ((h & 1) ? -u : u) + ((h & 2) ? -v : v);
}

// Always inline: the loop over noise points vectorises only with it inside.
[[gnu::always_inline]] inline float noiseAt(float px, float py, float pz) {
    const float fx = std::floor(px), fy = std::floor(py), fz = std::floor(pz);
    const int X = int(fx) & 255, Y = int(fy) & 255, Z = int(fz) & 255;
    const float x = px - fx, y = py - fy, z = pz - fz;
    const float u = fade(x), v = fade(y), w = fade(z);
    const int A = perm(X) + Y, AA = perm(A) + Z, AB = perm(A + 1) + Z;
    const int B = perm(X + 1) + Y, BA = perm(B) + Z, BB = perm(B + 1) + Z;
    auto lerp = [](float t, float a, float b) { return a + t * (b - a); };
    return lerp(
        w,
        lerp(v, lerp(u, grad(perm(AA), x, y, z), grad(perm(BA), x - 1, y, z)),
             lerp(u, grad(perm(AB), x, y - 1, z), grad(perm(BB), x - 1, y - 1, z))),
        lerp(
            v, lerp(u, grad(perm(AA + 1), x, y, z - 1), grad(perm(BA + 1), x - 1, y, z - 1)),
            lerp(u, grad(perm(AB + 1), x, y - 1, z - 1), grad(perm(BB + 1), x - 1, y - 1, z - 1))));
}

// Noise at kNoiseLanes points at once, the same bits as perlinNoise at each: the wood's
// turbulence octaves and grain in one go, 8 lanes with AVX2 (no FMA: see the CMake file).
constexpr int kNoiseLanes = 8;
struct NoisePoints {
    float x[kNoiseLanes]{}, y[kNoiseLanes]{}, z[kNoiseLanes]{};
    void set(int lane, const glm::vec3& p) {
        x[lane] = p.x;
        y[lane] = p.y;
        z[lane] = p.z;
    }
};

__attribute__((target_clones("avx2", "default"))) void noiseAtPoints(const NoisePoints& points,
                                                                     float (&noise)[kNoiseLanes]) {
    for (int i = 0; i < kNoiseLanes; ++i) noise[i] = noiseAt(points.x[i], points.y[i], points.z[i]);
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

}  // namespace

float perlinNoise(const glm::vec3& p) {
    return noiseAt(p.x, p.y, p.z);
}

glm::vec3 woodColor(const WoodTexture& wood, const glm::vec3& objectPoint) {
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
    t = glm::smoothstep(0.0f, 0.75f, t) * (1.0f - glm::smoothstep(0.8f, 1.0f, t));
    const float grain = wood.grain * noise[kGrainLane];
    const float mixAmount = glm::clamp(1.0f - t + grain, 0.0f, 1.0f);
    return glm::mix(wood.lightColor, wood.darkColor, mixAmount);
}

glm::vec3 reflectanceAt(const Material& m, const glm::mat4& worldToObject,
                        const glm::vec3& worldPoint) {
    if (!m.hasWood) return m.baseColor;
    const glm::vec3 q(worldToObject * glm::vec4(worldPoint, 1.0f));
    return woodColor(m.wood, q);
}

}  // namespace mcnr
