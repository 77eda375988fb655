// The denoiser's parameters, with the paper's values as defaults.
#pragma once

#include "denoise/shadow_filter.h"

namespace mcnr {

struct DenoiseOptions {
    int window = 9;              // n, odd: the current frame and n/2 on either side
    float kernelA = -0.75f;      // a of the Keys cubic (eq. 4)
    float svThreshold = 1.3f;    // drop a predictor whose M = J^-1 has a singular value above this
    ShadowFilterOptions shadow;  // ratio 2.0, 3x3
    float maxFootprint =
        4.0f;  // the warped kernel spans at most this many predictor pixels per current pixel
    // Depth test: a tap whose depth differs from the predicted point's by more than this
    // fraction of the depth (plus one pixel of the surface's depth slope) is another part of
    // the object in front of the point, or behind it: the prediction is dropped as occluded.
    float depthTolerance = 0.02f;
    // Variance-aware blend: a prediction's weight against the pixel's own value falls as
    // v / (v + b^2), where v is the pixel's noise variance and b^2 how far the prediction's
    // squared difference from the pixel exceeds blendThreshold times the noise both carry
    // (2 v). Within the noise every prediction counts fully (the paper's mean); where the
    // noise is small (many samples per pixel) resampling errors show, and the blend reverts
    // towards the pixel. 0 turns it off (the plain mean).
    float blendThreshold = 3.0f;
    // The plain 4x4 of eq. 5 serves where J magnifies by at most this much and turns by at
    // most unwarpedTurnDegrees; the warped kernel elsewhere.
    float unwarpedMagnification = 1.1f;
    float unwarpedTurnDegrees = 3.0f;

    void validate() const;  // throws std::invalid_argument naming the option
};

}  // namespace mcnr
