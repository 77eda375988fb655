// The spatial stage after the temporal mean: an edge-aware a-trous wavelet filter in the manner
// of SVGF (Schied et al. 2017), for what the window could not average. Per field, each pixel's
// temporal mean has a variance (one noisy pixel's, estimated from its neighbourhood, over the
// values averaged); a-trous passes of the B3 spline kernel (steps 1, 2, 4, ...; by default
// three, and one for the albedo and the spot) average it with neighbours that carry the same
// transformation number (never another), face the same way (normals), lie on the same surface
// (depth against its gradient) and whose values differ by no more than the noise explains
// (SVGF's luminance edge-stopping, scaled by the standard deviation). The filtered value is
// blended into the temporal mean with the weight that minimises the expected squared error
// (its variance, and its bias estimated from the difference), or by (n - accepted) / (n - 1);
// a field averaged over all n frames is unchanged.
// docs/spatial.md has the details and the measurements.
// Pixels whose samples saw more than one object (coverage < 1) are neither filtered nor used.
#pragma once

#include <algorithm>
#include <array>

#include "denoise/frame.h"

namespace mcnr {

struct DenoisedFrame;

// Bit k of SpatialFilterOptions::fields: field k is filtered.
inline constexpr unsigned fieldBit(Field f) {
    return 1u << unsigned(f);
}

// How the filtered value is blended into the temporal mean.
enum class SpatialBlend {
    Window,        // by (n - accepted) / (n - 1): what the window could not average
    MinimumError,  // by the estimated variance and bias: the least expected squared error
};

struct SpatialFilterOptions {
    int iterations = 3;  // a-trous passes (steps 1, 2, 4, ...); 0: the stage is off
    // Per field, its own number of passes, at most `iterations`; -1: `iterations`. The albedo
    // (texture, whose noise is mostly the pixel's jittered footprint) and the spot (small
    // bright highlights) take one: wider passes blurred the grain and smeared highlights,
    // which lost energy to the value edge-stopping (docs/spatial.md has the measurements).
    std::array<int, kFieldCount> fieldIterations = {1, -1, -1, -1, 1};
    float sigmaValue = 4.0f;     // value edge-stopping, in standard deviations of the noise
    float sigmaNormal = 128.0f;  // the exponent of the normals' cosine
    float sigmaDepth = 1.0f;     // depth edge-stopping, in depth gradients over the offset
    unsigned fields = (1u << kFieldCount) - 1;  // fieldBit()s of the fields filtered
    int varianceRadius = 2;                     // (2r+1)^2 neighbourhood of the noise estimate
    SpatialBlend blend = SpatialBlend::MinimumError;

    int passesOf(Field f) const {
        const int own = fieldIterations[size_t(f)];
        return own < 0 ? iterations : std::min(own, iterations);
    }
    void validate() const;  // throws std::invalid_argument naming the option
};

// The MinimumError blend of one pixel: the weight of the filtered value F against the temporal
// mean T, and the expected squared error of the result. vT, vF: their variances;
// meanSquaredDifference: |F - T|^2 averaged over the neighbours. F holds some of T's own noise
// (the pixel is one of its taps): their covariance is taken as c vT with c = 2 vF / vT, the
// centre weight of a Gaussian-like kernel whose variance gain is vT / vF, and at most
// sqrt(vF / vT), as F = c T + (independent noise) allows. With few passes c is large, and
// taking the two as independent overstated the gain (one pass of the spot: 10.5x predicted,
// 6.1x measured).
struct BlendWeight {
    float blend = 0.0f, error = 0.0f;
};
BlendWeight minimumErrorBlend(float vT, float vF, float meanSquaredDifference);

// Filters the fields of `out` (the temporal means of `noisy`'s fields, with their acceptance
// counts) in place and fills out.effectiveCount. `window` is n.
// The frame is filtered in bands of rows, each with the rows its passes and its noise
// estimate reach beyond it, so that the stage's planes take memory for a band rather than the
// frame (at 1920x1080 they took 0.74 GiB, now 0.3): the pixels are the same whatever the band.
void filterSpatially(const Frame& noisy, DenoisedFrame& out, int window,
                     const SpatialFilterOptions& options);
// The same with bands of `bandRows` rows (at least spatialReachRows), for tests.
void filterSpatially(const Frame& noisy, DenoisedFrame& out, int window,
                     const SpatialFilterOptions& options, int bandRows);
// How many rows beyond a band its filtered rows depend on.
int spatialReachRows(const SpatialFilterOptions& options);

}  // namespace mcnr
