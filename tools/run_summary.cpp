#include "run_summary.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>

#include "tools/metrics.h"

namespace mcnr {
namespace {

// A reference frame of the run, read back.
struct FrameRecord {
    Frame noisy, denoised, final, reference;
    std::optional<Frame> brute;
    std::vector<uint8_t> predictable;
    FrameCost cost;
    int bruteSpp = 0;
    uint64_t bruteRays = 0;
};

std::string path(const std::string& dir, const char* stage, int frame) {
    return framePath((std::filesystem::path(dir) / stage).string(), frame, "exr");
}

Frame readFrame(const std::string& file) {
    try {
        return readFrameExr(file);
    } catch (const std::runtime_error& e) {
        throw InputError(e.what());
    }
}

double number(const FileAttributes& a, const char* name) {
    const auto it = a.find(name);
    if (it == a.end()) return 0.0;
    try {
        return std::stod(it->second);
    } catch (const std::exception&) {
        return 0.0;
    }
}

FrameRecord readRecord(const std::string& dir, int f) {
    FrameRecord r;
    r.noisy = readFrame(path(dir, "noisy", f));
    r.denoised = readFrame(path(dir, "denoised", f));
    r.final = readFrame(path(dir, "final", f));
    r.reference = readFrame(path(dir, "reference", f));
    r.predictable = predictableMaskFromExr(path(dir, "denoised", f));
    r.cost = frameCost(dir, f);
    // Brute force is optional: folders written before it (or gathered from such) have none.
    const std::string brute = framePath(bruteForceDir(dir), f, "exr");
    if (std::filesystem::exists(brute)) {
        r.brute = readFrame(brute);
        const FileAttributes a = readFileAttributes(brute);
        r.bruteSpp = int(number(a, "spp"));
        r.bruteRays = uint64_t(number(a, "rays"));
    }
    return r;
}

// The three regions' figures of one reference frame.
std::vector<RegionFigures> regionFigures(const FrameRecord& r) {
    const Frame& ref = r.reference;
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
        g.snrBrute = r.brute ? errorSums(r.brute->beauty, ref.beauty, mask).snrDb()
                             : std::numeric_limits<double>::quiet_NaN();
        figures.push_back(g);
    }
    return figures;
}

ReportFrame reportFrame(int f, const FrameRecord& r) {
    ReportFrame rf;
    rf.frame = f;
    rf.width = r.reference.width;
    rf.height = r.reference.height;
    rf.rays = r.cost.baseRays + r.cost.extraRays;
    rf.seconds = r.cost.seconds;
    rf.bruteSpp = r.brute ? r.bruteSpp : 0;
    rf.bruteRays = r.bruteRays;
    rf.regions = regionFigures(r);
    return rf;
}

// The base render's rays of frame f: the final frame records them (noisy/ may not be written,
// see run --write); folders written before it did have them in noisy/.
double baseRays(const std::string& dir, int f, const FileAttributes& final) {
    if (final.count("base_rays")) return number(final, "base_rays");
    return number(readFileAttributes(path(dir, "noisy", f)), "rays");
}

// The rays and supersampled pixels of every frame in the range, from the EXRs' headers.
std::string raysLine(const std::string& dir, FrameRange range) {
    double base = 0, extra = 0, supersampled = 0, pixels = 0;
    for (int f = range.first; f <= range.last; ++f) {
        const FileAttributes e = readFileAttributes(path(dir, "final", f));
        base += baseRays(dir, f, e);
        extra += number(e, "rays");
        supersampled += number(e, "supersampled_pixels");
        pixels += number(e, "pixels");
    }
    char line[256];
    std::snprintf(
        line, sizeof line,
        "supersampled %.1f%% of pixels; rays %.3g base + %.3g extra = %.2fx the base render",
        pixels > 0 ? 100.0 * supersampled / pixels : 0.0, base, extra,
        base > 0 ? (base + extra) / base : 1.0);
    return line;
}

// A folder gathered from chunks was made by several processes: its stage times are the sums of
// the seconds its frames' files record (denoising records none).
std::vector<ReportStage> stagesFromFiles(const std::string& dir, FrameRange range,
                                         const std::vector<int>& referenceFrames) {
    double render = 0, supersample = 0, references = 0, brute = 0;
    for (int f = range.first; f <= range.last; ++f) {
        render += number(readFileAttributes(path(dir, "noisy", f)), "seconds");
        supersample += number(readFileAttributes(path(dir, "final", f)), "seconds");
    }
    for (int f : referenceFrames) {
        references += number(readFileAttributes(path(dir, "reference", f)), "seconds");
        brute += number(readFileAttributes(framePath(bruteForceDir(dir), f, "exr")), "seconds");
    }
    const std::string note = "the sum of the frames' own times";
    return {{"render", render, note},
            {"supersample", supersample, note},
            {"references", references, note},
            {"brute force at equal rays", brute, "for the metrics only"}};
}

}  // namespace

FrameCost frameCost(const std::string& dir, int frame) {
    const FileAttributes base = readFileAttributes(path(dir, "noisy", frame));
    const FileAttributes extra = readFileAttributes(path(dir, "final", frame));
    FrameCost c;
    c.baseRays = uint64_t(baseRays(dir, frame, extra));
    c.extraRays = uint64_t(number(extra, "rays"));
    c.seconds = number(base, "seconds") + number(extra, "seconds");
    return c;
}

int bruteForceSpp(int spp, const FrameCost& cost) {
    const double ratio =
        cost.baseRays ? double(cost.baseRays + cost.extraRays) / double(cost.baseRays) : 1.0;
    return std::max(1, int(std::lround(spp * ratio)));
}

std::string bruteForceDir(const std::string& dir) {
    return (std::filesystem::path(dir) / "brute").string();
}

RunSummary writeRunSummary(const std::string& dir, FrameRange range,
                           const std::vector<int>& referenceFrames, double framesPerSecond,
                           Report head) {
    RunSummary summary;
    // One reference frame's images at a time: its figures and its side by side, then the next.
    for (int f : referenceFrames) {
        const FrameRecord record = readRecord(dir, f);
        writeSideBySide(dir, f, record.noisy, record.final, record.reference);
        head.frames.push_back(reportFrame(f, record));
    }
    summary.csv = metricsCsv(head.frames);
    writeTextFile((std::filesystem::path(dir) / "metrics.csv").string(), summary.csv);
    summary.lines.push_back(raysLine(dir, range));
    std::string whyNoVideo = "the noisy frames were not written (run --write)";
    const std::string noisy = (std::filesystem::path(dir) / "noisy").string();
    if (std::filesystem::exists(framePath(noisy, range.first, "png")) &&
        std::filesystem::exists(framePath(noisy, range.last, "png")))
        head.video = writeComparisonMp4(dir, range.first, range.last, framesPerSecond, whyNoVideo);
    summary.lines.push_back(head.video.empty() ? "no MP4: " + whyNoVideo : "MP4: " + head.video);
    head.summary.insert(head.summary.end(), summary.lines.begin(), summary.lines.end());
    if (head.stages.empty()) head.stages = stagesFromFiles(dir, range, referenceFrames);
    writeReport(dir, head);
    return summary;
}

}  // namespace mcnr
