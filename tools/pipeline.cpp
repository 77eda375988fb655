#include "pipeline.h"

#include <chrono>
#include <map>

#include "denoise/supersample.h"

namespace mcnr {
namespace {
double secondsSince(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// What extraSamplesFor and mergeSupersampled read of a noisy frame (its size, beauty, fields,
// object ids, coverage, field variances and ambient), copied: about half of a whole frame, held
// from its render until it is supersampled n/2 frames later.
Frame noiseEstimateInput(const Frame& noisy) {
    Frame f;
    f.index = noisy.index;
    f.width = noisy.width;
    f.height = noisy.height;
    f.beauty = noisy.beauty;
    f.fields = noisy.fields;
    f.id = noisy.id;
    f.coverage = noisy.coverage;
    f.fieldVariance = noisy.fieldVariance;
    f.samplesPerPixel = noisy.samplesPerPixel;
    f.ambient = noisy.ambient;
    return f;
}
}  // namespace

PipelineStats runPipeline(Renderer& renderer, FrameRange range, const DenoiseOptions& options,
                          const PipelineHooks& hooks, const SupersampleOptions& supersample) {
    const int spp = renderer.scene().settings.samplesPerPixel;
    Denoiser denoiser(options);
    PipelineStats s;
    // The frames in the window as rendered, for the noise estimate (only what it reads).
    std::map<int, Frame> noisy;
    auto finishFrames = [&](std::vector<DenoisedFrame> ready) {
        for (DenoisedFrame& d : ready) {
            if (hooks.wanted && !hooks.wanted(d.frame.index)) {
                noisy.erase(d.frame.index);
                continue;
            }
            const auto t = std::chrono::steady_clock::now();
            std::vector<uint32_t> extra =
                extraSamplesFor(d, noisy.at(d.frame.index), options.window, spp, supersample);
            FrameStats stats;
            const Frame samples = renderer.supersample(d.frame.index, extra, uint32_t(spp), &stats);
            Frame final =
                mergeSupersampled(d, noisy.at(d.frame.index), samples, options.window, spp);
            noisy.erase(d.frame.index);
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
        Frame frame = std::move(*stored);
        noisy[f] = noiseEstimateInput(frame);
        t = std::chrono::steady_clock::now();
        std::vector<DenoisedFrame> ready = denoiser.push(std::move(frame));
        s.denoiseSeconds += secondsSince(t);
        finishFrames(std::move(ready));
    }
    const auto t = std::chrono::steady_clock::now();
    std::vector<DenoisedFrame> rest = denoiser.finish();
    s.denoiseSeconds += secondsSince(t);
    finishFrames(std::move(rest));
    return s;
}

}  // namespace mcnr
