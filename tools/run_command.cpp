#include "run_command.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
<<<<<<< HEAD
#include <fstream>
#include <limits>
=======
>>>>>>> main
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
    std::string outDir;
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

// The three regions' figures of one reference frame; `brute` may be null.
std::vector<RegionFigures> regionFigures(const FrameRecord& r, const Frame& ref,
                                         const Frame* brute) {
    std::vector<uint8_t> notPredictable(r.predictable.size());
    for (size_t p = 0; p < notPredictable.size(); ++p) notPredictable[p] = !r.predictable[p];
    std::vector<RegionFigures> figures;
    for (Region region : {Region::All, Region::Predictable, Region::NotPredictable}) {
        const std::vector<uint8_t>* mask = region == Region::All           ? nullptr
                                           : region == Region::Predictable ? &r.predictable
                                                                           : &notPredictable;
        RegionFigures g;
        g.region = region;
        g.pixels = mask ? size_t(std::count(mask->begin(), mask->end(), 1)) : ref.pixelCount();
        const ErrorSums noisy = errorSums(r.noisy.beauty, ref.beauty, mask);
        const ErrorSums den = errorSums(r.denoised.beauty, ref.beauty, mask);
        // The final SNR also with the reference's own noise taken out of the error.
        const ErrorSums fin = errorSums(r.final.beauty, ref.beauty, mask, &ref.beautyVariance);
        g.snrNoisy = noisy.snrDb();
        g.snrDenoised = den.snrDb();
        g.snrFinal = fin.snrDb();
        g.psnrFinal = fin.psnrDb();
        g.snrFinalRefcorr = fin.snrDbCorrected();
        g.snrBrute = brute ? errorSums(brute->beauty, ref.beauty, mask).snrDb()
                           : std::numeric_limits<double>::quiet_NaN();
        figures.push_back(g);
    }
    return figures;
}

