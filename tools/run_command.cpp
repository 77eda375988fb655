#include "run_command.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>

#include "renderer/integrator.h"
#include "tools/chunk.h"
#include "tools/denoise_command.h"
#include "tools/frame_io.h"
#include "tools/memory.h"
#include "tools/metrics.h"
#include "tools/output_dir.h"
#include "tools/output_folder.h"
#include "tools/pipeline.h"
#include "tools/progress.h"
#include "tools/render_options.h"
#include "tools/resume.h"
#include "tools/run_summary.h"

namespace mcnr {
namespace {

struct RunCommand {
    RenderOptions options;
    std::string outDir = "mcnr-out";
    std::string referenceFrames;  // empty: three spread over the range
    bool noReference = false;
    bool resume = false;
    DenoiseOptions denoise;
    SupersampleOptions supersample;
    AdaptiveSampling reference{0.02f, 16, 1024};
};

double secondsSince(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

std::vector<int> chooseReferenceFrames(const RunCommand& cmd, const Scene& scene,
                                       FrameRange range) {
    std::vector<int> referenceFrames;
    if (cmd.noReference) return referenceFrames;
    if (!cmd.referenceFrames.empty()) {
        referenceFrames =
            parseFrameList(cmd.referenceFrames, scene.settings.frameCount, scene.path);
        for (int f : referenceFrames)
            if (f < range.first || f > range.last)
                throw InputError("--reference-frames: expected frames within --frames " +
                                 std::to_string(range.first) + "-" + std::to_string(range.last) +
                                 ", found " + std::to_string(f));
    } else {
        for (int k = 1; k <= 5; k += 2)
            referenceFrames.push_back(range.first + range.count() * k / 6);
        referenceFrames.erase(std::unique(referenceFrames.begin(), referenceFrames.end()),
                              referenceFrames.end());
    }
    return referenceFrames;
}

// The frames of the range that still need rendering, denoising or supersampling: all of them,
// or on --resume those whose noisy, denoised or final files are not complete with their keys.
std::vector<int> framesToDo(const RunCommand& cmd, const std::filesystem::path& dir,
                            FrameRange range, const std::map<int, RunFrameKeys>& keys) {
    std::vector<int> todo;
    for (int f = range.first; f <= range.last; ++f) {
        const RunFrameKeys& k = keys.at(f);
        if (!cmd.resume || !frameComplete((dir / "noisy").string(), f, k.noisy) ||
            !frameComplete((dir / "denoised").string(), f, k.denoised) ||
            !frameComplete((dir / "final").string(), f, k.final))
            todo.push_back(f);
    }
    return todo;
}

int run(const RunCommand& cmd) {
    const auto start = std::chrono::steady_clock::now();
    FrameRange range;
    Scene scene = loadSceneWithOverrides(cmd.options, range);
    try {
        cmd.denoise.validate();
    } catch (const std::invalid_argument& e) {
        throw InputError(e.what());
    }
    const std::vector<int> referenceFrames = chooseReferenceFrames(cmd, scene, range);
    checkSceneFits(scene, runFramesHeld(cmd.denoise.window, int(referenceFrames.size())));
    const auto threads = limitThreads(cmd.options.threads);
    const std::filesystem::path dir(cmd.outDir);
    createOutputFolder(cmd.outDir);
    const OutputLock lock(dir.string());
    for (const char* sub : {"noisy", "denoised", "final", "reference"})
        if (sub != std::string("reference") || !referenceFrames.empty())
            createOutputFolder((dir / sub).string());
    // A previous run's metrics and report must not sit beside this run's frames if it stops.
    for (const char* stale : {"metrics.csv", "report.html"}) std::filesystem::remove(dir / stale);
    const std::string noisyDir = (dir / "noisy").string(),
                      denoisedDir = (dir / "denoised").string(),
                      finalDir = (dir / "final").string();

    Renderer renderer(scene);
    writeSequence((dir / "noisy" / "sequence.json").string(), sequenceOf(renderer));
    std::map<int, RunFrameKeys> keys;
    for (int f = range.first; f <= range.last; ++f)
        keys[f] = runFrameKeys(renderer.scene(), f, cmd.denoise, cmd.supersample);
    // Only A..B is written; the halo around it (and, on --resume, the windows of the frames
    // left to do) is rendered for the windows' sake. See chunk.h.
    const std::vector<int> todo = framesToDo(cmd, dir, range, keys);
    const std::vector<FrameRange> toRender =
        rangesToRender(todo, cmd.denoise.window, scene.settings.frameCount);
    int pushed = 0, framesToPush = 0;
    for (const FrameRange& r : toRender) framesToPush += r.count();
    auto inRange = [&](int f) { return f >= range.first && f <= range.last; };

    ProgressBar bar("run", framesToPush, cmd.options.quiet);
    PipelineHooks hooks;
    hooks.progress = [&](int done, double fraction) { bar.frameProgress(pushed + done, fraction); };
    hooks.stored = [&](int f) -> std::optional<Frame> {
        if (!cmd.resume || !inRange(f) || !frameComplete(noisyDir, f, keys.at(f).noisy))
            return std::nullopt;
        Frame frame = readFrameExr(framePath(noisyDir, f, "exr"));
        frame.transforms = renderer.transforms(f);
        return frame;
    };
    hooks.rendered = [&](const Frame& frame, const FrameStats& stats) {
        bar.addRays(stats.rays());
        if (!inRange(frame.index)) return;  // the halo
        writeFrameExr(framePath(noisyDir, frame.index, "exr"), frame, {},
                      keys.at(frame.index).noisy, costAttributes(stats.rays(), stats.seconds));
        writeBeautyPng(framePath(noisyDir, frame.index, "png"), frame);
    };
    hooks.wanted = [&](int f) { return std::binary_search(todo.begin(), todo.end(), f); };
    hooks.finished = [&](const PipelineFrame& p) {
        const int i = p.denoised.frame.index;
        writeDenoisedExr(framePath(denoisedDir, i, "exr"), p.denoised, keys.at(i).denoised);
        writeBeautyPng(framePath(denoisedDir, i, "png"), p.denoised.frame);
        FileAttributes cost = costAttributes(p.extraRays, p.supersampleSeconds);
        cost["supersampled_pixels"] = std::to_string(std::count_if(
            p.extraSamples.begin(), p.extraSamples.end(), [](uint32_t e) { return e > 0; }));
        cost["pixels"] = std::to_string(p.extraSamples.size());
        writeFrameExr(framePath(finalDir, i, "exr"), p.final, {}, keys.at(i).final, cost);
        writeBeautyPng(framePath(finalDir, i, "png"), p.final);
    };
    PipelineStats stats;
    for (const FrameRange& r : toRender) {
        stats.add(runPipeline(renderer, r, cmd.denoise, hooks, cmd.supersample));
        pushed += r.count();
    }
    bar.done();

    // References, adaptively supersampled; one already on disk for the same scene, settings
    // and seed is reused.
    double referenceSeconds = 0;
    int referencesReused = 0;
    if (!referenceFrames.empty()) {
        Scene refScene = scene;
        refScene.settings.adaptive = cmd.reference;
        Renderer refRenderer(refScene);
        ProgressBar refBar("references", int(referenceFrames.size()), cmd.options.quiet);
        for (size_t k = 0; k < referenceFrames.size(); ++k) {
            const auto tr = std::chrono::steady_clock::now();
            bool reused = false;
            FrameStats refStats;
            reuseOrRender(
                refRenderer, referenceFrames[k], (dir / "reference").string(), reused, &refStats,
                [&](int tiles, int total) { refBar.frameProgress(int(k), double(tiles) / total); });
            referencesReused += reused;
            refBar.addRays(refStats.rays());
            referenceSeconds += secondsSince(tr);
        }
        refBar.done();
    }
    char stages[256];
    std::snprintf(stages, sizeof stages,
                  "stages: render %.1f s, denoise %.1f s, supersample %.1f s, references %.1f s "
                  "(%d of %d reused); %d of %d frames done now",
                  stats.renderSeconds, stats.denoiseSeconds, stats.supersampleSeconds,
                  referenceSeconds, referencesReused, int(referenceFrames.size()), int(todo.size()),
                  range.count());
    char total[128];
    std::snprintf(total, sizeof total,
                  "wall time %.1f s (beyond the stages: waiting for the writer, MP4, report)",
                  secondsSince(start));
    const RunSummary summary =
        writeRunSummary(dir.string(), range, referenceFrames, scene.settings.framesPerSecond,
                        {"scene: " + scene.path, stages, total});
    if (!cmd.options.quiet) {
        std::fprintf(stderr, "%s\n%s\n", stages, total);
        for (const std::string& line : summary.lines) std::fprintf(stderr, "%s\n", line.c_str());
        std::fputs(summary.csv.c_str(), stderr);
    }
    return 0;
}

}  // namespace

void addRunCommand(CLI::App& app, int& exitCode) {
    auto cmd = std::make_shared<RunCommand>();
    CLI::App* sub = app.add_subcommand(
        "run", "Render, denoise, supersample where prediction fails, compare with references");
    cmd->options.addTo(*sub);
    sub->add_option("-o,--output", cmd->outDir, "Output folder (default mcnr-out)");
    sub->add_option("--reference-frames", cmd->referenceFrames,
                    "Frames to render references for (default: 3 spread out)")
        ->check(nonEmpty("a list of frames (e.g. 3,15,27)"));
    sub->add_flag("--no-reference", cmd->noReference, "No references and no metrics");
    sub->add_flag("--resume", cmd->resume,
                  "Keep the frames already complete in the output folder for the same scene and "
                  "settings; render the rest");
    addDenoiseOptions(*sub, cmd->denoise);
    const std::map<std::string, SupersampleModel> models = {
        {"noise", SupersampleModel::NoiseMatched},
        {"equalise", SupersampleModel::NoiseEqualised},
        {"window", SupersampleModel::WindowPasses}};
    sub->add_option("--supersample", cmd->supersample.model,
                    "Extra samples where prediction failed: noise (the fewest rays for the "
                    "error of bringing every pixel to the averaged pixels' noise, default), "
                    "equalise (every pixel to that noise) or window ((n - accepted) base passes)")
        ->transform(CLI::CheckedTransformer(models, CLI::ignore_case));
    sub->add_option("--supersample-error", cmd->supersample.errorScale,
                    "noise models: the expected error to reach, relative to that of a frame "
                    "averaged over the whole window (default 1.3; above 1: fewer rays)")
        ->check(CLI::PositiveNumber);
    sub->add_option("--max-passes", cmd->supersample.maxPasses,
                    "noise model: at most this many extra base passes per pixel (default 24)")
        ->check(CLI::Range(0, 4096));
    sub->callback([cmd, &exitCode] { exitCode = run(*cmd); });
}

}  // namespace mcnr
