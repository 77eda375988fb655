#include "bench_command.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "tools/bench.h"
#include "tools/denoise_command.h"
#include "tools/render_options.h"

namespace mcnr {
namespace {

struct BenchCommand {
    RenderOptions options;  // scene, seed, light samples, threads, quiet
    std::string outDir;
    std::string frames;  // empty: 3/10, 5/10 and 7/10 of the sequence (--quick: the middle one)
    int maxSpp = 64;     // --quick: 8
    bool quick = false;
    float relError = 0.01f;
    DenoiseOptions denoise;
};

int run(const BenchCommand& cmd) {
    const auto start = std::chrono::steady_clock::now();
    FrameRange all;
    const Scene scene = loadSceneWithOverrides(cmd.options, all);
    try {
        cmd.denoise.validate();
    } catch (const std::invalid_argument& e) {
        throw InputError(e.what());
    }
    if (cmd.maxSpp < 1) throw InputError("--max-spp: expected a positive integer");
    if (!(cmd.relError > 0.0f)) throw InputError("--rel-error: expected a positive number");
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
    config.referenceDir = (std::filesystem::path(cmd.outDir) / "reference").string();
    if (!cmd.options.quiet)
        config.log = [](const std::string& line) {
            std::fprintf(stderr, "bench: %s\n", line.c_str());
        };
    const auto threads = limitThreads(cmd.options.threads);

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
        std::snprintf(total, sizeof total, "Wall time of the whole bench: %.1f s%s%s.", wall,
                      cmd.quick ? " (--quick)" : "", status.c_str());
        return std::vector<std::string>{"Scene: " + scene.path + ", measured frames " + frames +
                                            ", window n = " + std::to_string(cmd.denoise.window) +
                                            ".",
                                        refs, total};
    };
    // The results so far are written after every spp, so an interrupted run leaves them.
    const BenchResult result = runBench(scene, config, [&](const BenchResult& sofar) {
        const int last = sofar.points.empty() ? 0 : sofar.points.back().spp;
        writeBenchResults(
            cmd.outDir, sofar,
            summary(sofar, " so far; partial: up to " + std::to_string(last) + " spp"));
    });
    writeBenchResults(cmd.outDir, result, summary(result, ""));
    std::fputs(snrCsv(result.points).c_str(), stdout);
    std::printf("\nequal time (whole frame):\n%s",
                equalTimeMarkdown(equalTime(result.points)).c_str());
    return 0;
}

}  // namespace

void addBenchCommand(CLI::App& app, int& exitCode) {
    auto cmd = std::make_shared<BenchCommand>();
    CLI::App* sub = app.add_subcommand(
        "bench", "Sweep spp for brute force and mcnr against references: SNR, rays, seconds");
    cmd->options.addTo(*sub);
    addOutputOption(*sub, cmd->outDir);
    sub->add_flag("--quick", cmd->quick, "Up to 8 spp and one frame: a few minutes");
    sub->add_option("--frames", cmd->frames,
                    "Measured frames, e.g. 9,15,21 (default: 3/10, 5/10 and 7/10 of the sequence)")
        ->type_name("LIST");
    sub->add_option("--max-spp", cmd->maxSpp, "Largest spp of the sweep 1, 2, 4, ... (default 64)")
        ->type_name("N");
    sub->add_option("--rel-error", cmd->relError, "The references' relative error (default 0.01)")
        ->type_name("E");
    addDenoiseOptions(*sub, cmd->denoise);
    sub->footer(
        "Example:\n  mcnr bench --quick -o bench\n"
        "  writes bench/snr_vs_spp.csv, equal_time.csv, the SVG plots and bench.md");
    sub->callback([cmd, &exitCode] { exitCode = run(*cmd); });
}

}  // namespace mcnr
