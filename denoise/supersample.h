// Adaptive supersampling where the denoiser could not average (ALGORITHM.md §6, the paper's
// conclusion): a pixel whose fields were averaged over fewer than n frames gets about
// (n - accepted) extra passes of the base sampling, so that its noise comes down to about that
// of the pixels averaged over the whole window. The renderer takes the samples; this decides
// how many and combines them with the denoised fields.
#pragma once

#include <cstdint>
#include <vector>

#include "denoise/denoiser.h"

namespace mcnr {

// Extra camera samples per pixel: (window - the fewest values any field averaged) * baseSpp.
std::vector<uint32_t> extraSamplesFor(const DenoisedFrame& denoised, int window, int baseSpp);

// Each field averaged over a < n values is combined with the extra samples by sample count:
// (a * baseSpp * denoised + e * extra) / (a * baseSpp + e); fields averaged over all n frames
// keep their denoised value (the new samples go only where they are needed). The beauty is
// recomposed; sampleCount holds the extra samples taken.
Frame mergeSupersampled(const DenoisedFrame& denoised, const Frame& extra, int window, int baseSpp);

}  // namespace mcnr
