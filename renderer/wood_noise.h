// Perlin noise and the wood's colour for wood.cpp, written once for one lane (float) and for
// vector lanes, so that wood_vbmi.cpp, built for AVX-512 VBMI, has the same operations in the
// same order (a lane a point: noise at 8 points, or the wood at 8 points). Internal
// linkage only: the two files are built for different processors, so they must share no
// out-of-line function.
#pragma once

#include <array>
#include <cstdint>

namespace mcnr {

// A WoodTexture in plain floats, for code built without glm (wood_vbmi.cpp).
struct WoodParams {
    float ringFrequency, turbulence, noiseScale, grain;
    float light[3], dark[3], axis[3], center[3];
};

// With AVX-512 VBMI: call only where the processor has avx512f, vl, bw and vbmi. The same
// bits as perlinNoise and woodColor at each point.
inline constexpr int kVbmiLanes = 8;
// Whether this processor has them.
bool hasVbmi();
// The noise at 8 points whose coordinates are in x, y, z.
void noiseAtPointsVbmi(const float* x, const float* y, const float* z, float* noise);
// The wood's colour at 8 object-space points, x, y, z, into r, g, b.
void woodColorsVbmi(const WoodParams& wood, const float* x, const float* y, const float* z,
                    float* r, float* g, float* b);

namespace {

// Perlin's reference permutation (indices taken modulo 256).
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

// Noise in one lane (float) or in vector lanes (GCC vector extensions, whose operations are
// the scalar ones lane by lane): Lanes says how to floor, convert and look up the permutation.
// The same expressions in the same order for both, so the same bits.
template <class Float>
[[gnu::always_inline]] inline Float fade(Float t) {
    return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f);
}
template <class Float>
[[gnu::always_inline]] inline Float lerp(Float t, Float a, Float b) {
    return a + t * (b - a);
}
// Branch-free (| rather than ||), so that loops over noise points vectorise.
template <class Int, class Float>
[[gnu::always_inline]] inline Float grad(Int hash, Float x, Float y, Float z) {
    const Int h = hash & 15;
    const Float u = h < 8 ? x : y;
    const Float v = h < 4 ? y : (((h == 12) | (h == 14)) ? x : z);
    return ((h & 1) ? -u : u) + ((h & 2) ? -v : v);
}

// Always inline: the loop over noise points vectorises only with it inside.
template <class Lanes, class Float = typename Lanes::Float>
[[gnu::always_inline]] inline Float noiseAt(const Lanes& lanes, Float px, Float py, Float pz) {
    using Int = typename Lanes::Int;
    const Float fx = lanes.floor(px), fy = lanes.floor(py), fz = lanes.floor(pz);
    const Int X = lanes.toInt(fx) & 255, Y = lanes.toInt(fy) & 255, Z = lanes.toInt(fz) & 255;
    const Float x = px - fx, y = py - fy, z = pz - fz;
    const Float u = fade(x), v = fade(y), w = fade(z);
    const Int A = lanes.perm(X) + Y, AA = lanes.perm(A) + Z, AB = lanes.perm(A + 1) + Z;
    const Int B = lanes.perm(X + 1) + Y, BA = lanes.perm(B) + Z, BB = lanes.perm(B + 1) + Z;
    const Float x1 = x - 1.0f, y1 = y - 1.0f, z1 = z - 1.0f;
    return lerp(
        w,
        lerp(v, lerp(u, grad(lanes.perm(AA), x, y, z), grad(lanes.perm(BA), x1, y, z)),
             lerp(u, grad(lanes.perm(AB), x, y1, z), grad(lanes.perm(BB), x1, y1, z))),
        lerp(v, lerp(u, grad(lanes.perm(AA + 1), x, y, z1), grad(lanes.perm(BA + 1), x1, y, z1)),
             lerp(u, grad(lanes.perm(AB + 1), x, y1, z1), grad(lanes.perm(BB + 1), x1, y1, z1))));
}

// Sum of |noise| over octaves, from the noise at p * 2^i, i < octaves: turbulence in [0, ~1].
template <class Lanes, class Float>
[[gnu::always_inline]] inline Float turbulenceFrom(const Lanes& lanes, const Float* noise,
                                                   int octaves) {
    Float sum{}, norm{};
    float scale = 1.0f;
    for (int i = 0; i < octaves; ++i) {
        sum += lanes.abs(noise[i]) / scale;
        norm += 1.0f / scale;
        scale *= 2.0f;
    }
    return sum / norm;
}

// glm::smoothstep with the lanes' clamp (glm's min and max).
template <class Lanes, class Float>
[[gnu::always_inline]] inline Float smoothstep(const Lanes& lanes, float edge0, float edge1,
                                               Float x) {
    const Float t = lanes.clamp((x - edge0) / (edge1 - edge0), 0.0f, 1.0f);
    return t * t * (3.0f - 2.0f * t);
}

// The colour of the wood at object-space points, a lane each, into rgb: the operations of glm
// (dot as (x + y) + z, length as the square root of dot, mix as a (1 - t) + b t) written out.
template <class Lanes, class Float>
[[gnu::always_inline]] inline void woodColorAt(const Lanes& lanes, const WoodParams& wood, Float px,
                                               Float py, Float pz, Float (&rgb)[3]) {
    const Float qx = px - wood.center[0], qy = py - wood.center[1], qz = pz - wood.center[2];
    // Distance from the ring axis, displaced by turbulence so rings wander like real growth.
    const Float along = qx * wood.axis[0] + qy * wood.axis[1] + qz * wood.axis[2];
    const Float alongX = along * wood.axis[0], alongY = along * wood.axis[1],
                alongZ = along * wood.axis[2];
    const Float rx = qx - alongX, ry = qy - alongY, rz = qz - alongZ;
    const Float radius = lanes.sqrt(rx * rx + ry * ry + rz * rz);
    // The noise of the turbulence octaves and of the fine grain (noise stretched along the axis).
    constexpr int kOctaves = 4;
    Float x[kOctaves + 1], y[kOctaves + 1], z[kOctaves + 1];
    const Float tx = qx * wood.noiseScale + 17.3f, ty = qy * wood.noiseScale + 17.3f,
                tz = qz * wood.noiseScale + 17.3f;
    float scale = 1.0f;
    for (int i = 0; i < kOctaves; ++i) {
        x[i] = tx * scale;
        y[i] = ty * scale;
        z[i] = tz * scale;
        scale *= 2.0f;
    }
    x[kOctaves] = qx * 60.0f - alongX * 55.0f;
    y[kOctaves] = qy * 60.0f - alongY * 55.0f;
    z[kOctaves] = qz * 60.0f - alongZ * 55.0f;
    Float noise[kOctaves + 1];
    lanes.noise(x, y, z, noise);
    const Float displaced = radius + wood.turbulence * turbulenceFrom(lanes, noise, kOctaves);
    const Float ring = displaced * wood.ringFrequency;
    // Sharpen the rings: light early wood, a narrower dark late wood band.
    Float t = ring - lanes.floor(ring);
    t = smoothstep(lanes, 0.0f, 0.75f, t) * (1.0f - smoothstep(lanes, 0.8f, 1.0f, t));
    const Float grain = wood.grain * noise[kOctaves];
    const Float mixAmount = lanes.clamp(1.0f - t + grain, 0.0f, 1.0f);
    for (int c = 0; c < 3; ++c)
        rgb[c] = wood.light[c] * (1.0f - mixAmount) + wood.dark[c] * mixAmount;
}

}  // namespace
}  // namespace mcnr
