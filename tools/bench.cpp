#include "bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "renderer/integrator.h"
#include "tools/frame_io.h"
#include "tools/pipeline.h"
#include "tools/render_options.h"
#include "tools/svg_plot.h"

namespace mcnr {
namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

constexpr Region kRegions[] = {Region::All, Region::Predictable, Region::NotPredictable};

// One method at one spp, summed over the measured frames.
struct Tally {
    ErrorSums sums[3];
    double rays = 0, seconds = 0;  // seconds: set once the run is done
    int frames = 0;

    void add(const Frame& image, const Frame& reference, const std::vector<uint8_t>& predictable,
             double frameRays) {
        std::vector<uint8_t> notPredictable(predictable.size());
        for (size_t p = 0; p < predictable.size(); ++p) notPredictable[p] = !predictable[p];
        const std::vector<uint8_t>* masks[3] = {nullptr, &predictable, &notPredictable};
        for (int r = 0; r < 3; ++r) {
            const ErrorSums e =
                errorSums(image.beauty, reference.beauty, masks[r], &reference.beautyVariance);
            sums[r].signal += e.signal;
            sums[r].referenceNoise += e.referenceNoise;
            sums[r].error += e.error;
            sums[r].peak = std::max(sums[r].peak, e.peak);
            sums[r].values += e.values;
        }
        rays += frameRays;
        ++frames;
    }
    void appendTo(std::vector<BenchPoint>& points, const char* method, int spp) const {
        for (int r = 0; r < 3; ++r)
            points.push_back({method, spp, kRegions[r], sums[r].snrDb(), rays / frames,
                              seconds / frames, sums[r].snrDbCorrected()});
    }
};

std::string format(const char* pattern, auto... values) {
    char line[512];
    std::snprintf(line, sizeof line, pattern, values...);
    return line;
}

const BenchPoint* find(const std::vector<BenchPoint>& points, const std::string& method, int spp,
                       Region region) {
    for (const BenchPoint& p : points)
        if (p.method == method && p.spp == spp && p.region == region) return &p;
    return nullptr;
}

double median(std::vector<double> values) {
    std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
    return values[values.size() / 2];
}

Scene atSpp(const Scene& scene, int spp) {
    Scene s = scene;
    s.settings.samplesPerPixel = spp;
    s.settings.adaptive.reset();
    return s;
}

// Brute force alone at one spp: the measured frames only, each frame's time the median of at
// least three renders (of the frames in turn, or of the one frame again: the pixels are the
// same each time).
Tally renderBrute(const Scene& scene, int spp, const std::vector<int>& frames,
                  const std::map<int, Frame>& references,
                  const std::map<int, std::vector<uint8_t>>& predictable) {
    Renderer renderer(atSpp(scene, spp));
    Tally brute;
    std::vector<double> renderSeconds;
    const size_t repeats = (2 + frames.size()) / frames.size();  // ceil(3 / frames)
    for (int f : frames)
        for (size_t k = 0; k < repeats; ++k) {
            FrameStats stats;
            const Frame image = renderer.renderFrame(f, &stats);
            if (k == 0) brute.add(image, references.at(f), predictable.at(f), double(stats.rays()));
            renderSeconds.push_back(stats.seconds);
        }
    brute.seconds = median(renderSeconds) * brute.frames;
    return brute;
}

// "| brute spp | seconds | brute dB | mcnr dB | difference |", or the reason mcnr has none.
std::string equalTimeCells(const EqualTimeRow& r) {
    return format("| %d | %.3f | %.2f | ", r.bruteSpp, r.seconds, r.bruteSnrDb) +
           (r.mcnrSnrDb ? format("%.2f | %+.2f |", *r.mcnrSnrDb, *r.mcnrSnrDb - r.bruteSnrDb)
                        : "(" + std::string(r.note) + ") | |");
}

// The fastest and the slowest mcnr point (whole frame), in seconds per frame.
std::pair<double, double> mcnrSecondsRange(const std::vector<BenchPoint>& mcnr) {
    double lo = INFINITY, hi = 0;
    for (const BenchPoint& p : mcnr)
        if (p.region == Region::All && p.seconds > 0) {
            lo = std::min(lo, p.seconds);
            hi = std::max(hi, p.seconds);
        }
    return {lo, hi};
}

}  // namespace

