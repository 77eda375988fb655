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
    ColourDepth colour = ColourDepth::Half;  // of the denoised frames
};

int run(const RenderCommand& cmd) {
    FrameRange range;
    Scene scene = loadSceneWithOverrides(cmd.options, range);  // throws before anything is written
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

    Renderer renderer(std::move(scene));
    auto writeDenoised = [&](const std::vector<DenoisedFrame>& ready) {
        for (const DenoisedFrame& d : ready) {
            writeDenoisedExr(framePath(denoisedDir, d.frame.index, "exr"), d,
                             exrHeaderFor(renderer, d.frame.index, cmd.colour));
            writeBeautyPng(framePath(denoisedDir, d.frame.index, "png"), d.frame);
            writeAcceptancePng(framePath(denoisedDir, d.frame.index, "accepted.png"), d,
                               cmd.denoiseOptions.window);
        }
    };
    writeSequence((std::filesystem::path(cmd.outDir) / "sequence.json").string(),
                  sequenceOf(renderer));

    ProgressBar bar("render", range.count(), cmd.options.quiet);
    uint64_t rays = 0;
    double seconds = 0.0;
    for (int f = range.first; f <= range.last; ++f) {
        const int done = f - range.first;
        FrameStats stats;
        Frame frame = renderer.renderFrame(f, &stats, [&](int tiles, int total) {
            bar.frameProgress(done, double(tiles) / total);
        });
        bar.addRays(stats.rays());
        rays += stats.rays();
        seconds += stats.seconds;
        // Float: `mcnr denoise` reads these back and must see what the denoiser saw here.
        writeFrameExr(framePath(cmd.outDir, f, "exr"), frame,
                      exrHeaderFor(renderer, f, ColourDepth::Float, stats.seconds));
        writeBeautyPng(framePath(cmd.outDir, f, "png"), frame);
        // In process: the frame goes to the denoiser's window with no file in between.
        if (denoiser) writeDenoised(denoiser->push(std::move(frame)));
    }
    if (denoiser) writeDenoised(denoiser->finish());
    bar.done();
    if (!cmd.options.quiet)
        std::fprintf(stderr, "rendered %d frames in %.2f s: %.3g rays, %.2f Mrays/s\n",
                     range.count(), seconds, double(rays),
                     seconds > 0 ? double(rays) / seconds * 1e-6 : 0.0);
    return 0;
}

}  // namespace

void addRenderCommand(CLI::App& app, int& exitCode) {
    auto cmd = std::make_shared<RenderCommand>();
    CLI::App* sub =
        app.add_subcommand("render", "Render a scene's frames with their illumination fields");
    cmd->options.addTo(*sub);
    sub->add_option("-o,--output", cmd->outDir, "Output folder")->required();
    sub->add_flag("--denoise", cmd->denoise, "Denoise in process into DIR/denoised/");
    addDenoiseOptions(*sub, cmd->denoiseOptions);
    addColourDepthOption(*sub, cmd->colour);
    sub->callback([cmd, &exitCode] { exitCode = run(*cmd); });
}

}  // namespace mcnr