int run(const RunCommand& cmd) {
    const auto start = std::chrono::steady_clock::now();
    std::vector<int> frames;
    Scene scene = loadSceneWithOverrides(cmd.options, frames);
    const FrameRange range = consecutiveFrames(frames, "--frames");
    try {
        cmd.denoise.validate();
    } catch (const std::invalid_argument& e) {
        throw InputError(e.what());
    }
<<<<<<< HEAD
    std::vector<int> referenceFrames;
    if (!cmd.noReference) {
        if (!cmd.referenceFrames.empty()) {
            referenceFrames = parseFrameList(cmd.referenceFrames, scene.settings.frameCount,
                                             scene.path, "--reference-frames");
            for (int f : referenceFrames)
                if (f < range.first || f > range.last)
                    throw InputError("--reference-frames: expected frames within --frames " +
                                     std::to_string(range.first) + "-" +
                                     std::to_string(range.last) + ", found " + std::to_string(f));
        } else {
            for (int k = 1; k <= 5; k += 2)
                referenceFrames.push_back(range.first + range.count() * k / 6);
            referenceFrames.erase(std::unique(referenceFrames.begin(), referenceFrames.end()),
                                  referenceFrames.end());
        }
    }
=======
    const std::vector<int> referenceFrames = chooseReferenceFrames(cmd, scene, range);
    checkSceneFits(scene, runFramesHeld(cmd.denoise.window, int(referenceFrames.size())));
>>>>>>> main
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
<<<<<<< HEAD
    std::map<int, FrameRecord> kept;  // the reference frames' images, for the metrics
    ProgressBar bar("run", range.count(), cmd.options.quiet);
    bar.announce(describeJob(scene, frames, cmd.outDir));
=======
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
>>>>>>> main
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
<<<<<<< HEAD
        bar.addRays(stats.rays(), stats.seconds);
        writeFrameExr(framePath((dir / "noisy").string(), frame.index, "exr"), frame);
        writeBeautyPng(framePath((dir / "noisy").string(), frame.index, "png"), frame);
        if (std::find(referenceFrames.begin(), referenceFrames.end(), frame.index) !=
            referenceFrames.end()) {
            kept[frame.index].noisy = frame;
            kept[frame.index].baseRays = stats.rays();
            kept[frame.index].seconds = stats.seconds;
        }
=======
        bar.addRays(stats.rays());
        if (!inRange(frame.index)) return;  // the halo
        writeFrameExr(framePath(noisyDir, frame.index, "exr"), frame, {},
                      keys.at(frame.index).noisy, costAttributes(stats.rays(), stats.seconds));
        writeBeautyPng(framePath(noisyDir, frame.index, "png"), frame);
>>>>>>> main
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

<<<<<<< HEAD
    // References, adaptively supersampled; brute force with as many rays as mcnr took (a
    // plain render at spp x mcnr's ray ratio of the frame), and the metrics against them.
    double referenceSeconds = 0, bruteSeconds = 0;
    int referencesReused = 0;
    std::vector<Frame> references;
    Report report;
=======
    // References, adaptively supersampled; one already on disk for the same scene, settings
    // and seed is reused.
    double referenceSeconds = 0;
    int referencesReused = 0;
>>>>>>> main
    if (!referenceFrames.empty()) {
        Scene refScene = scene;
        refScene.settings.adaptive = cmd.reference;
        Renderer refRenderer(refScene);
        std::map<int, std::unique_ptr<Renderer>> bruteRenderers;  // by spp
        ProgressBar refBar("references", int(referenceFrames.size()), cmd.options.quiet);
        references.reserve(referenceFrames.size());
        for (size_t k = 0; k < referenceFrames.size(); ++k) {
            const auto tr = std::chrono::steady_clock::now();
            bool reused = false;
            FrameStats refStats;
            reuseOrRender(
                refRenderer, referenceFrames[k], (dir / "reference").string(), reused, &refStats,
                [&](int tiles, int total) { refBar.frameProgress(int(k), double(tiles) / total); });
            referencesReused += reused;
<<<<<<< HEAD
            refBar.addRays(refStats.rays(), refStats.seconds);
            referenceSeconds += secondsSince(tr);

            const FrameRecord& r = kept.at(f);
            ReportFrame rf;
            rf.frame = f;
            rf.rays = r.baseRays + r.extraRays;
            rf.seconds = r.seconds;
            rf.extraSamples = r.extraSamples;
            const double ratio = r.baseRays ? double(rf.rays) / double(r.baseRays) : 1.0;
            rf.bruteSpp = std::max(1, int(std::lround(scene.settings.samplesPerPixel * ratio)));
            const auto tb = std::chrono::steady_clock::now();
            std::unique_ptr<Renderer>& brute = bruteRenderers[rf.bruteSpp];
            if (!brute) {
                Scene bruteScene = scene;
                bruteScene.settings.samplesPerPixel = rf.bruteSpp;
                brute = std::make_unique<Renderer>(std::move(bruteScene));
            }
            FrameStats bruteStats;
            const Frame bruteFrame = brute->renderFrame(f, &bruteStats);
            rf.bruteRays = bruteStats.rays();
            bruteSeconds += secondsSince(tb);
            rf.regions = regionFigures(r, references.back(), &bruteFrame);
            report.frames.push_back(std::move(rf));
        }
        refBar.done();
        for (size_t k = 0; k < report.frames.size(); ++k) {
            const FrameRecord& r = kept.at(report.frames[k].frame);
            report.frames[k].noisy = &r.noisy;
            report.frames[k].final = &r.final;
            report.frames[k].reference = &references[k];
        }
    }
    const std::string csv = metricsCsv(report.frames);
    const std::string csvPath = (dir / "metrics.csv").string();
    writeAtomically(csvPath, [&](const std::string& tmp) {
        std::ofstream out(tmp);
        out << csv;
        out.close();
        if (!out) throw std::runtime_error(csvPath + ": cannot write");
    });
    char renderNote[96], reused[64], stages[320], rays[256];
    std::snprintf(renderNote, sizeof renderNote, "%.2f Mrays/s", bar.mraysPerSecond());
    std::snprintf(reused, sizeof reused, "%d of %d reused", referencesReused,
                  int(referenceFrames.size()));
    report.stages = {{"render", stats.renderSeconds, renderNote},
                     {"denoise", stats.denoiseSeconds, ""},
                     {"supersample", stats.supersampleSeconds, ""},
                     {"references", referenceSeconds, reused},
                     {"brute force at equal rays", bruteSeconds, "for the metrics only"}};
    std::snprintf(stages, sizeof stages,
                  "stages: render %.1f s (%.2f Mrays/s), denoise %.1f s, supersample %.1f s, "
                  "references %.1f s (%s), brute force at equal rays %.1f s",
                  stats.renderSeconds, bar.mraysPerSecond(), stats.denoiseSeconds,
                  stats.supersampleSeconds, referenceSeconds, reused, bruteSeconds);
    std::snprintf(
        rays, sizeof rays,
        "supersampled %.1f%% of pixels; rays %.3g base + %.3g extra = %.2fx the base render",
        100.0 * stats.supersampledFraction(), double(stats.baseRays), double(stats.extraRays),
        stats.rayRatio());
    std::string whyNoVideo;
    report.video = writeComparisonMp4(dir.string(), range.first, range.last,
                                      scene.settings.framesPerSecond, whyNoVideo);
    const std::string videoLine =
        report.video.empty() ? "no MP4: " + whyNoVideo : "MP4: " + report.video;
    report.scene = scene.path;
    report.wallSeconds = secondsSince(start);
    char total[128];
    std::snprintf(total, sizeof total,
                  "wall time %.1f s (the rest of the stages' sum: writing files, MP4, report)",
                  report.wallSeconds);
    report.summary = {describeJob(scene, frames, cmd.outDir), rays, videoLine};
    writeReport(dir.string(), report);
    if (!cmd.options.quiet) {
        std::fprintf(stderr, "%s\n%s\n%s\n%s\nreport: %s\n", stages, total, rays, videoLine.c_str(),
                     (dir / "report.html").c_str());
        std::fputs(csv.c_str(), stderr);
=======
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
>>>>>>> main
    }
    return 0;
}

}  // namespace