BenchResult runBench(const Scene& scene, const BenchConfig& config,
                     const std::function<void(const BenchResult&)>& partial) {
    const int frameCount = scene.settings.frameCount;
    if (config.frames.empty() || config.spps.empty())
        throw InputError("bench: expected at least one frame and one spp");
    for (int f : config.frames)
        if (f < 0 || f >= frameCount)
            throw InputError("bench: frame " + std::to_string(f) + " is outside 0-" +
                             std::to_string(frameCount - 1));
    auto say = [&](const std::string& line) {
        if (config.log) config.log(line);
    };
    auto measured = [&](int f) {
        return std::find(config.frames.begin(), config.frames.end(), f) != config.frames.end();
    };
    BenchResult result;

    // The references, once, shared by every point of both methods.
    std::map<int, Frame> references;
    {
        Scene refScene = scene;
        refScene.settings.adaptive = config.reference;
        refScene.settings.seed += config.referenceSeedOffset;
        Renderer renderer(refScene);
        for (int f : config.frames) {
            const auto t = Clock::now();
            // One already on disk for the same scene, settings and seed is reused.
            bool reuse = false;
            references[f] = reuseOrRender(renderer, f, config.referenceDir, reuse);
            const double s = secondsSince(t);
            result.referenceSeconds += s;
            say(format("reference frame %d: %.1f s%s", f, s, reuse ? " (reused)" : ""));
        }
    }

    // Every measured frame's window, rendered once per spp.
    const int half = config.denoise.window / 2;
    const FrameRange range{std::max(0, config.frames.front() - half),
                           std::min(frameCount - 1, config.frames.back() + half)};
    std::map<int, std::vector<uint8_t>> predictable;  // from the first spp, for every point
    std::vector<BenchPoint> brutePoints, mcnrPoints;
    for (int spp : config.spps) {
        Renderer renderer(atSpp(scene, spp));
        Tally brute, mcnr;
        std::map<int, std::pair<Frame, FrameStats>> noisy;
        auto last = Clock::now();  // when the pipeline last handed something over
        PipelineHooks hooks;
        std::vector<double> renderSeconds;  // every frame of the run
        double shares = 0;
        hooks.rendered = [&](const Frame& frame, const FrameStats& stats) {
            if (measured(frame.index)) noisy[frame.index] = {frame, stats};
            renderSeconds.push_back(stats.seconds);
            last = Clock::now();
        };
        hooks.finished = [&](const PipelineFrame& p) {
            const int f = p.denoised.frame.index;
            if (measured(f)) {
                // Frame f's share: its render, then since the last hand-over the denoiser's
                // push that released it and its supersampling.
                const double share = secondsSince(last);
                if (!predictable.count(f)) predictable[f] = predictableMask(p.denoised);
                const auto& [image, stats] = noisy.at(f);
                // The plain render at this spp is the pipeline's base render (same seed).
                brute.add(image, references.at(f), predictable[f], double(stats.rays()));
                mcnr.add(p.final, references.at(f), predictable[f],
                         double(stats.rays() + p.extraRays));
                shares += share;
                noisy.erase(f);
            }
            last = Clock::now();
        };
        const auto t = Clock::now();
        runPipeline(renderer, range, config.denoise, hooks);
        // A frame's render time is the median over the run's frames (at least n/2 + 1 of
        // them, all at this spp): one render on a shared machine can be off by half.
        const double render = median(renderSeconds);
        brute.seconds = render * brute.frames;
        mcnr.seconds = render * mcnr.frames + shares;
        brute.appendTo(brutePoints, "brute", spp);
        mcnr.appendTo(mcnrPoints, "mcnr", spp);
        if (partial) {
            BenchResult sofar = result;
            sofar.points = brutePoints;
            sofar.points.insert(sofar.points.end(), mcnrPoints.begin(), mcnrPoints.end());
            partial(sofar);
        }
        say(format("spp %d (%.1f s): brute %.2f dB in %.3f s, mcnr %.2f dB in %.3f s per frame",
                   spp, secondsSince(t), brute.sums[0].snrDb(), brute.seconds / brute.frames,
                   mcnr.sums[0].snrDb(), mcnr.seconds / mcnr.frames));
    }
    auto collect = [&] {
        std::stable_sort(brutePoints.begin(), brutePoints.end(),
                         [](const BenchPoint& a, const BenchPoint& b) { return a.spp < b.spp; });
        result.points = brutePoints;
        result.points.insert(result.points.end(), mcnrPoints.begin(), mcnrPoints.end());
    };
    collect();
    if (!config.extendBrute) return result;

    // When no brute-force time lies within mcnr's measured seconds the equal-time table would
    // be empty: measure brute force at more spp (doubling past the sweep, then halving the
    // gap in log spp if a doubling overshoots) until one does.
    auto bruteAt = [&](int spp) {
        const Tally brute = renderBrute(scene, spp, config.frames, references, predictable);
        brute.appendTo(brutePoints, "brute", spp);
        say(
            format("spp %d: brute %.2f dB in %.3f s per frame (outside the sweep, for the "
                   "equal-time table)",
                   spp, brute.sums[0].snrDb(), brute.seconds / brute.frames));
        collect();
        if (partial) partial(result);
    };
    const auto [cheapest, dearest] = mcnrSecondsRange(mcnrPoints);
    for (int tries = 0; tries < config.maxExtraBrutePoints; ++tries) {
        const std::optional<int> spp =
            nextBruteSpp(brutePoints, cheapest, dearest, config.maxBruteSpp);
        if (!spp) break;
        bruteAt(*spp);
    }
    return result;
}

