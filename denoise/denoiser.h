// The paper's motion-compensated noise reduction as a small object, in the manner of Open
// Image Denoise: set the options, push frames in order as they are rendered, and take the
// denoised frames as they become ready. A sliding window of n frames is held in memory.
//
//   Denoiser d(options);
//   for (...) for (DenoisedFrame& out : d.push(std::move(frame))) use(out);
//   for (DenoisedFrame& out : d.finish()) use(out);   // or finish(1) until empty
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <set>
#include <vector>

#include "denoise/frame.h"
#include "denoise/options.h"
#include "denoise/predict.h"

namespace mcnr {

// Why a predictor sample was not averaged, per pixel and field.
struct FieldAcceptance {
    std::vector<uint8_t> accepted;       // values averaged, the current pixel included (1..n)
    std::vector<uint8_t> idMismatch;     // a kernel tap saw another transformation number
    std::vector<uint8_t> offscreen;      // behind the eye, off screen, or no depth
    std::vector<uint8_t> singular;       // the singular-value (sharpness) test
    std::vector<uint8_t> occluded;       // the depth test: another part of the object in front
    std::vector<uint8_t> unpredictable;  // the field is not rbm-predictable from that frame
};

struct DenoisedFrame {
    Frame frame;  // fields denoised, beauty recomposed; id, Z, N and the rest as rendered
    std::array<FieldAcceptance, kFieldCount> acceptance;
    // After the spatial stage, per field and pixel: the number of noisy frames whose mean has
    // the variance the field's value is estimated to have (accepted where the stage left it,
    // more where it filtered). Empty when the stage is off: then it is `accepted`.
    std::array<std::vector<float>, kFieldCount> effectiveCount;
    // The frame as rendered, for supersampling: its beauty, fields, ids, coverage and field
    // variances (the other planes empty), moved out of the window once it is denoised.
    Frame noisy;
};

// The beauty of a denoised frame from its fields: the rendered beauty plus the change the
// denoising made to the composed fields, which keeps the rendered correlation between albedo
// and shadow (exact at one sample per pixel).
void recomposeBeauty(const Frame& noisy, DenoisedFrame& out);

class Denoiser {
  public:
    explicit Denoiser(const DenoiseOptions& options);

    // Frames must come in order, each index one more than the last. Returns the frames that
    // are now complete: frame i once frame i + n/2 is in. A frame pushed with `denoise` false
    // only predicts its neighbours (a frame beyond the range asked for): it is never denoised
    // nor returned, and its neighbours are denoised as if it were.
    std::vector<DenoisedFrame> push(Frame frame, bool denoise = true);
    // The sequence has ended: the remaining frames, with their windows cut short, at most
    // `atMost` of them (call again for the next, with no push between: each denoised frame is
    // about 0.5 GB at 1080p, so finish(1) holds one at a time). Once none remains the denoiser
    // is reset for a new sequence.
    std::vector<DenoisedFrame> finish(size_t atMost = SIZE_MAX);
    // Forget every frame, to start a new sequence.
    void reset();

    const DenoiseOptions& options() const { return options_; }
    size_t framesHeld() const { return window_.size(); }
    size_t bytesHeld() const;  // in the window's planes

  private:
    // The temporal mean of window_[current] (made current), before the spatial stage.
    DenoisedFrame denoiseTemporally(size_t current) const;
    void emitReady(std::vector<DenoisedFrame>& out, bool ending, size_t atMost = SIZE_MAX);
    // The first frame that the window after frame `emitted` reads.
    int firstNeededAfter(int emitted) const;
    void dropFramesBefore(int index);

    DenoiseOptions options_;
    std::deque<PreparedFrame> window_;
    std::set<int> predictOnly_;         // frames pushed with denoise false, not yet passed
    std::vector<TapValues> spareTaps_;  // of the last frame dropped, for the next one pushed
    int nextToEmit_ = 0;
    bool started_ = false;  // a frame has come since the last reset
    int lastIndex_ = 0, width_ = 0, height_ = 0;
};

}  // namespace mcnr
