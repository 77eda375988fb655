// The shadow field's non-linear spatial filter (paper §3): each pixel is averaged with those
// neighbours that carry the same transformation number and whose intensity is within a
// ratio of its own, so shadow edges stay sharp while either side is smoothed.
#pragma once

#include "denoise/frame.h"

namespace mcnr {

struct ShadowFilterOptions {
    float ratio = 2.0f;  // neighbours with max(a/b, b/a) below this are averaged in
    int radius = 1;      // (2 radius + 1)^2 neighbourhood: 3x3 by default
};

// Filters frame.field(Field::Shadow) into `out` (sized to the frame). Intensity is the sum of
// the channels; two zero intensities are within any ratio, zero and non-zero are not, and a
// negative intensity is within no ratio (such a pixel keeps its own value).
void filterShadow(const Frame& frame, const ShadowFilterOptions& options, Image3& out);

}  // namespace mcnr