std::optional<int> nextBruteSpp(const std::vector<BenchPoint>& points, double cheapest,
                                double dearest, int maxSpp) {
    // The largest spp known to be faster than mcnr's range and the smallest known to be
    // slower (0: none).
    int fast = 0, slow = 0;
    for (const BenchPoint& p : points) {
        if (p.method != "brute" || p.region != Region::All) continue;
        if (p.seconds >= cheapest && p.seconds <= dearest) return std::nullopt;
        if (p.seconds < cheapest) fast = std::max(fast, p.spp);
        if (p.seconds > dearest && (!slow || p.spp < slow)) slow = p.spp;
    }
    if (!fast) return std::nullopt;  // brute force is dearer than mcnr throughout
    const int spp = slow ? int(std::lround(std::sqrt(double(fast) * slow))) : 2 * fast;
    if (spp <= fast || (slow && spp >= slow) || spp > maxSpp) return std::nullopt;
    return spp;
}

std::vector<EqualTimeRow> equalTime(const std::vector<BenchPoint>& points) {
    std::vector<const BenchPoint*> curve;
    for (const BenchPoint& p : points)
        if (p.method == "mcnr" && p.region == Region::All && p.seconds > 0) curve.push_back(&p);
    std::sort(curve.begin(), curve.end(),
              [](const BenchPoint* a, const BenchPoint* b) { return a->seconds < b->seconds; });
    std::vector<EqualTimeRow> rows;
    for (const BenchPoint& b : points) {
        if (b.method != "brute" || b.region != Region::All) continue;
        EqualTimeRow row{b.spp, b.seconds, b.snrDb, std::nullopt, ""};
        if (curve.empty() || b.seconds < curve.front()->seconds)
            row.note = "faster than mcnr's cheapest point";
        else if (b.seconds > curve.back()->seconds)
            row.note = "slower than mcnr's dearest point";
        else
            for (size_t k = 0; k < curve.size(); ++k) {
                const BenchPoint* lo = curve[k];
                const BenchPoint* hi = curve[std::min(k + 1, curve.size() - 1)];
                if (b.seconds > hi->seconds) continue;
                const double span = std::log(hi->seconds) - std::log(lo->seconds);
                const double w =
                    span > 0 ? (std::log(b.seconds) - std::log(lo->seconds)) / span : 0;
                row.mcnrSnrDb = lo->snrDb + w * (hi->snrDb - lo->snrDb);
                break;
            }
        rows.push_back(row);
    }
    return rows;
}

std::string snrCsv(const std::vector<BenchPoint>& points) {
    std::string csv = "method,spp,region,snr_db,rays,seconds,snr_refcorr_db\n";
    for (const BenchPoint& p : points)
        csv += format("%s,%d,%s,%.3f,%.0f,%.4f,%.3f\n", p.method.c_str(), p.spp,
                      regionName(p.region), p.snrDb, p.rays, p.seconds, p.snrRefCorrDb);
    return csv;
}

std::string equalTimeCsv(const std::vector<EqualTimeRow>& rows) {
    std::string csv = "brute_spp,seconds,brute_snr_db,mcnr_snr_db,difference_db,note\n";
    for (const EqualTimeRow& r : rows)
        csv += format("%d,%.4f,%.3f,", r.bruteSpp, r.seconds, r.bruteSnrDb) +
               (r.mcnrSnrDb ? format("%.3f,%.3f,", *r.mcnrSnrDb, *r.mcnrSnrDb - r.bruteSnrDb)
                            : std::string(",,")) +
               r.note + "\n";
    return csv;
}

std::string equalTimeMarkdown(const std::vector<EqualTimeRow>& rows) {
    std::string md =
        "| brute spp | seconds | brute SNR (dB) | mcnr SNR in the same time (dB) | mcnr - brute "
        "(dB) |\n|---|---|---|---|---|\n";
    for (const EqualTimeRow& r : rows) md += equalTimeCells(r) + "\n";
    return md;
}

