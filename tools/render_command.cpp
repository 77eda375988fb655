#include "render_command.h"

#include <cstdio>
#include <filesystem>
#include <memory>

#include "renderer/integrator.h"
#include "tools/denoise_command.h"
#include "tools/frame_io.h"
#include "tools/memory.h"
#include "tools/output_dir.h"
#include "tools/output_folder.h"
#include "tools/progress.h"
#include "tools/render_options.h"
#include "tools/resume.h"
#include "tools/run_summary.h"

namespace mcnr {
namespace {

struct RenderCommand {
    RenderOptions options;
    std::string outDir;
    bool denoise = false;
    bool resume = false;
    DenoiseOptions denoiseOptions;
    std::string debugSample;                 // "F,X,Y,S": replay that one sample, write nothing
    ColourDepth colour = ColourDepth::Half;  // of the denoised frames
};

// --debug-sample F,X,Y,S (pbrt-v4's --debugstart): the one camera sample a render reported as
// non-finite, its fields printed; nothing is written.
int replaySample(const RenderCommand& cmd) {
    RenderOptions options = cmd.options;
    options.frames.clear();
    FrameRange all;
    Scene scene = loadSceneWithOverrides(options, all);
    int f = 0, x = 0, y = 0;
    unsigned s = 0;
    char end = 0;
    if (std::sscanf(cmd.debugSample.c_str(), "%d,%d,%d,%u%c", &f, &x, &y, &s, &end) != 4 || f < 0 ||
        f > all.last || x < 0 || x >= scene.settings.width || y < 0 || y >= scene.settings.height ||
        cmd.debugSample.find('-') != std::string::npos)
        throw InputError("--debug-sample: expected FRAME,X,Y,SAMPLE within 0-" +
                         std::to_string(all.last) + ", " + std::to_string(scene.settings.width) +
                         "x" + std::to_string(scene.settings.height) + ", found \"" +
                         cmd.debugSample + "\"");
    Renderer renderer(std::move(scene));
    const SampleValues v = renderer.replaySample(f, x, y, s);
    std::printf("frame %d pixel (%d, %d) sample %u\n", f, x, y, s);
    auto print = [](const char* name, const glm::vec3& c) {
        std::printf("%-10s %g %g %g\n", name, double(c.x), double(c.y), double(c.z));
    };
    print("beauty", v.beauty);
    for (int k = 0; k < kFieldCount; ++k) print(kFieldNames[size_t(k)], v.fields[size_t(k)]);
    return 0;
}

int run(const RenderCommand& cmd) {
    if (!cmd.debugSample.empty()) return replaySample(cmd);
    std::vector<int> frames;
    Scene scene = loadSceneWithOverrides(cmd.options, frames);  // throws before anything is written
    if (cmd.denoise) consecutiveFrames(frames, "--denoise");
    std::unique_ptr<Denoiser> denoiser;
    try {
        if (cmd.denoise) denoiser = std::make_unique<Denoiser>(cmd.denoiseOptions);
    } catch (const std::invalid_argument& e) {
        throw InputError(e.what());
    }
    // The frame being rendered, and with --denoise the window and the frame denoised from it.
    checkSceneFits(scene, cmd.denoise ? denoiseFramesHeld(cmd.denoiseOptions.window) + 1 : 1);
    const std::string denoisedDir = (std::filesystem::path(cmd.outDir) / "denoised").string();
    const auto threads = limitThreads(cmd.options.threads);
    createOutputFolder(cmd.outDir);
    if (denoiser) createOutputFolder(denoisedDir);
    const OutputLock lock(cmd.outDir);

    Renderer renderer(std::move(scene));
    auto writeDenoised = [&](const std::vector<DenoisedFrame>& ready) {
        for (const DenoisedFrame& d : ready) {
            writeDenoisedExr(framePath(denoisedDir, d.frame.index, "exr"), d,
                             exrHeaderFor(renderer, {}, cmd.colour));
            writeBeautyPng(framePath(denoisedDir, d.frame.index, "png"), d.frame);
            writeAcceptancePng(framePath(denoisedDir, d.frame.index, "accepted.png"), d,
                               cmd.denoiseOptions.window);
        }
    };
    writeSequence((std::filesystem::path(cmd.outDir) / "sequence.json").string(),
                  sequenceOf(renderer));

    ProgressBar bar("render", int(frames.size()), cmd.options.quiet);
    bar.announce(describeJob(renderer.scene(), frames, cmd.outDir));
    uint64_t rays = 0;
    double seconds = 0.0;
    int kept = 0;
    for (size_t k = 0; k < frames.size(); ++k) {
        const int f = frames[k], done = int(k);
        const std::string key = renderKey(renderer.scene(), f);
        Frame frame;
        if (cmd.resume && frameComplete(cmd.outDir, f, key)) {
            ++kept;
            if (!denoiser) continue;
            // The window needs it: read back (the same bits as rendering it again).
            frame = readFrameExr(framePath(cmd.outDir, f, "exr"));
            frame.transforms = renderer.transforms(f);
        } else {
            FrameStats stats;
            frame = renderer.renderFrame(f, &stats, [&](int tiles, int total) {
                bar.frameProgress(done, double(tiles) / total);
            });
            bar.addRays(stats.rays(), stats.seconds);
            rays += stats.rays();
            seconds += stats.seconds;
            // Float: `mcnr denoise` reads these back and must see what the denoiser saw here.
            ExrHeader header = exrHeaderFor(renderer, key, ColourDepth::Float, stats.seconds);
            header.attributes = costAttributes(stats.rays(), stats.seconds);
            writeFrameExr(framePath(cmd.outDir, f, "exr"), frame, header);
            writeBeautyPng(framePath(cmd.outDir, f, "png"), frame);
        }
        // In process: the frame goes to the denoiser's window with no file in between.
        if (denoiser) writeDenoised(denoiser->push(std::move(frame)));
    }
    // One at a time: each is written (and freed) before the next is denoised.
    if (denoiser)
        for (std::vector<DenoisedFrame> next; !(next = denoiser->finish(1)).empty();)
            writeDenoised(next);
    bar.done();
    if (!cmd.options.quiet)
        std::fprintf(stderr, "rendered %zu frames in %.2f s: %.3g rays, %.2f Mrays/s\n",
                     frames.size() - size_t(kept), seconds, double(rays), bar.mraysPerSecond());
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
    addColourDepthOption(*sub, cmd->colour);
    sub->footer(
        "Example:\n  mcnr render scenes/paper-gray.json --frames 0-9 --spp 4 -o gray\n"
        "  writes gray/frame_0000.exr ... frame_0009.exr (every field), PNGs and "
        "sequence.json");
    sub->add_option("--debug-sample", cmd->debugSample,
                    "F,X,Y,S: replay camera sample S of pixel (X, Y) of frame F alone and print "
                    "its fields (a render names its first non-finite sample so); writes nothing "
                    "(default: none, render)")
        ->type_name("F,X,Y,S");
    sub->add_flag("--resume", cmd->resume,
                  "Keep the frames already complete in the folder for the same scene and settings "
                  "(--denoise reads them back for the window and denoises every frame again)");
    sub->callback([cmd, &exitCode] { exitCode = run(*cmd); });
}

}  // namespace mcnr
