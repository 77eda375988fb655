#include "reference_command.h"

#include <cstdio>
#include <filesystem>
#include <memory>

#include "renderer/integrator.h"
#include "tools/frame_io.h"
#include "tools/output_dir.h"
#include "tools/output_folder.h"
#include "tools/progress.h"
#include "tools/render_options.h"
#include "tools/resume.h"

namespace mcnr {
namespace {

struct ReferenceCommand {
    RenderOptions options;  // scene, seed, light samples, threads, quiet (frames: a list here)
    std::string outDir;
    AdaptiveSampling adaptive;
    bool resume = false;
};

int run(const ReferenceCommand& cmd) {
    const RenderOptions& options = cmd.options;
    if (options.frames.empty())
        throw InputError("--frames: expected a list of frames (e.g. 3,15,27)");
    std::vector<int> frames;
    Scene scene = loadSceneWithOverrides(options, frames);
    const AdaptiveSampling& a = cmd.adaptive;
    if (!(a.relError > 0.0f)) throw InputError("--rel-error: expected a positive number");
    if (a.minSpp < 2 || a.maxSpp < a.minSpp)
        throw InputError("--min-spp/--max-spp: expected 2 <= min <= max, found " +
                         std::to_string(a.minSpp) + " and " + std::to_string(a.maxSpp));
    scene.settings.adaptive = a;

    checkSceneFits(scene, 1);
    const auto threads = limitThreads(options.threads);
    createOutputFolder(cmd.outDir);
    const OutputLock lock(cmd.outDir);
    Renderer renderer(std::move(scene));
    writeSequence((std::filesystem::path(cmd.outDir) / "sequence.json").string(),
                  sequenceOf(renderer));
    ProgressBar bar("reference", int(frames.size()), options.quiet);
    char spp[96];
    std::snprintf(spp, sizeof spp, "adaptive %d-%d spp to relative error %g", a.minSpp, a.maxSpp,
                  double(a.relError));
    bar.announce(describeJob(renderer.scene(), frames, cmd.outDir, spp));
    for (size_t i = 0; i < frames.size(); ++i) {
        const std::string key = renderKey(renderer.scene(), frames[i]);
        if (cmd.resume && frameComplete(cmd.outDir, frames[i], key)) {
            if (!options.quiet) std::fprintf(stderr, "reference frame %d: kept\n", frames[i]);
            continue;
        }
        FrameStats stats;
        const Frame f = renderer.renderFrame(frames[i], &stats, [&](int tiles, int total) {
            bar.frameProgress(int(i), double(tiles) / total);
        });
        bar.addRays(stats.rays(), stats.seconds);
        ExrHeader header = exrHeaderFor(renderer, key, ColourDepth::Float, stats.seconds);
        header.attributes = costAttributes(stats.rays(), stats.seconds);
        writeFrameExr(framePath(cmd.outDir, frames[i], "exr"), f, header);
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
    cmd->options.addTo(*sub);
    cmd->options.addFramesTo(*sub, "Frames to render references of, e.g. 3,15,27")->required();
    addOutputOption(*sub, cmd->outDir);
    sub->add_option("--rel-error", cmd->adaptive.relError,
                    "Stop a pixel when the standard error of its mean is below this fraction of it "
                    "(default 0.01)")
        ->type_name("E");
    sub->add_option("--min-spp", cmd->adaptive.minSpp, "Samples every pixel takes (default 16)")
        ->type_name("N");
    sub->add_option("--max-spp", cmd->adaptive.maxSpp, "Samples no pixel exceeds (default 4096)")
        ->type_name("N");
    sub->footer(
        "Example:\n  mcnr reference scenes/paper-wood.json --frames 5,15,25 -o ref\n"
        "  writes ref/frame_0005.exr (with spp and variance channels), PNGs and sequence.json");
    sub->add_flag("--resume", cmd->resume,
                  "Keep the frames already complete in the folder for the same scene and settings");
    sub->callback([cmd, &exitCode] { exitCode = run(*cmd); });
}

}  // namespace mcnr