std::string snrPlotSvg(const std::vector<BenchPoint>& points, bool againstSeconds) {
    std::vector<PlotSeries> series;
    for (const char* method : {"brute", "mcnr"})
        for (Region region : kRegions) {
            PlotSeries s{std::string(method) + " " + regionName(region),
                         method == std::string("brute") ? "#c0392b" : "#2980b9",
                         region == Region::All           ? ""
                         : region == Region::Predictable ? "7,4"
                                                         : "2,3",
                         {}};
            for (const BenchPoint& p : points)
                if (p.method == method && p.region == region)
                    s.points.emplace_back(againstSeconds ? p.seconds : double(p.spp), p.snrDb);
            series.push_back(std::move(s));
        }
    PlotAxes axes;
    axes.title = againstSeconds ? "SNR against wall seconds per frame" : "SNR against camera spp";
    axes.xLabel =
        againstSeconds ? "seconds per frame (log scale)" : "camera samples per pixel (log2)";
    axes.yLabel = "SNR (dB)";
    axes.x = againstSeconds ? AxisScale::Log10 : AxisScale::Log2;
    axes.width = 700;
    axes.height = 320;
    return svgLinePlot(series, axes);
}

void writeBenchResults(const std::string& dir, const BenchResult& result,
                       const std::vector<std::string>& summary) {
    const std::filesystem::path d(dir);
    std::filesystem::create_directories(d);
    const auto rows = equalTime(result.points);
    writeTextFile((d / "snr_vs_spp.csv").string(), snrCsv(result.points));
    writeTextFile((d / "equal_time.csv").string(), equalTimeCsv(rows));
    writeTextFile((d / "snr_vs_spp.svg").string(), snrPlotSvg(result.points, false));
    writeTextFile((d / "snr_vs_seconds.svg").string(), snrPlotSvg(result.points, true));
    std::string md = "# mcnr bench\n\n";
    for (const std::string& line : summary) md += line + "\n\n";
    md += "![SNR against spp](snr_vs_spp.svg)\n![SNR against seconds](snr_vs_seconds.svg)\n\n";
    md +=
        "## SNR (dB) per method and region, rays and seconds per frame\n\n"
        "| spp | brute all | brute predictable | brute not predictable | brute s | mcnr all | "
        "mcnr predictable | mcnr not predictable | mcnr s | mcnr rays / brute rays |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n";
    for (const BenchPoint& p : result.points) {
        if (p.method != "brute" || p.region != Region::All) continue;
        std::string row = format("| %d |", p.spp);
        for (const char* method : {"brute", "mcnr"}) {
            for (Region region : kRegions) {
                const BenchPoint* q = find(result.points, method, p.spp, region);
                row += q ? format(" %.2f |", q->snrDb) : std::string(" |");
            }
            const BenchPoint* q = find(result.points, method, p.spp, Region::All);
            row += q ? format(" %.3f |", q->seconds) : std::string(" |");
        }
        const BenchPoint* m = find(result.points, "mcnr", p.spp, Region::All);
        row += m && p.rays > 0 ? format(" %.2f |", m->rays / p.rays) : std::string(" |");
        md += row + "\n";
    }
    md +=
        "\n## Equal time: mcnr's SNR at each brute-force point's seconds\n\nInterpolated "
        "linearly in log(seconds) between mcnr's measured points; left empty outside "
        "them (no extrapolation).\n\n" +
        equalTimeMarkdown(rows);
    writeTextFile((d / "bench.md").string(), md);
}

namespace {

// One row per scene and spp at which mcnr was measured, with the brute-force points of the same
// spp (null where there is none).
struct SummaryRow {
    const std::string* scene;
    int spp;
    const BenchPoint *bruteAll, *mcnrAll, *brutePredictable, *mcnrPredictable;
};

std::vector<SummaryRow> summaryRows(const std::vector<SceneBench>& scenes) {
    std::vector<SummaryRow> rows;
    for (const SceneBench& s : scenes) {
        const auto& p = s.result.points;
        for (const BenchPoint& m : p)
            if (m.method == "mcnr" && m.region == Region::All)
                rows.push_back({&s.name, m.spp, find(p, "brute", m.spp, Region::All), &m,
                                find(p, "brute", m.spp, Region::Predictable),
                                find(p, "mcnr", m.spp, Region::Predictable)});
    }
    return rows;
}

std::string dbOrEmpty(const BenchPoint* p, const char* pattern = "%.3f") {
    return p ? format(pattern, p->snrDb) : std::string();
}

std::string differenceOrEmpty(const BenchPoint* mcnr, const BenchPoint* brute,
                              const char* pattern = "%.3f") {
    return mcnr && brute ? format(pattern, mcnr->snrDb - brute->snrDb) : std::string();
}

}  // namespace

