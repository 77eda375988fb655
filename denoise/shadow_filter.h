// The shadow field's non-linear spatial filter (paper §3): each pixel is averaged with those
// neighbours that carry the same transformation number and whose intensity is within a
// ratio of its own, so shadow edges stay sharp while either side is smoothed.
#pragma once

#include "denoise/frame.h"

namespace mcnr {

struct ShadowFilterOptions {
    float ratio = 2.0f;  // neighbours with max(a/b, b/a) below this are averaged in
    int radius = 1;      // (2 radius + 1)^2 neighbourhood: 3x3 by default
    // Where the frame carries its per-pixel variances (more than one sample a pixel), a pixel
    // whose filtered value differs from its own by more than `guard` times its noise keeps
    // more of its own: the weight of the filtered value falls as v / (v + excess). With many
    // samples the filter's blur of a penumbra is larger than the noise it removes (orbiting
    // mirror at 64 spp: the shadow of the predictable pixels 44.7 dB as rendered, 39.2 dB
    // filtered). Both the change and v are taken over the same-id 3x3, whose noise is far
    // less than one pixel's: 1.5 guarded that shot's penumbrae better than 3 (43.46 against
    // 43.36 dB at 64 spp) and keeps the filter's full effect on noise. 0: the paper's filter.
    float guard = 1.5f;
};

// Filters frame.field(Field::Shadow) into `out` (sized to the frame). Intensity is the sum of
// the channels; two zero intensities are within any ratio, zero and non-zero are not, and a
// negative intensity is within no ratio (such a pixel keeps its own value). Then the guard
// above, where the frame has fieldVariance.
void filterShadow(const Frame& frame, const ShadowFilterOptions& options, Image3& out);

}  // namespace mcnr
