#include "pipeline.h"

#include <chrono>

#include "denoise/supersample.h"

namespace mcnr {
namespace {
double secondsSince(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}
}  // namespace

PipelineStats runPipeline(Renderer& renderer, FrameRange range, const DenoiseOptions& options,
                          const PipelineHooks& hooks, const SupersampleOptions& supersample) {
    const int spp = renderer.scene().settings.samplesPerPixel;
    Denoiser denoiser(options);
    PipelineStats s;
    auto finishFrames = [&](std::vector<DenoisedFrame> ready) {
        for (DenoisedFrame& d : ready) {
            // Before the final frame is made from its images.
            if (hooks.denoised) hooks.denoised(d);
            const auto t = std::chrono::steady_clock::now();
            std::vector<uint32_t> extra =
                extraSamplesFor(d, d.noisy, options.window, spp, supersample);
            FrameStats stats;
            const ExtraSamples samples =
                renderer.supersample(d.frame.index, extra, uint32_t(spp), &stats);
            Frame final = mergeSupersampledInPlace(d, d.noisy, samples, options.window, spp);
            d.noisy = Frame();  // the hooks have no use for it
            const double seconds = secondsSince(t);
            s.supersampleSeconds += seconds;
            s.extraRays += stats.rays();
            for (uint32_t e : extra) s.supersampledPixels += e > 0;
            s.pixels += extra.size();
            if (hooks.finished) {
                PipelineFrame p{std::move(d), std::move(final), std::move(extra), stats.rays(),
                                seconds};
                hooks.finished(p);
            }
        }
    };
    for (int f = range.first; f <= range.last; ++f) {
        const int done = f - range.first;
        auto t = std::chrono::steady_clock::now();
        std::optional<Frame> stored = hooks.stored ? hooks.stored(f) : std::nullopt;
        if (!stored) {
            FrameStats stats;
            TileProgress tiles;
            if (hooks.progress)
                tiles = [&](int n, int total) { hooks.progress(done, double(n) / total); };
            stored = renderer.renderFrame(f, &stats, tiles);
            s.renderSeconds += secondsSince(t);
            s.baseRays += stats.rays();
            if (hooks.rendered) hooks.rendered(*stored, stats);
        }
        t = std::chrono::steady_clock::now();
        // A frame not wanted (the halo beyond the range, or done before --resume) only predicts.
        std::vector<DenoisedFrame> ready =
            denoiser.push(std::move(*stored), !hooks.wanted || hooks.wanted(f));
        s.denoiseSeconds += secondsSince(t);
        finishFrames(std::move(ready));
    }
    // The last frames one at a time: each is finished (and freed) before the next is denoised.
    for (;;) {
        const auto t = std::chrono::steady_clock::now();
        std::vector<DenoisedFrame> next = denoiser.finish(1);
        s.denoiseSeconds += secondsSince(t);
        if (next.empty()) break;
        finishFrames(std::move(next));
    }
    return s;
}

}  // namespace mcnr
