#include "run_command.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>

#include "renderer/integrator.h"
#include "tools/denoise_command.h"
#include "tools/frame_io.h"
#include "tools/metrics.h"
#include "tools/pipeline.h"
#include "tools/progress.h"
#include "tools/render_options.h"
#include "tools/report.h"

namespace mcnr {
namespace {

struct RunCommand {
    RenderOptions options;
    std::string outDir = "mcnr-out";
    std::string referenceFrames;  // empty: three spread over the range
    bool noReference = false;
    DenoiseOptions denoise;
    SupersampleOptions supersample;
    AdaptiveSampling reference{0.02f, 16, 1024};
    ColourDepth colour = ColourDepth::Half;                           // of denoised/ and final/
    std::vector<std::string> write = {"final", "denoised", "noisy"};  // the folders written
};

double secondsSince(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// Per frame, what the metrics need of it.
struct FrameRecord {
    Frame noisy, denoised, final;
    std::vector<uint8_t> predictable;
    std::vector<uint32_t> extraSamples;
    uint64_t baseRays = 0, extraRays = 0;
    double seconds = 0.0;
};

int run(const RunCommand& cmd) {
    const auto start = std::chrono::steady_clock::now();
    FrameRange range;
    Scene scene = loadSceneWithOverrides(cmd.options, range);
    try {
        cmd.denoise.validate();
    } catch (const std::invalid_argument& e) {
        throw InputError(e.what());
    }
    std::vector<int> referenceFrames;
    if (!cmd.noReference) {
        if (!cmd.referenceFrames.empty()) {
            referenceFrames =
                parseFrameList(cmd.referenceFrames, scene.settings.frameCount, scene.path);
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
    auto writes = [&](const char* folder) {
        return std::find(cmd.write.begin(), cmd.write.end(), folder) != cmd.write.end();
    };
    const bool writeNoisy = writes("noisy"), writeDenoised = writes("denoised"),
               writeFinal = writes("final");
    const auto threads = limitThreads(cmd.options.threads);
    const std::filesystem::path dir(cmd.outDir);
    for (const char* sub : {"noisy", "denoised", "final"})
        if (writes(sub)) std::filesystem::create_directories(dir / sub);
    if (!referenceFrames.empty()) std::filesystem::create_directories(dir / "reference");

    Renderer renderer(scene);
    if (writeNoisy) writeSequence((dir / "noisy" / "sequence.json").string(), sequenceOf(renderer));
    std::map<int, FrameRecord> kept;
    std::map<int, double> renderSeconds;  // of the frames in the window, for the final headers  //
                                          // the reference frames' images, for the metrics
    ProgressBar bar("run", range.count(), cmd.options.quiet);
    PipelineHooks hooks;
    hooks.progress = [&](int done, double fraction) { bar.frameProgress(done, fraction); };
    hooks.rendered = [&](const Frame& frame, const FrameStats& stats) {
        bar.addRays(stats.rays());
        renderSeconds[frame.index] = stats.seconds;
        if (writeNoisy) {
            // Float: `mcnr denoise` reads these back and must see what the denoiser saw here.
            writeFrameExr(framePath((dir / "noisy").string(), frame.index, "exr"), frame,
                          exrHeaderFor(renderer, frame.index, ColourDepth::Float, stats.seconds));
            writeBeautyPng(framePath((dir / "noisy").string(), frame.index, "png"), frame);
        }
        if (std::find(referenceFrames.begin(), referenceFrames.end(), frame.index) !=
            referenceFrames.end()) {
            kept[frame.index].noisy = frame;
            kept[frame.index].baseRays = stats.rays();
            kept[frame.index].seconds = stats.seconds;
        }
    };
    hooks.finished = [&](const PipelineFrame& p) {
        const int i = p.denoised.frame.index;
        if (writeDenoised) {
            writeDenoisedExr(framePath((dir / "denoised").string(), i, "exr"), p.denoised,
                             exrHeaderFor(renderer, i, cmd.colour));
            writeBeautyPng(framePath((dir / "denoised").string(), i, "png"), p.denoised.frame);
        }
        if (writeFinal) {
            // Its time: the render and the supersampling (the denoiser's share is not timed).
            writeFrameExr(
                framePath((dir / "final").string(), i, "exr"), p.final,
                exrHeaderFor(renderer, i, cmd.colour, renderSeconds[i] + p.supersampleSeconds));
            writeBeautyPng(framePath((dir / "final").string(), i, "png"), p.final);
        }
        renderSeconds.erase(i);
        if (kept.count(i)) {
            FrameRecord& r = kept[i];
            r.denoised = p.denoised.frame;
            r.final = p.final;
            r.predictable = predictableMask(p.denoised);
            r.extraRays = p.extraRays;
            r.seconds += p.supersampleSeconds;
            r.extraSamples = p.extraSamples;
        }
    };
    const PipelineStats stats = runPipeline(renderer, range, cmd.denoise, hooks, cmd.supersample);
    bar.done();

    // References, adaptively supersampled, and the metrics against them.
    double referenceSeconds = 0;
    int referencesReused = 0;
    const std::string csvPath = (dir / "metrics.csv").string();
    std::string csv =
        "frame,region,snr_noisy_db,snr_denoised_db,snr_final_db,psnr_final_db,rays,seconds,"
        "snr_final_refcorr_db\n";
    std::vector<Frame> references;
    std::vector<ReportFrame> report;
    if (!referenceFrames.empty()) {
        Scene refScene = scene;
        refScene.settings.adaptive = cmd.reference;
        Renderer refRenderer(refScene);
        ProgressBar refBar("references", int(referenceFrames.size()), cmd.options.quiet);
        for (size_t k = 0; k < referenceFrames.size(); ++k) {
            const int f = referenceFrames[k];
            const auto tr = std::chrono::steady_clock::now();
            // A reference already on disk for the same scene, settings and seed is reused.
            bool reused = false;
            FrameStats refStats;
            references.push_back(reuseOrRender(refRenderer, f, (dir / "reference").string(), reused,
                                               &refStats, [&](int tiles, int total) {
                                                   refBar.frameProgress(int(k),
                                                                        double(tiles) / total);
                                               }));
            referencesReused += reused;
            refBar.addRays(refStats.rays());
            const Frame& ref = references.back();
            referenceSeconds += secondsSince(tr);
            const FrameRecord& r = kept.at(f);
            std::vector<uint8_t> notPredictable(r.predictable.size());
            for (size_t p = 0; p < notPredictable.size(); ++p)
                notPredictable[p] = !r.predictable[p];
            for (Region region : {Region::All, Region::Predictable, Region::NotPredictable}) {
                const std::vector<uint8_t>* mask = region == Region::All ? nullptr
                                                   : region == Region::Predictable
                                                       ? &r.predictable
                                                       : &notPredictable;
                const ErrorSums noisy = errorSums(r.noisy.beauty, ref.beauty, mask);
                const ErrorSums den = errorSums(r.denoised.beauty, ref.beauty, mask);
                // The final SNR also with the reference's own noise taken out of the error.
                const ErrorSums fin =
                    errorSums(r.final.beauty, ref.beauty, mask, &ref.beautyVariance);
                char line[256];
                std::snprintf(line, sizeof line, "%d,%s,%.3f,%.3f,%.3f,%.3f,%llu,%.3f,%.3f\n", f,
                              regionName(region), noisy.snrDb(), den.snrDb(), fin.snrDb(),
                              fin.psnrDb(), (unsigned long long)(r.baseRays + r.extraRays),
                              r.seconds, fin.snrDbCorrected());
                csv += line;
                if (region == Region::All)
                    report.push_back({f, &r.noisy, &r.final, nullptr, r.extraSamples, noisy.snrDb(),
                                      den.snrDb(), fin.snrDb()});
            }
        }
        refBar.done();
        for (size_t k = 0; k < report.size(); ++k) report[k].reference = &references[k];
    }
    writeAtomically(csvPath, [&](const std::string& tmp) {
        std::ofstream out(tmp);
        out << csv;
        out.close();
        if (!out) throw std::runtime_error(csvPath + ": cannot write");
    });
    char stages[256], rays[256];
    std::snprintf(stages, sizeof stages,
                  "stages: render %.1f s, denoise %.1f s, supersample %.1f s, references %.1f s "
                  "(%d of %d reused)",
                  stats.renderSeconds, stats.denoiseSeconds, stats.supersampleSeconds,
                  referenceSeconds, referencesReused, int(referenceFrames.size()));
    std::snprintf(
        rays, sizeof rays,
        "supersampled %.1f%% of pixels; rays %.3g base + %.3g extra = %.2fx the base render",
        100.0 * stats.supersampledFraction(), double(stats.baseRays), double(stats.extraRays),
        stats.rayRatio());
    std::string whyNoVideo = "--write has no noisy or no final";
    const std::string video = writeNoisy && writeFinal
                                  ? writeComparisonMp4(dir.string(), range.first, range.last,
                                                       scene.settings.framesPerSecond, whyNoVideo)
                                  : "";
    const std::string videoLine = video.empty() ? "no MP4: " + whyNoVideo : "MP4: " + video;
    char total[128];
    std::snprintf(total, sizeof total,
                  "wall time %.1f s (the rest of the stages' sum: writing files, MP4, report)",
                  secondsSince(start));
    writeReport(dir.string(), report, csv, {"scene: " + scene.path, stages, total, rays, videoLine},
                video);
    if (!cmd.options.quiet) {
        std::fprintf(stderr, "%s\n%s\n%s\n%s\n", stages, total, rays, videoLine.c_str());
        std::fputs(csv.c_str(), stderr);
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
                    "Frames to render references for (default: 3 spread out)");
    sub->add_flag("--no-reference", cmd->noReference, "No references and no metrics");
    addDenoiseOptions(*sub, cmd->denoise);
    addColourDepthOption(*sub, cmd->colour);
    sub->add_option("--write", cmd->write,
                    "Folders to write, comma-separated: final (the product), denoised, noisy (for "
                    "study; `mcnr denoise` reads noisy/). Default: final,denoised,noisy")
        ->delimiter(',')
        ->check(CLI::IsMember({"final", "denoised", "noisy"}));
    const std::map<std::string, SupersampleModel> models = {
        {"noise", SupersampleModel::NoiseMatched}, {"window", SupersampleModel::WindowPasses}};
    sub->add_option("--supersample", cmd->supersample.model,
                    "Extra samples where prediction failed: noise (to the averaged pixels' noise, "
                    "default) or "
                    "window ((n - accepted) base passes)")
        ->transform(CLI::CheckedTransformer(models, CLI::ignore_case));
    sub->add_option("--max-passes", cmd->supersample.maxPasses,
                    "noise model: at most this many extra base passes per pixel (default 24)")
        ->check(CLI::Range(0, 4096));
    sub->callback([cmd, &exitCode] { exitCode = run(*cmd); });
}

}  // namespace mcnr
