#include "run_summary.h"

#include <cstdio>
#include <filesystem>

#include "tools/metrics.h"
#include "tools/report.h"

namespace mcnr {
namespace {

// A frame of the run, read back.
struct FrameRecord {
    Frame noisy, denoised, final;
    std::vector<uint8_t> predictable;
    uint64_t rays = 0;     // base + extra
    double seconds = 0.0;  // rendering + supersampling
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
    r.predictable = predictableMaskFromExr(path(dir, "denoised", f));
    const FileAttributes base = readFileAttributes(path(dir, "noisy", f));
    const FileAttributes extra = readFileAttributes(path(dir, "final", f));
    r.rays = uint64_t(number(base, "rays") + number(extra, "rays"));
    r.seconds = number(base, "seconds") + number(extra, "seconds");
    return r;
}

// The rays and supersampled pixels of every frame in the range, from the EXRs' headers.
std::string raysLine(const std::string& dir, FrameRange range) {
    double base = 0, extra = 0, supersampled = 0, pixels = 0;
    for (int f = range.first; f <= range.last; ++f) {
        const FileAttributes b = readFileAttributes(path(dir, "noisy", f));
        const FileAttributes e = readFileAttributes(path(dir, "final", f));
        base += number(b, "rays");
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

}  // namespace

const char* const kMetricsHeader =
    "frame,region,snr_noisy_db,snr_denoised_db,snr_final_db,psnr_final_db,rays,seconds,"
    "snr_final_refcorr_db\n";

FileAttributes costAttributes(uint64_t rays, double seconds) {
    char s[64];
    std::snprintf(s, sizeof s, "%.17g", seconds);
    return {{"rays", std::to_string(rays)}, {"seconds", s}};
}

RunSummary writeRunSummary(const std::string& dir, FrameRange range,
                           const std::vector<int>& referenceFrames, double framesPerSecond,
                           std::vector<std::string> head) {
    RunSummary summary;
    summary.csv = kMetricsHeader;
    std::vector<FrameRecord> records;
    std::vector<Frame> references;
    records.reserve(referenceFrames.size());
    references.reserve(referenceFrames.size());
    std::vector<ReportFrame> report;
    for (int f : referenceFrames) {
        records.push_back(readRecord(dir, f));
        references.push_back(readFrame(path(dir, "reference", f)));
        const FrameRecord& r = records.back();
        const Frame& ref = references.back();
        std::vector<uint8_t> notPredictable(r.predictable.size());
        for (size_t p = 0; p < notPredictable.size(); ++p) notPredictable[p] = !r.predictable[p];
        for (Region region : {Region::All, Region::Predictable, Region::NotPredictable}) {
            const std::vector<uint8_t>* mask = region == Region::All           ? nullptr
                                               : region == Region::Predictable ? &r.predictable
                                                                               : &notPredictable;
            const ErrorSums noisy = errorSums(r.noisy.beauty, ref.beauty, mask);
            const ErrorSums den = errorSums(r.denoised.beauty, ref.beauty, mask);
            // The final SNR also with the reference's own noise taken out of the error.
            const ErrorSums fin = errorSums(r.final.beauty, ref.beauty, mask, &ref.beautyVariance);
            char line[256];
            std::snprintf(line, sizeof line, "%d,%s,%.3f,%.3f,%.3f,%.3f,%llu,%.3f,%.3f\n", f,
                          regionName(region), noisy.snrDb(), den.snrDb(), fin.snrDb(), fin.psnrDb(),
                          (unsigned long long)r.rays, r.seconds, fin.snrDbCorrected());
            summary.csv += line;
            if (region == Region::All)
                report.push_back({f, &r.noisy, &r.final, &ref, r.final.sampleCount, noisy.snrDb(),
                                  den.snrDb(), fin.snrDb()});
        }
    }
    writeTextFile((std::filesystem::path(dir) / "metrics.csv").string(), summary.csv);
    summary.lines.push_back(raysLine(dir, range));
    std::string whyNoVideo;
    const std::string video =
        writeComparisonMp4(dir, range.first, range.last, framesPerSecond, whyNoVideo);
    summary.lines.push_back(video.empty() ? "no MP4: " + whyNoVideo : "MP4: " + video);
    head.insert(head.end(), summary.lines.begin(), summary.lines.end());
    writeReport(dir, report, summary.csv, head, video);
    return summary;
}

}  // namespace mcnr
