// What `mcnr run` and `mcnr gather` write once a sequence's frames are on disk: metrics.csv
// against the reference frames, the MP4 of noisy | final, and report.html. Everything is read
// back from DIR's files, so a run, a resumed run and a gather of chunks write the same figures.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tools/frame_io.h"
#include "tools/render_options.h"
#include "tools/report.h"

namespace mcnr {

// What mcnr's frame `frame` of DIR cost, from the attributes of its noisy EXR (the base render)
// and final EXR (the supersampling).
struct FrameCost {
    uint64_t baseRays = 0, extraRays = 0;
    double seconds = 0.0;  // rendering + supersampling
};
FrameCost frameCost(const std::string& dir, int frame);

// Brute force at equal rays: the spp of a plain render that casts about as many rays as mcnr
// did for a frame (the scene's spp times the frame's ray ratio), at least 1.
int bruteForceSpp(int spp, const FrameCost& cost);

// DIR/brute/frame_NNNN.exr, rendered by `mcnr run` at bruteForceSpp for each reference frame
// (its spp in the attribute mcnr:spp, its cost as costAttributes).
std::string bruteForceDir(const std::string& dir);

struct RunSummary {
    std::string csv;                 // metrics.csv's text
    std::vector<std::string> lines;  // the rays and supersampled pixels, the MP4 (or why none)
};

// Reads DIR/{noisy,denoised,final}/ for `range` and DIR/reference/ (and DIR/brute/, where a
// frame is there) for `referenceFrames`, and writes DIR/metrics.csv, DIR/noisy_vs_final.mp4 and
// DIR/report.html. `head` has the report's scene, first lines and the writing process's stage
// times; without stages, those recorded in the frames' files are shown. Throws InputError
// naming a missing or unreadable file.
RunSummary writeRunSummary(const std::string& dir, FrameRange range,
                           const std::vector<int>& referenceFrames, double framesPerSecond,
                           Report head);

}  // namespace mcnr