std::string benchSummaryCsv(const std::vector<SceneBench>& scenes) {
    std::string csv =
        "scene,spp,brute_all_db,mcnr_all_db,difference_all_db,brute_predictable_db,"
        "mcnr_predictable_db,difference_predictable_db,brute_seconds,mcnr_seconds,"
        "mcnr_rays_over_brute\n";
    for (const SummaryRow& r : summaryRows(scenes))
        csv +=
            *r.scene + format(",%d,", r.spp) + dbOrEmpty(r.bruteAll) + "," + dbOrEmpty(r.mcnrAll) +
            "," + differenceOrEmpty(r.mcnrAll, r.bruteAll) + "," + dbOrEmpty(r.brutePredictable) +
            "," + dbOrEmpty(r.mcnrPredictable) + "," +
            differenceOrEmpty(r.mcnrPredictable, r.brutePredictable) + "," +
            (r.bruteAll ? format("%.4f", r.bruteAll->seconds) : "") +
            format(",%.4f,", r.mcnrAll->seconds) +
            (r.bruteAll && r.bruteAll->rays > 0 ? format("%.3f", r.mcnrAll->rays / r.bruteAll->rays)
                                                : "") +
            "\n";
    return csv;
}

std::string equalTimeSummaryCsv(const std::vector<SceneBench>& scenes) {
    std::string csv = "scene," + equalTimeCsv({});
    for (const SceneBench& s : scenes) {
        const std::string rows = equalTimeCsv(equalTime(s.result.points));
        // Every row of the scene's own table, the header left out, with the scene in front.
        for (size_t at = rows.find('\n') + 1; at < rows.size();) {
            const size_t end = rows.find('\n', at);
            csv += s.name + "," + rows.substr(at, end - at + 1);
            at = end + 1;
        }
    }
    return csv;
}

void writeBenchSummary(const std::string& dir, const std::vector<SceneBench>& scenes,
                       const std::vector<std::string>& notes) {
    const std::filesystem::path d(dir);
    std::filesystem::create_directories(d);
    writeTextFile((d / "summary.csv").string(), benchSummaryCsv(scenes));
    writeTextFile((d / "summary_equal_time.csv").string(), equalTimeSummaryCsv(scenes));
    std::string md = "# mcnr bench: summary\n\n";
    for (const std::string& line : notes) md += line + "\n\n";
    md +=
        "## SNR (dB) at each spp: whole frame and predictable pixels\n\n"
        "| scene | spp | brute all | mcnr all | mcnr - brute | brute predictable | "
        "mcnr predictable | mcnr - brute | mcnr rays / brute rays |\n"
        "|---|---|---|---|---|---|---|---|---|\n";
    for (const SummaryRow& r : summaryRows(scenes))
        md +=
            "| " + *r.scene + format(" | %d | ", r.spp) + dbOrEmpty(r.bruteAll, "%.2f") + " | " +
            dbOrEmpty(r.mcnrAll, "%.2f") + " | " +
            differenceOrEmpty(r.mcnrAll, r.bruteAll, "%+.2f") + " | " +
            dbOrEmpty(r.brutePredictable, "%.2f") + " | " + dbOrEmpty(r.mcnrPredictable, "%.2f") +
            " | " + differenceOrEmpty(r.mcnrPredictable, r.brutePredictable, "%+.2f") + " | " +
            (r.bruteAll && r.bruteAll->rays > 0 ? format("%.2f", r.mcnrAll->rays / r.bruteAll->rays)
                                                : "") +
            " |\n";
    md +=
        "\n## Equal time, whole frame: mcnr's SNR in each brute-force point's seconds\n\n"
        "Interpolated linearly in log(seconds) between mcnr's measured points, empty outside "
        "them (no extrapolation).\n\n"
        "| scene | brute spp | seconds | brute SNR (dB) | mcnr SNR in the same time (dB) | "
        "mcnr - brute (dB) |\n|---|---|---|---|---|---|\n";
    for (const SceneBench& s : scenes)
        for (const EqualTimeRow& r : equalTime(s.result.points))
            md += "| " + s.name + " " + equalTimeCells(r) + "\n";
    writeTextFile((d / "summary.md").string(), md);
}

}  // namespace mcnr