void addRunCommand(CLI::App& app, int& exitCode) {
    auto cmd = std::make_shared<RunCommand>();
    CLI::App* sub = app.add_subcommand(
        "run", "Render, denoise, supersample where prediction fails, compare with references");
    cmd->options.addTo(*sub);
    cmd->options.addFramesTo(*sub, "Frames to render, consecutive, e.g. 0-19 (default: all)");
    cmd->options.addSppTo(*sub);
    addOutputOption(*sub, cmd->outDir);
    sub->add_option("--reference-frames", cmd->referenceFrames,
<<<<<<< HEAD
                    "Frames to render references of, e.g. 5,15,25 (default: 3 spread out)")
        ->type_name("LIST");
=======
                    "Frames to render references for (default: 3 spread out)")
        ->check(nonEmpty("a list of frames (e.g. 3,15,27)"));
>>>>>>> main
    sub->add_flag("--no-reference", cmd->noReference, "No references and no metrics");
    sub->add_flag("--resume", cmd->resume,
                  "Keep the frames already complete in the output folder for the same scene and "
                  "settings; render the rest");
    addDenoiseOptions(*sub, cmd->denoise);
    const std::map<std::string, SupersampleModel> models = {
        {"noise", SupersampleModel::NoiseMatched}, {"window", SupersampleModel::WindowPasses}};
    sub->add_option("--supersample", cmd->supersample.model,
                    "Extra samples where prediction failed: noise (down to the averaged pixels' "
                    "noise) or window ((n - accepted) base passes) (default noise)")
        ->transform(CLI::CheckedTransformer(models, CLI::ignore_case).description(""))
        ->type_name("MODEL");
    sub->add_option("--max-passes", cmd->supersample.maxPasses,
                    "noise model: at most this many extra base passes per pixel, 0-4096 "
                    "(default 24)")
        ->check(CLI::Range(0, 4096).description(""))
        ->type_name("P");
    sub->footer(
        "Example:\n  mcnr run scenes/paper-gray.json --frames 0-19 -D settings.width=160 "
        "-D settings.height=122 -o gray\n"
        "  writes gray/noisy, denoised, final, reference, metrics.csv, side_by_side_NNNN.png, "
        "noisy_vs_final.mp4 and report.html");
    sub->callback([cmd, &exitCode] { exitCode = run(*cmd); });
}

}  // namespace mcnr
