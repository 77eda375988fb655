// What `mcnr run` shows a person: a side-by-side PNG per reference frame (noisy | final |
// reference | error heat map | supersampled mask), metrics.csv and a self-contained
// report.html (no network: local PNGs, the MP4 and an inline SVG plot).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "denoise/frame.h"
#include "tools/metrics.h"

namespace mcnr {

// A reference frame's figures over one region. SNRs in dB; NaN where the figure does not
// exist (the region has no pixels, or the reference no variance).
struct RegionFigures {
    Region region = Region::All;
    size_t pixels = 0;
    double snrNoisy = 0, snrDenoised = 0, snrFinal = 0, psnrFinal = 0, snrFinalRefcorr = 0;
    double snrBrute = 0;  // a plain render with about mcnr's rays (bruteSpp)
};

struct ReportFrame {
    int frame = 0;
    int width = 0, height = 0;  // of its images, for the side by side's <img>
    uint64_t rays = 0;          // mcnr's: the base render plus its supersampling
    double seconds = 0;         // their render time
    int bruteSpp = 0;           // 0: no brute-force render
    uint64_t bruteRays = 0;
    std::vector<RegionFigures> regions;  // all, predictable, not predictable
};

struct ReportStage {
    std::string name;
    double seconds = 0;
    std::string note;  // e.g. "2 of 3 reused"
};

struct Report {
    std::string scene;                 // the scene file
    std::vector<std::string> summary;  // lines under the title
    std::vector<ReportStage> stages;
    double wallSeconds = -1;  // < 0: not one process's (a folder gathered from chunks)
    std::vector<ReportFrame> frames;
    std::string video;  // a file in the folder, or empty
};

// metrics.csv: one row per frame and region. A figure that does not exist (an empty region,
// a reference without variance) is an empty field.
std::string metricsCsv(const std::vector<ReportFrame>& frames);

// DIR/side_by_side_NNNN.png: noisy, final, reference, error and the supersampled pixels (the
// final frame's sample counts). Written as each reference frame's files are read, so that the
// reference frames' images are not all held at once (five each, 1.4 GiB at 1080p).
void writeSideBySide(const std::string& dir, int frame, const Frame& noisy, const Frame& final,
                     const Frame& reference);
// Writes DIR/report.html, which shows the frames' side by sides.
void writeReport(const std::string& dir, const Report& report);

// DIR/noisy_vs_final.mp4 (H.264, BT.709, moov atom first so it plays while loading):
// DIR/noisy/frame_NNNN.png beside DIR/final/frame_NNNN.png for frames first..last at `fps`,
// encoded by ffmpeg. Returns the file's name in DIR, or empty with the reason in `why` (no
// ffmpeg on PATH, or ffmpeg failed).
std::string writeComparisonMp4(const std::string& dir, int first, int last, double fps,
                               std::string& why);

}  // namespace mcnr
