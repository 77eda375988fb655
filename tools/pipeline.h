// The one-process pipeline behind `mcnr run` and `mcnr bench`: render a frame range, push the
// frames through the denoiser's window as they come, and supersample each denoised frame where
// prediction failed before it is finalised (the paper's conclusion).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "denoise/denoiser.h"
#include "denoise/options.h"
#include "denoise/supersample.h"
#include "renderer/integrator.h"
#include "tools/render_options.h"

namespace mcnr {

// One finished frame, as handed to PipelineHooks::finished, which may move its images out (to a
// writer thread, say): the pipeline has no further use for them.
struct PipelineFrame {
    // The denoised frame's acceptance: the final frame was made from its images in place, so
    // its frame is empty but for its index (PipelineHooks::denoised sees them whole).
    DenoisedFrame denoised;
    Frame final;                         // denoised + supersampled
    std::vector<uint32_t> extraSamples;  // camera samples added per pixel
    uint64_t extraRays = 0;
    double supersampleSeconds = 0;  // choosing, taking and merging the extra samples
};

struct PipelineHooks {
    // Each rendered frame, before it goes into the window.
    std::function<void(const Frame& noisy, const FrameStats&)> rendered;
    std::function<void(PipelineFrame&)> finished;
    // (frames rendered, fraction of the current frame), from any thread.
    std::function<void(int, double)> progress;
    // A frame's noisy image as stored (read back on --resume) instead of rendered, or nullopt;
    // `rendered` is not called for it. The renderer is deterministic: either gives the same bits.
    std::function<std::optional<Frame>(int)> stored;
    // Whether a frame is supersampled and handed to `finished` (all when empty); the others are
    // only in the range for their neighbours' windows (a chunk's halo, finished frames), and are
    // neither denoised nor supersampled.
    std::function<bool(int)> wanted;
    // Each denoised frame that is wanted, before it is supersampled and the final frame made
    // from its images in place (no copy of the frame): what needs them reads them here.
    std::function<void(const DenoisedFrame&)> denoised;
};

struct PipelineStats {
    double renderSeconds = 0, denoiseSeconds = 0, supersampleSeconds = 0;
    uint64_t baseRays = 0, extraRays = 0;
    uint64_t supersampledPixels = 0, pixels = 0;
    void add(const PipelineStats& o) {
        renderSeconds += o.renderSeconds, denoiseSeconds += o.denoiseSeconds;
        supersampleSeconds += o.supersampleSeconds, baseRays += o.baseRays;
        extraRays += o.extraRays, supersampledPixels += o.supersampledPixels, pixels += o.pixels;
    }
    double totalSeconds() const { return renderSeconds + denoiseSeconds + supersampleSeconds; }
    double rayRatio() const {
        return baseRays ? double(baseRays + extraRays) / double(baseRays) : 1.0;
    }
    double supersampledFraction() const {
        return pixels ? double(supersampledPixels) / double(pixels) : 0.0;
    }
};

PipelineStats runPipeline(Renderer& renderer, FrameRange range, const DenoiseOptions& options,
                          const PipelineHooks& hooks, const SupersampleOptions& supersample = {});

}  // namespace mcnr
