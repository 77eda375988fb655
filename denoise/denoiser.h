// The paper's motion-compensated noise reduction as a small object, in the manner of Open
// Image Denoise: set the options, push frames in order as they are rendered, and take the
// denoised frames as they become ready. A sliding window of n frames is held in memory.
//
//   Denoiser d(options);
//   for (...) for (DenoisedFrame& out : d.push(std::move(frame))) use(out);
//   for (DenoisedFrame& out : d.finish()) use(out);
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <vector>

#include "denoise/frame.h"
#include "denoise/shadow_filter.h"

namespace mcnr {

struct DenoiseOptions {
    int window = 9;             // n, odd: the current frame and n/2 on either side
    float kernelA = -0.75f;     // a of the Keys cubic (eq. 4)
    float svThreshold = 1.3f;   // drop a predictor whose M = J^-1 has a singular value above this
    ShadowFilterOptions shadow;  // ratio 2.0, 3x3
    float maxFootprint = 4.0f;  // the warped kernel spans at most this many predictor pixels per current pixel

    void validate() const;  // throws std::invalid_argument naming the option
};

// Why a predictor sample was not averaged, per pixel and field.
struct FieldAcceptance {
    std::vector<uint8_t> accepted;       // values averaged, the current pixel included (1..n)
    std::vector<uint8_t> idMismatch;     // a kernel tap saw another transformation number
    std::vector<uint8_t> offscreen;      // behind the eye, off screen, or no depth
    std::vector<uint8_t> singular;       // the singular-value (sharpness) test
    std::vector<uint8_t> unpredictable;  // the field is not rbm-predictable from that frame
};

struct DenoisedFrame {
    Frame frame;  // fields denoised, beauty recomposed; id, Z, N and the rest as rendered
    std::array<FieldAcceptance, kFieldCount> acceptance;
};

class Denoiser {
public:
    explicit Denoiser(const DenoiseOptions& options);

    // Frames must come in order, each index one more than the last. Returns the frames that
    // are now complete: frame i once frame i + n/2 is in.
    std::vector<DenoisedFrame> push(Frame frame);
    // The sequence has ended: the remaining frames, with their windows cut short.
    std::vector<DenoisedFrame> finish();
    // Forget every frame, to start a new sequence.
    void reset();

    const DenoiseOptions& options() const { return options_; }
    size_t framesHeld() const { return window_.size(); }

private:
    // A frame in the window, with what its predictors read prepared once: the fields packed
    // per pixel (albedo, emission, filtered shadow, reflection, spot) so a kernel tap reads one
    // cache line, and the id each tap is tested against (unusable pixels never match).
    struct Held {
        Frame frame;
        Image3 filteredShadow;
        std::vector<std::array<float, 3 * kFieldCount>> packed;
        std::vector<uint32_t> tapId;
    };
    DenoisedFrame denoise(size_t current) const;
    void emitReady(std::vector<DenoisedFrame>& out, bool ending);

    DenoiseOptions options_;
    std::deque<Held> window_;
    int nextToEmit_ = 0;
};

}  // namespace mcnr
