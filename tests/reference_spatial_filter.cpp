// The spatial stage as it was first written: one field and one pixel at a time, the tap
// weights of a pass stored for every pixel. Kept as the plain reference that
// denoise/spatial_filter.cpp, which works on all fields and 16 pixels at once, is tested
// against (test_spatial_filter.cpp).
#include "tests/reference_spatial_filter.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

#include "denoise/denoiser.h"
#include "denoise/noise_estimate.h"

namespace mcnr::reference {
namespace {

constexpr float kB3[5] = {1.0f / 16, 1.0f / 4, 3.0f / 8, 1.0f / 4, 1.0f / 16};

// What the edge-stopping functions read, shared by every field.
struct Guide {
    const Frame& frame;
    std::vector<float> gradX, gradY;  // |dz/dx|, |dz/dy| on the pixel's own surface
    std::vector<uint8_t> mixed;       // the pixel's samples saw another object too
};

// |dz| per pixel step along x (dx = 1) or y, from the neighbours with the same id.
float depthSlope(const Frame& f, int x, int y, int dx, int dy) {
    const size_t p = size_t(y) * size_t(f.width) + size_t(x);
    auto sameSurface = [&](int i, int j, float& z) {
        if (i < 0 || j < 0 || i >= f.width || j >= f.height) return false;
        const size_t q = size_t(j) * size_t(f.width) + size_t(i);
        z = f.z[q];
        return f.id[q] == f.id[p] && std::isfinite(z);
    };
    float before = 0.0f, after = 0.0f;
    const bool hasBefore = sameSurface(x - dx, y - dy, before),
               hasAfter = sameSurface(x + dx, y + dy, after);
    if (!std::isfinite(f.z[p])) return 0.0f;
    if (hasBefore && hasAfter) return 0.5f * std::abs(after - before);
    if (hasBefore) return std::abs(f.z[p] - before);
    if (hasAfter) return std::abs(after - f.z[p]);
    return 0.0f;
}

Guide makeGuide(const Frame& f) {
    Guide g{f, {}, {}, {}};
    const size_t n = f.pixelCount();
    g.gradX.resize(n);
    g.gradY.resize(n);
    g.mixed.resize(n);
    tbb::parallel_for(0, f.height, [&](int y) {
        for (int x = 0; x < f.width; ++x) {
            const size_t p = size_t(y) * size_t(f.width) + size_t(x);
            g.gradX[p] = depthSlope(f, x, y, 1, 0);
            g.gradY[p] = depthSlope(f, x, y, 0, 1);
            g.mixed[p] = f.coverage.size() == n && !(f.coverage[p] >= 1.0f);
        }
    });
    return g;
}

// A field as the passes filter it: the value, the variance of that value (summed over the
// channels) and the area, in pixels, that the passes so far have spread it over.
struct FieldPlanes {
    Image3 value;
    std::vector<float> variance, area;
};

// x^e for the normals' cosine, with e a power of two (the default 128) by squaring.
float cosinePower(float c, float e) {
    if (e == 128.0f) {
        for (int i = 0; i < 7; ++i) c *= c;
        return c;
    }
    return std::pow(c, e);
}

// exp(-x) for x >= 0, to about 1e-4: 2^t as 2^floor(t) (the exponent bits) times a cubic in
// the fraction. The edge-stopping weights need a smooth fall, not libm's last bit, and this is
// several times faster.
inline float negativeExp(float x) {
    const float t = std::max(-x * 1.44269504f, -126.0f);
    const float whole = std::floor(t), fraction = t - whole;
    const float power =
        1.0f + fraction * (0.695556856f + fraction * (0.226173572f + fraction * 0.0781455737f));
    const int32_t bits = int32_t(whole + 127.0f) << 23;
    float scale;
    std::memcpy(&scale, &bits, sizeof scale);
    return scale * power;
}

// The weights of one pass's 25 taps that do not depend on the field: the B3 kernel, the id
// (0 across ids, off the image and on mixed pixels), the normals and the depth. Worked out once
// per pass for every pixel some field filters.
struct TapWeights {
    int step = 1;
    std::vector<std::array<float, 25>> weight;
};

TapWeights tapWeights(const Guide& g, const std::vector<uint8_t>& anyFiltered, int step,
                      const SpatialFilterOptions& o) {
    const Frame& f = g.frame;
    const int w = f.width, h = f.height;
    TapWeights t;
    t.step = step;
    t.weight.resize(f.pixelCount());
    tbb::parallel_for(0, h, [&](int y) {
        for (int x = 0; x < w; ++x) {
            const size_t p = size_t(y) * size_t(w) + size_t(x);
            std::array<float, 25>& taps = t.weight[p];
            taps.fill(0.0f);
            if (!anyFiltered[p]) continue;
            const glm::vec3 normal = f.normal[p];
            const float z = f.z[p];
            for (int dy = -2; dy <= 2; ++dy) {
                const int yy = y + dy * step;
                if (yy < 0 || yy >= h) continue;
                for (int dx = -2; dx <= 2; ++dx) {
                    const int xx = x + dx * step;
                    if (xx < 0 || xx >= w) continue;
                    const size_t q = size_t(yy) * size_t(w) + size_t(xx);
                    if (f.id[q] != f.id[p] || g.mixed[q]) continue;
                    const float cosine = glm::dot(normal, f.normal[q]);
                    if (!(cosine > 0.0f)) continue;
                    const float slope = g.gradX[p] * float(std::abs(dx * step)) +
                                        g.gradY[p] * float(std::abs(dy * step));
                    const float depthTerm =
                        std::abs(z - f.z[q]) / (o.sigmaDepth * slope + 1e-3f * z);
                    taps[size_t((dy + 2) * 5 + dx + 2)] =
                        kB3[dy + 2] * kB3[dx + 2] *
                        cosinePower(std::min(cosine, 1.0f), o.sigmaNormal) * negativeExp(depthTerm);
                }
            }
        }
    });
    return t;
}

// One a-trous pass with the taps of `t`. Pixels not in `filtered` keep their value; only
// `usable` pixels are taps. The variance is propagated as the sum of the squared normalised
// weights times the taps' variances (SVGF), which takes the taps as independent. After the
// first pass they are not: neighbours share the earlier passes' taps, and on a flat field that
// rule has five passes remove 430000x the variance where the cascade's kernel (near a Gaussian
// of variance sum(step^2) per axis) removes 4300x. So it is corrected by the area the cascade
// has spread the value over: a pass whose weights would divide the variance by g for
// independent taps adds (g - 1) step^2 to the area, and divides the variance by the ratio of
// the areas, which is exact for one pass and for the Gaussian limit.
void atrousPass(const Frame& f, const TapWeights& t, const std::vector<uint8_t>& filtered,
                const std::vector<uint8_t>& usable, const FieldPlanes& in, FieldPlanes& out,
                const SpatialFilterOptions& o) {
    const int w = f.width, h = f.height, step = t.step;
    tbb::parallel_for(0, h, [&](int y) {
        for (int x = 0; x < w; ++x) {
            const size_t p = size_t(y) * size_t(w) + size_t(x);
            out.value[p] = in.value[p];
            out.variance[p] = in.variance[p];
            out.area[p] = in.area[p];
            if (!filtered[p]) continue;
            const glm::vec3 centre = in.value[p];
            const float valueScale = 1.0f / (o.sigmaValue * std::sqrt(in.variance[p]) + 1e-6f);
            const std::array<float, 25>& taps = t.weight[p];
            glm::vec3 sum(0.0f);
            float weights = 0.0f, squaredWeights = 0.0f, weightedVariance = 0.0f;
            for (int dy = -2; dy <= 2; ++dy)
                for (int dx = -2; dx <= 2; ++dx) {
                    const float geometry = taps[size_t((dy + 2) * 5 + dx + 2)];
                    if (geometry == 0.0f) continue;
                    const size_t q = size_t(ptrdiff_t(p) + ptrdiff_t(dy * step) * w + dx * step);
                    if (!usable[q]) continue;
                    const float weight =
                        geometry * negativeExp(glm::length(centre - in.value[q]) * valueScale);
                    sum += weight * in.value[q];
                    weights += weight;
                    squaredWeights += weight * weight;
                    weightedVariance += weight * weight * in.variance[q];
                }
            if (!(weights > 0.0f)) continue;
            out.value[p] = sum / weights;
            const float independentGain = weights * weights / squaredWeights;
            const float area = in.area[p] + (independentGain - 1.0f) * float(step) * float(step);
            const float correlation = std::max(1.0f, independentGain * in.area[p] / area);
            out.variance[p] = weightedVariance / (weights * weights) * correlation;
            out.area[p] = area;
        }
    });
}

bool finite(const glm::vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// One field as the stage works on it: the planes the passes ping-pong between, which pixels
// are filtered and which are taps, and the temporal mean's variance.
struct FieldState {
    bool any = false;  // some pixel is filtered
    FieldPlanes a, b;
    std::vector<uint8_t> filtered, usable;
    std::vector<float> temporalVariance;
};

FieldState prepareField(const Guide& g, const Image3& noiseOfOnePixel,
                        const std::vector<uint8_t>& accepted, int window, const Image3& field) {
    const Frame& f = g.frame;
    const size_t n = f.pixelCount();
    FieldState s{false,
                 {field, std::vector<float>(n), std::vector<float>(n, 1.0f)},
                 {Image3(n), std::vector<float>(n), std::vector<float>(n)},
                 std::vector<uint8_t>(n),
                 std::vector<uint8_t>(n),
                 {}};
    for (size_t p = 0; p < n; ++p) {
        const glm::vec3 v = noiseOfOnePixel[p];
        s.a.variance[p] = (v.x + v.y + v.z) / float(accepted[p]);
        s.usable[p] = !g.mixed[p] && finite(field[p]) && std::isfinite(s.a.variance[p]);
        s.filtered[p] = s.usable[p] && accepted[p] < window && f.id[p] != kBackgroundId &&
                        s.a.variance[p] > 0.0f;
        s.any |= s.filtered[p] != 0;
    }
    s.temporalVariance = s.a.variance;
    return s;
}

// The blend of the filtered value (s.a after the passes) into the temporal mean `field`, and
// the effective count of the result.
void blendField(const Frame& f, const FieldState& s, const std::vector<uint8_t>& accepted,
                int window, const SpatialFilterOptions& o, Image3& field,
                std::vector<float>& effectiveCount) {
    const size_t n = f.pixelCount();
    const FieldPlanes& a = s.a;
    const std::vector<uint8_t>& filtered = s.filtered;
    const std::vector<float>& temporalVariance = s.temporalVariance;
    if (o.blend == SpatialBlend::Window) {
        tbb::parallel_for(size_t(0), n, [&](size_t p) {
            if (!filtered[p]) return;
            const float blend = float(window - accepted[p]) / float(window - 1);
            field[p] += blend * (a.value[p] - field[p]);
            // The variance of a convex combination is at most the combination of the variances.
            const float variance = (1.0f - blend) * temporalVariance[p] + blend * a.variance[p];
            if (variance > 0.0f)
                effectiveCount[p] = float(accepted[p]) * temporalVariance[p] / variance;
        });
        return;
    }
    // MinimumError: the filtered value's error is its variance plus its bias squared. The bias
    // is estimated from the difference to the temporal mean, whose expected square is the bias
    // squared plus both variances, averaged over the 5x5 same-id neighbours (a bias is smooth,
    // the noise of one difference is not; over 3x3 its noise alone, 27% of the variances, read
    // as a bias held the filter back on flat noisy fields). The temporal mean and the filtered
    // value are then combined with the weights that minimise the expected squared error.
    std::vector<float> difference(n, 0.0f);
    for (size_t p = 0; p < n; ++p)
        if (filtered[p]) {
            const glm::vec3 d = a.value[p] - field[p];
            difference[p] = glm::dot(d, d);
        }
    const int w = f.width, h = f.height;
    tbb::parallel_for(0, h, [&](int y) {
        for (int x = 0; x < w; ++x) {
            const size_t p = size_t(y) * size_t(w) + size_t(x);
            if (!filtered[p]) continue;
            float sum = 0.0f;
            int count = 0;
            for (int j = std::max(0, y - 2); j <= std::min(h - 1, y + 2); ++j)
                for (int i = std::max(0, x - 2); i <= std::min(w - 1, x + 2); ++i) {
                    const size_t q = size_t(j) * size_t(w) + size_t(i);
                    if (!filtered[q] || f.id[q] != f.id[p]) continue;
                    sum += difference[q];
                    ++count;
                }
            const float vT = temporalVariance[p], vF = a.variance[p];
            const BlendWeight b = minimumErrorBlend(vT, vF, sum / float(count));
            const float blend = b.blend, error = b.error;
            field[p] += blend * (a.value[p] - field[p]);
            if (error > 0.0f) effectiveCount[p] = float(accepted[p]) * vT / error;
        }
    });
}

}  // namespace

void filterSpatially(const Frame& noisy, DenoisedFrame& out, int window,
                     const SpatialFilterOptions& o) {
    if (o.iterations == 0 || window < 2) return;
    const std::array<Image3, kFieldCount> noise = pixelNoises(noisy, o.varianceRadius);
    const Guide guide = makeGuide(noisy);
    const size_t n = noisy.pixelCount();
    std::array<FieldState, kFieldCount> states;
    std::vector<uint8_t> anyFiltered(n, 0);
    for (int k = 0; k < kFieldCount; ++k) {
        const std::vector<uint8_t>& accepted = out.acceptance[size_t(k)].accepted;
        out.effectiveCount[size_t(k)].assign(accepted.begin(), accepted.end());
        if (!(o.fields & (1u << unsigned(k)))) continue;
        states[size_t(k)] =
            prepareField(guide, noise[size_t(k)], accepted, window, out.frame.fields[size_t(k)]);
        for (size_t p = 0; p < n; ++p) anyFiltered[p] |= states[size_t(k)].filtered[p];
    }
    // The passes: the field-independent tap weights once per pass, then every field.
    for (int i = 0; i < o.iterations; ++i) {
        const TapWeights taps = tapWeights(guide, anyFiltered, 1 << i, o);
        for (int k = 0; k < kFieldCount; ++k) {
            FieldState& s = states[size_t(k)];
            if (!s.any || i >= o.passesOf(Field(k))) continue;
            atrousPass(noisy, taps, s.filtered, s.usable, s.a, s.b, o);
            std::swap(s.a, s.b);
        }
    }
    for (int k = 0; k < kFieldCount; ++k)
        if (states[size_t(k)].any)
            blendField(noisy, states[size_t(k)], out.acceptance[size_t(k)].accepted, window, o,
                       out.frame.fields[size_t(k)], out.effectiveCount[size_t(k)]);
}

}  // namespace mcnr::reference
