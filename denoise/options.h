// The denoiser's parameters, with the paper's values as defaults.
#pragma once

#include "denoise/shadow_filter.h"
#include "denoise/spatial_filter.h"

namespace mcnr {

struct DenoiseOptions {
    int window = 9;              // n, odd: the current frame and n/2 on either side
    float kernelA = -0.75f;      // a of the Keys cubic (eq. 4)
    float svThreshold = 1.3f;    // drop a predictor whose M = J^-1 has a singular value above this
    ShadowFilterOptions shadow;  // ratio 2.0, 3x3
    float maxFootprint =
        4.0f;  // the warped kernel spans at most this many predictor pixels per current pixel
    SpatialFilterOptions spatial;  // after the temporal mean, for what it could not average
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
    // most unwarpedTurnDegrees; the warped kernel elsewhere. 1.5 rather than 1.1: on the eight
    // test shots the whole-frame SNR was the same or higher (shot-zoom +0.04 dB), paper-wood
    // frame 15's predictable pixels 0.017 dB lower, and the 1080p push 1.14x faster
    // (docs/denoiser-kernel.md, 2026-12-24).
    float unwarpedMagnification = 1.5f;
    float unwarpedTurnDegrees = 10.0f;
    // The spot field is rbm-predictable only where the object, the lights and the eye move as
    // one. Where the eye and every light turn about the object by at most this many degrees
    // between two frames, its highlights barely move on the surface: the spot is averaged
    // too, each prediction weighted by the variance-aware blend above (which drops one that
    // differs beyond the noise). 0: the paper's rule alone. Measured on paper-wood frame 15
    // (docs/bench/quality-2026-12-15.md): 2 degrees took the denoised frame from 17.04 to
    // 18.36 dB and the final one from 25.50 to 25.78 dB at the same rays; 4 degrees blurred
    // the mirror ball's highlights (final 20.60 dB).
    float spotTurnDegrees = 2.0f;

    // Keep the drop-reason planes of FieldAcceptance (why each prediction was not averaged),
    // which the denoised bookkeeping file and the reference metrics read; when false only
    // `accepted` is made (at 1920x1080 the reasons are 52 MB a frame). The pixels are the same.
    bool dropReasons = true;

    void validate() const;  // throws std::invalid_argument naming the option
};

}  // namespace mcnr
