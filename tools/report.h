// What `mcnr run` shows a person: a side-by-side PNG per reference frame (noisy | final |
// reference | error heat map | supersampled mask) and a self-contained report.html (no
// network: local PNGs and an inline SVG plot) with the metrics table.
#pragma once

#include <string>
#include <vector>

#include "denoise/frame.h"

namespace mcnr {

struct ReportFrame {
    int frame = 0;
    const Frame* noisy = nullptr;
    const Frame* final = nullptr;
    const Frame* reference = nullptr;
    std::vector<uint32_t> extraSamples;  // > 0: supersampled
    // SNR in dB over the whole frame.
    double snrNoisy = 0, snrDenoised = 0, snrFinal = 0;
};

// Writes DIR/side_by_side_NNNN.png for each frame and DIR/report.html; `csv` is the metrics
// table (metrics.csv's text), `summary` lines go under the title, and a non-empty `video`
// (a file in DIR) is shown as well.
void writeReport(const std::string& dir, const std::vector<ReportFrame>& frames,
                 const std::string& csv, const std::vector<std::string>& summary,
                 const std::string& video = {});

// DIR/noisy_vs_final.mp4 (H.264): DIR/noisy/frame_NNNN.png beside DIR/final/frame_NNNN.png
// for frames first..last at `fps`, encoded by ffmpeg. Returns the file's name in DIR, or
// empty with the reason in `why` (no ffmpeg on PATH, or ffmpeg failed).
std::string writeComparisonMp4(const std::string& dir, int first, int last, double fps,
                               std::string& why);

}  // namespace mcnr
