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
// table (metrics.csv's text) and `summary` lines go under the title.
void writeReport(const std::string& dir, const std::vector<ReportFrame>& frames,
                 const std::string& csv, const std::vector<std::string>& summary);

}  // namespace mcnr
