#include "bench_command.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "tools/bench.h"
#include "tools/denoise_command.h"
#include "tools/memory.h"
#include "tools/output_folder.h"
#include "tools/render_options.h"

namespace mcnr {
namespace {

struct BenchCommand {
    RenderOptions options;            // seed, light samples, threads, quiet (scenePath: unused)
    std::vector<std::string> scenes;  // empty: the default scene
    std::string outDir = "mcnr-bench";
    std::string frames;  // empty: 3/10, 5/10 and 7/10 of the sequence (--quick: the middle one)
    int maxSpp = 64;     // --quick: 8
    bool quick = false;
    float relError = 0.005f;
    DenoiseOptions denoise;
};

// One scene's sweep into `dir`: its CSV tables, plots and bench.md.
BenchResult benchScene(const BenchCommand& cmd, const Scene& scene, const std::string& dir) {
    const auto start = std::chrono::steady_clock::now();
    const int n = scene.settings.frameCount;
    BenchConfig config;
    if (!cmd.frames.empty())
        config.frames = parseFrameList(cmd.frames, n, scene.path);
    else if (cmd.quick)
        config.frames = {n / 2};
    else
        config.frames = {n * 3 / 10, n / 2, n * 7 / 10};
    config.frames.erase(std::unique(config.frames.begin(), config.frames.end()),
                        config.frames.end());
    for (int spp = 1; spp <= (cmd.quick ? std::min(cmd.maxSpp, 8) : cmd.maxSpp); spp *= 2)
        config.spps.push_back(spp);
    config.denoise = cmd.denoise;
    config.reference.relError = cmd.relError;
    config.referenceDir = (std::filesystem::path(dir) / "reference").string();
    if (!cmd.options.quiet)
        config.log =
            [name = std::filesystem::path(scene.path).stem().string()](const std::string& line) {
                std::fprintf(stderr, "bench %s: %s\n", name.c_str(), line.c_str());
            };
    // runBench holds the pipeline's frames, and a noisy copy and a reference per measured frame.
    checkSceneFits(scene, runFramesHeld(cmd.denoise.window, 0) + 2 * int(config.frames.size()));
    createOutputFolder(dir);

    std::string frames;
    for (int f : config.frames) frames += (frames.empty() ? "" : ", ") + std::to_string(f);
    auto summary = [&](const BenchResult& r, const std::string& status) {
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        char refs[160], total[200];
        std::snprintf(
            refs, sizeof refs,
            "References: adaptive, relative error %.3g, %d to %d spp, their own seed; %.1f s.",
            double(config.reference.relError), config.reference.minSpp, config.reference.maxSpp,
            r.referenceSeconds);
        std::snprintf(total, sizeof total, "Wall time of this scene's bench: %.1f s%s%s.", wall,
                      cmd.quick ? " (--quick)" : "", status.c_str());
        return std::vector<std::string>{"Scene: " + scene.path + ", measured frames " + frames +
                                            ", window n = " + std::to_string(cmd.denoise.window) +
                                            ".",
                                        refs, total};
    };
    // The results so far are written after every spp, so an interrupted run leaves them.
    const BenchResult result = runBench(scene, config, [&](const BenchResult& sofar) {
        int last = 0;
        for (const BenchPoint& p : sofar.points) last = std::max(last, p.spp);
        writeBenchResults(
            dir, sofar, summary(sofar, " so far; partial: up to " + std::to_string(last) + " spp"));
    });
    writeBenchResults(dir, result, summary(result, ""));
    return result;
}

int run(const BenchCommand& cmd) {
    const auto start = std::chrono::steady_clock::now();
    try {
        cmd.denoise.validate();
    } catch (const std::invalid_argument& e) {
        throw InputError(e.what());
    }
    if (cmd.maxSpp < 1) throw InputError("--max-spp: expected a positive integer");
    if (!(cmd.relError > 0.0f)) throw InputError("--rel-error: expected a positive number");
    // Every scene is loaded and its frames checked before anything is measured or written.
    std::vector<Scene> scenes;
    std::vector<std::string> names;
    for (const std::string& path : cmd.scenes.empty() ? std::vector<std::string>{""} : cmd.scenes) {
        RenderOptions options = cmd.options;
        options.scenePath = path;
        FrameRange all;
        scenes.push_back(loadSceneWithOverrides(options, all));
        if (!cmd.frames.empty())
            parseFrameList(cmd.frames, scenes.back().settings.frameCount, scenes.back().path);
        names.push_back(std::filesystem::path(scenes.back().path).stem().string());
        if (std::count(names.begin(), names.end(), names.back()) > 1)
            throw InputError(path + ": another scene is also named " + names.back() +
                             "; their results would share DIR/" + names.back());
    }
    const auto threads = limitThreads(cmd.options.threads);
    // One scene: its results in DIR itself, as before; several: in DIR/<scene name>/ each.
    std::vector<SceneBench> results;
    for (size_t k = 0; k < scenes.size(); ++k) {
        const std::string dir = scenes.size() == 1
                                    ? cmd.outDir
                                    : (std::filesystem::path(cmd.outDir) / names[k]).string();
        results.push_back({names[k], benchScene(cmd, scenes[k], dir)});
        std::fputs(("scene " + names[k] + "\n" + snrCsv(results.back().result.points)).c_str(),
                   stdout);
        std::printf("\nequal time (whole frame):\n%s\n",
                    equalTimeMarkdown(equalTime(results.back().result.points)).c_str());
    }
    char total[160];
    std::snprintf(total, sizeof total, "Wall time of the whole bench: %.1f s%s, window n = %d.",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                  cmd.quick ? " (--quick)" : "", cmd.denoise.window);
    std::vector<std::string> notes;
    for (size_t k = 0; k < scenes.size(); ++k)
        notes.push_back("Scene " + names[k] + ": " + scenes[k].path +
                        (scenes.size() > 1 ? " (details in " + names[k] + "/bench.md)" : ""));
    notes.push_back(total);
    writeBenchSummary(cmd.outDir, results, notes);
    return 0;
}

}  // namespace

void addBenchCommand(CLI::App& app, int& exitCode) {
    auto cmd = std::make_shared<BenchCommand>();
    CLI::App* sub = app.add_subcommand(
        "bench", "Sweep spp for brute force and mcnr against references: SNR, rays, seconds");
    sub->add_option("scenes", cmd->scenes,
                    "Scene files (JSON); default scenes/paper-wood.json. With several, each "
                    "scene's results go to DIR/<scene name>/")
        ->type_name("SCENE...");
    addOutputOption(*sub, cmd->outDir);
    sub->add_flag("--quick", cmd->quick, "Up to 8 spp and one frame: a few minutes");
    sub->add_option("--frames", cmd->frames,
                    "Measured frames, e.g. 9,15,21 (default: 3 spread out)")
        ->type_name("LIST")
        ->check(nonEmpty("a list of frames (e.g. 3,15,27)"));
    sub->add_option("--max-spp", cmd->maxSpp, "Largest spp of the sweep 1, 2, 4, ... (default 64)")
        ->type_name("N");
    sub->add_option("--rel-error", cmd->relError, "The references' relative error (default 0.005)")
        ->type_name("E");
    sub->add_option("-D,--define", cmd->options.defines,
                    "Set a value of every scene before it is read, e.g. -D settings.width=160 "
                    "(repeatable)")
        ->type_name("KEY=VALUE")
        ->allow_extra_args(false);
    sub->add_option("--light-samples", cmd->options.lightSamples,
                    "Shadow rays per light per camera sample (default: the scene's)")
        ->type_name("N");
    sub->add_option("--seed", cmd->options.seed, "Random seed (default: the scene's)")
        ->type_name("N")
        ->check(nonNegativeInteger());
    sub->add_option("--threads", cmd->options.threads, "Worker threads (default: all cores)")
        ->type_name("N");
    sub->add_flag("--quiet", cmd->options.quiet, "No progress lines");
    addDenoiseOptions(*sub, cmd->denoise);
    sub->footer(
        "Example:\n  mcnr bench --quick -o bench\n"
        "  writes bench/snr_vs_spp.csv, equal_time.csv, the SVG plots and bench.md");
    sub->callback([cmd, &exitCode] { exitCode = run(*cmd); });
}

}  // namespace mcnr
