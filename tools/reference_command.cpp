#include "reference_command.h"

#include <cstdio>
#include <filesystem>
#include <memory>

#include "renderer/integrator.h"
#include "tools/frame_io.h"
#include "tools/progress.h"
#include "tools/render_options.h"

namespace mcnr {
namespace {

struct ReferenceCommand {
    RenderOptions options;  // scene, seed, light samples, threads, quiet (frames: a list here)
    std::string outDir;
    AdaptiveSampling adaptive;
};

int run(const ReferenceCommand& cmd) {
    RenderOptions options = cmd.options;
    const std::string list = options.frames;
    options.frames.clear();
    FrameRange all;
    Scene scene = loadSceneWithOverrides(options, all);
    if (list.empty()) throw InputError("--frames: expected a list of frames (e.g. 3,15,27)");
    const std::vector<int> frames = parseFrameList(list, scene.settings.frameCount, scene.path);
    const AdaptiveSampling& a = cmd.adaptive;
    if (!(a.relError > 0.0f)) throw InputError("--rel-error: expected a positive number");
    if (a.minSpp < 2 || a.maxSpp < a.minSpp)
        throw InputError("--min-spp/--max-spp: expected 2 <= min <= max, found " +
                         std::to_string(a.minSpp) + " and " + std::to_string(a.maxSpp));
    scene.settings.adaptive = a;

    const auto threads = limitThreads(options.threads);
    std::filesystem::create_directories(cmd.outDir);
    Renderer renderer(std::move(scene));
    writeSequence((std::filesystem::path(cmd.outDir) / "sequence.json").string(),
                  sequenceOf(renderer));
    ProgressBar bar("reference", int(frames.size()), options.quiet);
    for (size_t i = 0; i < frames.size(); ++i) {
        FrameStats stats;
        const Frame f = renderer.renderFrame(frames[i], &stats, [&](int tiles, int total) {
            bar.frameProgress(int(i), double(tiles) / total);
        });
        bar.addRays(stats.rays());
        writeFrameExr(framePath(cmd.outDir, frames[i], "exr"), f,
                      exrHeaderFor(renderer, frames[i], ColourDepth::Float, stats.seconds));
        writeBeautyPng(framePath(cmd.outDir, frames[i], "png"), f);
        if (!options.quiet) {
            uint64_t samples = 0;
            uint32_t most = 0;
            for (uint32_t n : f.sampleCount) {
                samples += n;
                most = std::max(most, n);
            }
            bar.done();
            std::fprintf(stderr, "reference frame %d: %.1f spp on average, %u at most, %.1f s\n",
                         frames[i], double(samples) / double(f.pixelCount()), most, stats.seconds);
        }
    }
    bar.done();
    return 0;
}

}  // namespace

void addReferenceCommand(CLI::App& app, int& exitCode) {
    auto cmd = std::make_shared<ReferenceCommand>();
    CLI::App* sub =
        app.add_subcommand("reference", "Render adaptively supersampled reference frames");
    sub->add_option("scene", cmd->options.scenePath,
                    "Scene file (JSON); default scenes/paper-wood.json");
    sub->add_option("-o,--output", cmd->outDir, "Output folder")->required();
    sub->add_option("--frames", cmd->options.frames, "Frames: a list like 3,15,27 or 0-4")
        ->required();
    sub->add_option("--rel-error", cmd->adaptive.relError,
                    "Stop a pixel when the standard error of its mean is below this fraction of it "
                    "(default 0.01)");
    sub->add_option("--min-spp", cmd->adaptive.minSpp, "Samples every pixel takes (default 16)");
    sub->add_option("--max-spp", cmd->adaptive.maxSpp, "Samples no pixel exceeds (default 4096)");
    sub->add_option("--light-samples", cmd->options.lightSamples,
                    "Shadow rays per light per camera sample");
    sub->add_option("--seed", cmd->options.seed, "Random seed (overrides the scene)");
    sub->add_option("--threads", cmd->options.threads, "Worker threads (default: all cores)");
    sub->add_flag("--quiet", cmd->options.quiet, "No progress or summary");
    sub->callback([cmd, &exitCode] { exitCode = run(*cmd); });
}

}  // namespace mcnr
