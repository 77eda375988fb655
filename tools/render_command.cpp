#include "render_command.h"

#include <cstdio>
#include <filesystem>
#include <memory>

#include "renderer/integrator.h"
#include "tools/denoise_command.h"
#include "tools/frame_io.h"
#include "tools/progress.h"
#include "tools/render_options.h"

namespace mcnr {
namespace {

struct RenderCommand {
    RenderOptions options;
    std::string outDir;
    bool denoise = false;
    DenoiseOptions denoiseOptions;
};

int run(const RenderCommand& cmd) {
    std::vector<int> frames;
    Scene scene = loadSceneWithOverrides(cmd.options, frames);  // throws before anything is written
    if (cmd.denoise) consecutiveFrames(frames, "--denoise");
    std::unique_ptr<Denoiser> denoiser;
    try {
        if (cmd.denoise) denoiser = std::make_unique<Denoiser>(cmd.denoiseOptions);
    } catch (const std::invalid_argument& e) {
        throw InputError(e.what());
    }
    const std::string denoisedDir = (std::filesystem::path(cmd.outDir) / "denoised").string();
    const auto threads = limitThreads(cmd.options.threads);
    std::filesystem::create_directories(cmd.outDir);
    if (denoiser) std::filesystem::create_directories(denoisedDir);
    auto writeDenoised = [&](const std::vector<DenoisedFrame>& ready) {
        for (const DenoisedFrame& d : ready) {
            writeDenoisedExr(framePath(denoisedDir, d.frame.index, "exr"), d);
            writeBeautyPng(framePath(denoisedDir, d.frame.index, "png"), d.frame);
            writeAcceptancePng(framePath(denoisedDir, d.frame.index, "accepted.png"), d,
                               cmd.denoiseOptions.window);
        }
    };

    Renderer renderer(std::move(scene));
    writeSequence((std::filesystem::path(cmd.outDir) / "sequence.json").string(),
                  sequenceOf(renderer));

    ProgressBar bar("render", int(frames.size()), cmd.options.quiet);
    bar.announce(describeJob(renderer.scene(), frames, cmd.outDir));
    uint64_t rays = 0;
    double seconds = 0.0;
    for (size_t k = 0; k < frames.size(); ++k) {
        const int f = frames[k], done = int(k);
        FrameStats stats;
        Frame frame = renderer.renderFrame(f, &stats, [&](int tiles, int total) {
            bar.frameProgress(done, double(tiles) / total);
        });
        bar.addRays(stats.rays(), stats.seconds);
        rays += stats.rays();
        seconds += stats.seconds;
        writeFrameExr(framePath(cmd.outDir, f, "exr"), frame);
        writeBeautyPng(framePath(cmd.outDir, f, "png"), frame);
        // In process: the frame goes to the denoiser's window with no file in between.
        if (denoiser) writeDenoised(denoiser->push(std::move(frame)));
    }
    if (denoiser) writeDenoised(denoiser->finish());
    bar.done();
    if (!cmd.options.quiet)
        std::fprintf(stderr, "rendered %zu frames in %.2f s: %.3g rays, %.2f Mrays/s\n",
                     frames.size(), seconds, double(rays), bar.mraysPerSecond());
    return 0;
}

}  // namespace

void addRenderCommand(CLI::App& app, int& exitCode) {
    auto cmd = std::make_shared<RenderCommand>();
    CLI::App* sub =
        app.add_subcommand("render", "Render a scene's frames with their illumination fields");
    cmd->options.addTo(*sub);
    cmd->options.addFramesTo(*sub);
    cmd->options.addSppTo(*sub);
    addOutputOption(*sub, cmd->outDir);
    sub->add_flag("--denoise", cmd->denoise,
                  "Also denoise in process into DIR/denoised/ (needs consecutive frames)");
    addDenoiseOptions(*sub, cmd->denoiseOptions);
    sub->footer(
        "Example:\n  mcnr render scenes/paper-gray.json --frames 0-9 --spp 4 -o gray\n"
        "  writes gray/frame_0000.exr ... frame_0009.exr (every field), PNGs and "
        "sequence.json");
    sub->callback([cmd, &exitCode] { exitCode = run(*cmd); });
}

}  // namespace mcnr
