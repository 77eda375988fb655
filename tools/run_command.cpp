#include "run_command.h"

#include <tbb/parallel_invoke.h>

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
#include "tools/frame_writer.h"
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
    ColourDepth colour = ColourDepth::Half;  // of denoised/ and final/
    // The frames written besides the reference frames' (which the metrics read, so all three).
    std::vector<std::string> write = {"final", "denoised", "noisy"};
    int writeQueue = 0;  // frame jobs queued for a writer thread; 0: written as they are made
    bool writes(const char* folder) const {
        return std::find(write.begin(), write.end(), folder) != write.end();
    }
};

// What a write job reads: a copy of its own when it is queued (the pipeline goes on with the
// original), else the original, as an inline job runs before FrameWriter::add returns.
template <class T>
std::shared_ptr<const T> forJob(const T& images, bool queued) {
    if (queued) return std::make_shared<const T>(images);
    return std::shared_ptr<const T>(&images, [](const T*) {});
}

double secondsSince(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

std::vector<int> chooseReferenceFrames(const RunCommand& cmd, const Scene& scene,
                                       FrameRange range) {
    std::vector<int> referenceFrames;
    if (cmd.noReference) return referenceFrames;
    if (!cmd.referenceFrames.empty()) {
        referenceFrames = parseFrameList(cmd.referenceFrames, scene.settings.frameCount, scene.path,
                                         "--reference-frames");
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
// or on --resume those whose files (those --write asks for; all three for a reference frame)
// are not complete with their keys.
std::vector<int> framesToDo(const RunCommand& cmd, const std::filesystem::path& dir,
                            FrameRange range, const std::map<int, RunFrameKeys>& keys,
                            const std::vector<int>& referenceFrames) {
    std::vector<int> todo;
    for (int f = range.first; f <= range.last; ++f) {
        const RunFrameKeys& k = keys.at(f);
        const bool all =
            std::find(referenceFrames.begin(), referenceFrames.end(), f) != referenceFrames.end();
        auto complete = [&](const char* folder, const std::string& key) {
            return (!all && !cmd.writes(folder)) || frameComplete((dir / folder).string(), f, key);
        };
        if (!cmd.resume || !complete("noisy", k.noisy) || !complete("denoised", k.denoised) ||
            !complete("final", k.final))
            todo.push_back(f);
    }
    return todo;
}

struct References {
    double seconds = 0;
    int reused = 0;
};

// References, adaptively supersampled; one already on disk for the same scene, settings and
// seed is reused.
References renderReferences(const RunCommand& cmd, const Scene& scene,
                            const std::filesystem::path& dir, const std::vector<int>& frames) {
    References done;
    if (frames.empty()) return done;
    Scene refScene = scene;
    refScene.settings.adaptive = cmd.reference;
    Renderer refRenderer(refScene);
    ProgressBar bar("references", int(frames.size()), cmd.options.quiet);
    for (size_t k = 0; k < frames.size(); ++k) {
        const auto t = std::chrono::steady_clock::now();
        bool reused = false;
        FrameStats stats;
        reuseOrRender(
            refRenderer, frames[k], (dir / "reference").string(), reused, &stats,
            [&](int tiles, int total) { bar.frameProgress(int(k), double(tiles) / total); });
        done.reused += reused;
        bar.addRays(stats.rays(), stats.seconds);
        done.seconds += secondsSince(t);
    }
    bar.done();
    return done;
}

using BruteForce = References;

// Brute force at equal rays, for the report: each reference frame rendered plainly at the spp
// that casts about as many rays as mcnr's frame took. The rays are read from the frame's files,
// so a resumed run or a chunk picks the same spp and reuses DIR/brute's frame when its key
// (which holds the spp) matches.
BruteForce renderBruteForce(const RunCommand& cmd, const Scene& scene,
                            const std::filesystem::path& dir, const std::vector<int>& frames) {
    BruteForce done;
    if (frames.empty()) return done;
    std::map<int, std::unique_ptr<Renderer>> renderers;  // by spp
    ProgressBar bar("brute force", int(frames.size()), cmd.options.quiet);
    for (size_t k = 0; k < frames.size(); ++k) {
        const auto t = std::chrono::steady_clock::now();
        const int spp =
            bruteForceSpp(scene.settings.samplesPerPixel, frameCost(dir.string(), frames[k]));
        std::unique_ptr<Renderer>& renderer = renderers[spp];
        if (!renderer) {
            Scene bruteScene = scene;
            bruteScene.settings.samplesPerPixel = spp;
            renderer = std::make_unique<Renderer>(std::move(bruteScene));
        }
        bool reused = false;
        FrameStats stats;
        reuseOrRender(
            *renderer, frames[k], bruteForceDir(dir.string()), reused, &stats,
            [&](int tiles, int total) { bar.frameProgress(int(k), double(tiles) / total); },
            {{"spp", std::to_string(spp)}});
        done.reused += reused;
        bar.addRays(stats.rays(), stats.seconds);
        done.seconds += secondsSince(t);
    }
    bar.done();
    return done;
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
    const std::vector<int> referenceFrames = chooseReferenceFrames(cmd, scene, range);
    if (!cmd.writes("final"))
        throw InputError(
            "--write: expected final among the folders (the product, which the "
            "metrics, --resume and gather read)");
    checkSceneFits(scene, runFramesHeld(cmd.denoise.window, cmd.writeQueue));
    const auto threads = limitThreads(cmd.options.threads);
    const std::filesystem::path dir(cmd.outDir);
    createOutputFolder(cmd.outDir);
    const OutputLock lock(dir.string());
    for (const char* sub : {"noisy", "denoised", "final"}) createOutputFolder((dir / sub).string());
    if (!referenceFrames.empty())
        for (const char* sub : {"reference", "brute"}) createOutputFolder((dir / sub).string());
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
    const std::vector<int> todo = framesToDo(cmd, dir, range, keys, referenceFrames);
    const std::vector<FrameRange> toRender =
        rangesToRender(todo, cmd.denoise.window, scene.settings.frameCount);
    int pushed = 0, framesToPush = 0;
    for (const FrameRange& r : toRender) framesToPush += r.count();
    auto inRange = [&](int f) { return f >= range.first && f <= range.last; };

    auto isReference = [&](int f) {
        return std::find(referenceFrames.begin(), referenceFrames.end(), f) !=
               referenceFrames.end();
    };
    // The base render's cost of the frames being denoised, for the final frames' headers: as
    // rendered now, or as recorded in the noisy file read back on --resume.
    std::map<int, FrameStats> renderCost;
    auto baseCost = [&](int f) {
        FrameStats c;
        if (auto it = renderCost.find(f); it != renderCost.end()) {
            c = it->second;
            renderCost.erase(it);
        } else {
            const FileAttributes a = readFileAttributes(framePath(noisyDir, f, "exr"));
            c.intersectRays = a.count("rays") ? std::stoull(a.at("rays")) : 0;
            c.seconds = a.count("seconds") ? std::stod(a.at("seconds")) : 0.0;
        }
        return c;
    };

    ProgressBar bar("run", framesToPush, cmd.options.quiet);
    bar.announce(describeJob(scene, frames, cmd.outDir));
    // Each frame's files are written as soon as they are made, OpenEXR's threads compressing
    // them in parallel: the stages keep every core busy, so a writer thread overlapped with
    // them gained no time and held up to three frames more (docs/memory.md, session 20).
    // --write-queue N writes on a thread of its own instead, N jobs queued besides the one
    // being written (for a slow file system, or cores the stages leave idle).
    FrameWriter writer(size_t(cmd.writeQueue));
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
        bar.addRays(stats.rays(), stats.seconds);
        if (!inRange(frame.index)) return;  // the halo
        renderCost[frame.index] = stats;
        if (!cmd.writes("noisy") && !isReference(frame.index)) return;
        // Float: `mcnr denoise` and --resume read these back and must see what was rendered.
        ExrHeader header =
            exrHeaderFor(renderer, keys.at(frame.index).noisy, ColourDepth::Float, stats.seconds);
        header.attributes = costAttributes(stats.rays(), stats.seconds);
        // The frame itself goes on into the denoiser's window.
        writer.add([f = forJob(frame, cmd.writeQueue > 0), header,
                    exr = framePath(noisyDir, frame.index, "exr"),
                    png = framePath(noisyDir, frame.index, "png")] {
            tbb::parallel_invoke([&] { writeFrameExr(exr, *f, header); },
                                 [&] { writeBeautyPng(png, *f); });
        });
    };
    hooks.wanted = [&](int f) { return std::binary_search(todo.begin(), todo.end(), f); };
    hooks.denoised = [&](const DenoisedFrame& denoised) {
        const int i = denoised.frame.index;
        if (!cmd.writes("denoised") && !isReference(i)) return;
        // The final frame is made from it in place once this returns.
        ExrHeader header = exrHeaderFor(renderer, keys.at(i).denoised, cmd.colour);
        writer.add([d = forJob(denoised, cmd.writeQueue > 0), header,
                    exr = framePath(denoisedDir, i, "exr"),
                    png = framePath(denoisedDir, i, "png")] {
            tbb::parallel_invoke([&] { writeDenoisedExr(exr, *d, header); },
                                 [&] { writeBeautyPng(png, d->frame); });
        });
    };
    hooks.finished = [&](PipelineFrame& p) {
        const int i = p.denoised.frame.index;
        // Its time: the render and the supersampling (the denoiser's share is not timed). The
        // base render's cost too, for when noisy/ is not written.
        const FrameStats base = baseCost(i);
        ExrHeader header = exrHeaderFor(renderer, keys.at(i).final, cmd.colour,
                                        base.seconds + p.supersampleSeconds);
        header.attributes = costAttributes(p.extraRays, p.supersampleSeconds);
        header.attributes["supersampled_pixels"] = std::to_string(std::count_if(
            p.extraSamples.begin(), p.extraSamples.end(), [](uint32_t e) { return e > 0; }));
        header.attributes["pixels"] = std::to_string(p.extraSamples.size());
        header.attributes["base_rays"] = std::to_string(base.rays());
        writer.add([final = std::move(p.final), header, exr = framePath(finalDir, i, "exr"),
                    png = framePath(finalDir, i, "png")] {
            tbb::parallel_invoke([&] { writeFrameExr(exr, final, header); },
                                 [&] { writeBeautyPng(png, final); });
        });
    };
    // Why each prediction was dropped is read only by the denoised bookkeeping files and the
    // reference metrics (the denoised frames of reference frames are written too).
    DenoiseOptions denoise = cmd.denoise;
    denoise.dropReasons = cmd.writes("denoised") || !referenceFrames.empty();
    PipelineStats stats;
    for (const FrameRange& r : toRender) {
        stats.add(runPipeline(renderer, r, denoise, hooks, cmd.supersample));
        pushed += r.count();
    }
    writer.finish();
    bar.done();

    const References refs = renderReferences(cmd, scene, dir, referenceFrames);
    const BruteForce brute = renderBruteForce(cmd, scene, dir, referenceFrames);
    char renderNote[96], reused[64], bruteReused[64], done[64], writing[96];
    if (cmd.writeQueue > 0)
        std::snprintf(writing, sizeof writing,
                      "on a thread of its own; the stages waited %.1f s for it",
                      writer.waitSeconds());
    else
        std::snprintf(writing, sizeof writing, "as each frame was made");
    std::snprintf(renderNote, sizeof renderNote, "%.2f Mrays/s", bar.mraysPerSecond());
    std::snprintf(reused, sizeof reused, "%d of %d reused", refs.reused,
                  int(referenceFrames.size()));
    std::snprintf(bruteReused, sizeof bruteReused, "%d of %d reused", brute.reused,
                  int(referenceFrames.size()));
    std::snprintf(done, sizeof done, "%d of %d frames done now", int(todo.size()), range.count());
    Report head;
    head.scene = scene.path;
    head.stages = {{"render", stats.renderSeconds, renderNote + std::string("; ") + done},
                   {"denoise", stats.denoiseSeconds, ""},
                   {"supersample", stats.supersampleSeconds, ""},
                   {"references", refs.seconds, reused},
                   {"brute force at equal rays", brute.seconds,
                    bruteReused + std::string("; for the metrics only")},
                   {"writing frames", writer.writeSeconds(), writing}};
    char stages[512];
    std::snprintf(stages, sizeof stages,
                  "stages: render %.1f s (%s), denoise %.1f s, supersample %.1f s, references "
                  "%.1f s (%s), brute force at equal rays %.1f s (%s); %s; writing frames %.1f s "
                  "(%s)",
                  stats.renderSeconds, renderNote, stats.denoiseSeconds, stats.supersampleSeconds,
                  refs.seconds, reused, brute.seconds, bruteReused, done, writer.writeSeconds(),
                  writing);
    head.wallSeconds = secondsSince(start);
    char total[128];
    std::snprintf(total, sizeof total,
                  "wall time %.1f s (beyond the stages: waiting for the writer, MP4, report)",
                  head.wallSeconds);
    head.summary = {describeJob(scene, frames, cmd.outDir)};
    const RunSummary summary = writeRunSummary(dir.string(), range, referenceFrames,
                                               scene.settings.framesPerSecond, std::move(head));
    if (!cmd.options.quiet) {
        std::fprintf(stderr, "%s\n%s\n", stages, total);
        for (const std::string& line : summary.lines) std::fprintf(stderr, "%s\n", line.c_str());
        std::fputs(summary.csv.c_str(), stderr);
        std::fprintf(stderr, "report: %s\n", (dir / "report.html").c_str());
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
                    "Frames to render references of, e.g. 5,15,25 (default: 3 spread out)")
        ->type_name("LIST")
        ->check(nonEmpty("a list of frames (e.g. 3,15,27)"));
    sub->add_flag("--no-reference", cmd->noReference, "No references and no metrics");
    sub->add_flag("--resume", cmd->resume,
                  "Keep the frames already complete in the output folder for the same scene and "
                  "settings; render the rest");
    addDenoiseOptions(*sub, cmd->denoise);
    addColourDepthOption(*sub, cmd->colour);
    sub->add_option("--write", cmd->write,
                    "Frames to write, comma-separated: final (the product), denoised, noisy (for "
                    "study; `mcnr denoise` reads noisy/); the reference frames are written in all "
                    "three (default final,denoised,noisy)")
        ->type_name("FOLDERS")
        ->delimiter(',')
        ->check(CLI::IsMember({"final", "denoised", "noisy"}).description(""));
    sub->add_option("--write-queue", cmd->writeQueue,
                    "Write on a thread of its own, overlapped with the stages, with N frame jobs "
                    "queued (each holds a frame: 0.3 GB at 1080p); 0 writes each frame as it is "
                    "made (default 0)")
        ->check(CLI::Range(0, 16).description(""))
        ->type_name("N");
    const std::map<std::string, SupersampleModel> models = {
        {"noise", SupersampleModel::NoiseMatched},
        {"equalise", SupersampleModel::NoiseEqualised},
        {"window", SupersampleModel::WindowPasses}};
    sub->add_option("--supersample", cmd->supersample.model,
                    "Extra samples where prediction failed: noise (the fewest rays for the "
                    "error of bringing every pixel to the averaged pixels' noise), equalise "
                    "(every pixel to that noise) or window ((n - accepted) base passes) (default "
                    "noise)")
        ->transform(CLI::CheckedTransformer(models, CLI::ignore_case).description(""))
        ->type_name("MODEL");
    sub->add_option("--supersample-error", cmd->supersample.errorScale,
                    "noise models: the expected error to reach, relative to that of a frame "
                    "averaged over the whole window; above 1: fewer rays (default 1.3)")
        ->check(CLI::Validator(CLI::PositiveNumber).description(""))
        ->type_name("E");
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
