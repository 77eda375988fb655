// Adaptive supersampling where the denoiser could not average (docs/algorithm.md §6, the paper's
// conclusion). The renderer takes the samples; this decides how many per pixel and combines
// them with the denoised fields.
//
// Two models of "how many":
// - WindowPasses, the first model: (n - the fewest values any field averaged) extra passes of
//   the base sampling, so a pixel ends with about n passes' worth in every field.
// - NoiseMatched (the default): extra samples until the pixel's expected residual noise in the
//   beauty is no more than the frame's mean noise after averaging n frames. The noise of each
//   field that was averaged over a < n values is estimated from the noisy frame: the variance
//   among same-id neighbours, weighted by how much the field counts in the beauty. Pixels
//   whose non-averaged fields are noise-free (a highlight-free diffuse surface under a moving
//   eye, the background) take no samples, and fireflies take many, up to a cap. This spends
//   the rays where the error is, which is what the whole-frame SNR measures. A pixel on an id
//   boundary also counts the variance between its samples' objects (noise_estimate.h), so
//   silhouettes get samples. After the spatial stage, a field counts as its effective number
//   of samples (DenoisedFrame::effectiveCount), so samples go to the error the stage left.
#pragma once

#include <cstdint>
#include <vector>

#include "denoise/denoiser.h"

namespace mcnr {

// NoiseMatched spends the fewest samples for the expected error that NoiseEqualised reaches by
// bringing every pixel to one noise level (values stay as they were: they key resumed files).
enum class SupersampleModel { WindowPasses, NoiseMatched, NoiseEqualised };

struct SupersampleOptions {
    SupersampleModel model = SupersampleModel::NoiseMatched;
    int maxPasses = 24;  // NoiseMatched: at most this many extra base passes per pixel
    int radius = 2;      // NoiseMatched: the (2r+1)^2 neighbourhood the noise is estimated over
    // The noise models' target: the expected squared error of a frame whose every field was
    // averaged over the whole window, times this (above 1: fewer rays, more error). Measured on
    // paper-wood (docs/bench/supersample-2026-12-15.md): 1 took 1.90x the base rays, 1.3 took
    // 1.64x for 0.2 dB less, 1.7 took 1.47x for 0.4 dB less; the whole-frame gain falls slowly
    // while the rays fall fast, so the default spends the last fifth of the rays elsewhere.
    float errorScale = 1.3f;
};

// Extra camera samples per pixel. `noisy` is the frame as rendered (before denoising);
// WindowPasses does not read it.
std::vector<uint32_t> extraSamplesFor(const DenoisedFrame& denoised, const Frame& noisy, int window,
                                      int baseSpp, const SupersampleOptions& options = {});

// Each field averaged over a < n values is combined with the extra samples by sample count:
// (m * baseSpp * denoised + e * extra) / (m * baseSpp + e), m its effective count (a, or what
// the spatial stage made of it); fields averaged over all n frames keep their denoised value
// (the new samples go only where they are needed). The beauty is recomposed about the rendered
// and extra samples' beauty combined by count (`noisy` is the frame as rendered), so that it
// keeps their correlation of albedo and shadow; the alpha is the hit fraction over the base and
// the extra samples, and sampleCount holds the extra samples taken.
Frame mergeSupersampled(const DenoisedFrame& denoised, const Frame& noisy,
                        const ExtraSamples& extra, int window, int baseSpp);
// The same, made in place from the denoised frame's images, which are moved out of `denoised`
// (its frame left empty but for its index; its acceptance and effective counts stay): no copy
// of a frame when the denoised one is not wanted beside the final.
Frame mergeSupersampledInPlace(DenoisedFrame& denoised, const Frame& noisy,
                               const ExtraSamples& extra, int window, int baseSpp);

}  // namespace mcnr
