// What `mcnr run` and `mcnr gather` write once a sequence's frames are on disk: metrics.csv
// against the reference frames, the MP4 of noisy | final, and report.html. Everything is read
// back from DIR's files, so a run, a resumed run and a gather of chunks write the same figures.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tools/frame_io.h"
#include "tools/render_options.h"

namespace mcnr {

// What a run records in each noisy EXR (the base render) and final EXR (the supersampling, and
// supersampled_pixels): rays traced and seconds taken, for the metrics of a later process.
FileAttributes costAttributes(uint64_t rays, double seconds);

// The header of metrics.csv. Timing-dependent: `seconds`; every other column is a function
// of the pixels and the deterministic ray counts.
extern const char* const kMetricsHeader;

struct RunSummary {
    std::string csv;                 // metrics.csv's text
    std::vector<std::string> lines;  // the rays and supersampled pixels, the MP4 (or why none)
};

// Reads DIR/{noisy,denoised,final}/ for `range` and DIR/reference/ for `referenceFrames`, and
// writes DIR/metrics.csv, DIR/noisy_vs_final.mp4 and DIR/report.html; `head` are the report's
// first lines (the scene, the writing process's timings). Throws InputError naming a missing or
// unreadable file.
RunSummary writeRunSummary(const std::string& dir, FrameRange range,
                           const std::vector<int>& referenceFrames, double framesPerSecond,
                           std::vector<std::string> head);

}  // namespace mcnr
