// `mcnr bench`: how much rendering motion-compensated noise reduction saves. A sweep of camera
// samples per pixel for two methods on the same frames against the same references:
//   brute - the plain render at that spp;
//   mcnr  - the same base render, denoised and supersampled where prediction failed
//           (runPipeline, exactly as `mcnr run` does it).
// Each point has the SNR over the whole frame and the (not) predictable pixels, the rays and
// the wall seconds per measured frame; the results are CSV tables, SVG plots and an
// equal-time comparison.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "denoise/options.h"
#include "renderer/scene.h"
#include "tools/metrics.h"

namespace mcnr {

struct BenchConfig {
    std::vector<int> frames;  // measured frames, sorted
    std::vector<int> spps;    // sorted, ascending
    DenoiseOptions denoise;
    // The references: adaptively supersampled with a seed of their own, so that their samples
    // are not the ones the methods took (a reference shares a plain render's sample sequence
    // for the same seed).
    AdaptiveSampling reference{0.01f, 16, 4096};
    uint64_t referenceSeedOffset = 0x5eed;
    std::string referenceDir;  // non-empty: the references are written there as EXR and PNG
    // When no brute-force point of the sweep takes a time within mcnr's measured range (so the
    // equal-time table would be empty), brute force alone is measured at up to this many more
    // spp, none above maxBruteSpp, until one does: enough to double past the sweep and then
    // halve the gap down to neighbouring spp, which noisy timings of a small run can need.
    bool extendBrute = true;
    int maxExtraBrutePoints = 12;
    int maxBruteSpp = 4096;
    std::function<void(const std::string&)> log;  // a line per step, when set
};

struct BenchPoint {
    std::string method;  // "brute" or "mcnr"
    int spp = 0;
    Region region = Region::All;
    double snrDb = 0;
    double rays = 0, seconds = 0;  // per measured frame
    // snrDb with the references' own noise taken out of the error (NaN without their variance).
    double snrRefCorrDb = 0;
};

struct BenchResult {
    std::vector<BenchPoint> points;  // method x spp x region, in that order
    double referenceSeconds = 0;
};

// `partial`, when set, gets the points measured so far after each spp (so an interrupted run
// leaves its results behind).
BenchResult runBench(const Scene& scene, const BenchConfig& config,
                     const std::function<void(const BenchResult&)>& partial = {});

// For each brute-force point (whole frame), the SNR mcnr reaches in the same seconds,
// interpolated linearly in log(seconds) between its two nearest measured points; empty when
// the time is outside mcnr's measured range.
struct EqualTimeRow {
    int bruteSpp = 0;
    double seconds = 0, bruteSnrDb = 0;
    std::optional<double> mcnrSnrDb;
    const char* note = "";  // why mcnrSnrDb is empty
};
std::vector<EqualTimeRow> equalTime(const std::vector<BenchPoint>& points);

// The brute-force spp to measure next so that its seconds per frame fall within mcnr's
// [cheapest, dearest]: twice the largest spp faster than that, or, once some spp is known to be
// slower, the geometric mean of the two. None when a brute-force point is already inside, when
// brute force is slower throughout, when no integer spp is left between, or above maxSpp.
std::optional<int> nextBruteSpp(const std::vector<BenchPoint>& points, double cheapest,
                                double dearest, int maxSpp);

std::string snrCsv(const std::vector<BenchPoint>& points);
std::string equalTimeCsv(const std::vector<EqualTimeRow>& rows);
std::string equalTimeMarkdown(const std::vector<EqualTimeRow>& rows);
// SNR against spp (log2 axis) or against seconds (log10 axis), both methods, every region.
std::string snrPlotSvg(const std::vector<BenchPoint>& points, bool againstSeconds);

// Several scenes side by side: per scene and spp the SNR of both methods over the whole frame
// and the predictable pixels, and per brute-force point the equal-time difference.
struct SceneBench {
    std::string name;  // the scene file's stem
    BenchResult result;
};
std::string benchSummaryCsv(const std::vector<SceneBench>& scenes);
std::string equalTimeSummaryCsv(const std::vector<SceneBench>& scenes);
// DIR/summary.md (both tables), DIR/summary.csv and DIR/summary_equal_time.csv.
void writeBenchSummary(const std::string& dir, const std::vector<SceneBench>& scenes,
                       const std::vector<std::string>& notes);

// DIR/snr_vs_spp.csv, DIR/snr_vs_spp.svg, DIR/snr_vs_seconds.svg, DIR/equal_time.csv and
// DIR/bench.md (the tables and `summary` lines, the plots linked).
void writeBenchResults(const std::string& dir, const BenchResult& result,
                       const std::vector<std::string>& summary);

}  // namespace mcnr
