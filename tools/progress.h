// Progress on stderr (frames done, rays per second, time left) unless silenced: a bar redrawn
// in place when stderr is a terminal, otherwise (a log file, a farm's job output) a line at
// most every 10 seconds and one at the end. Safe to update from several threads.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace mcnr {

class ProgressBar {
  public:
    ProgressBar(std::string label, int totalFrames, bool quiet);
    ~ProgressBar();

    // Fraction of the current frame done (from the tile callback).
    void frameProgress(int framesDone, double fractionOfCurrent);
    void addRays(uint64_t rays) { rays_ += rays; }
    void done();

  private:
    void draw(double framesDone, bool line);

    std::string label_;
    int total_;
    bool enabled_;   // not silenced
    bool terminal_;  // stderr is a terminal: redraw in place
    std::atomic<uint64_t> rays_{0};
    std::chrono::steady_clock::time_point start_;
    std::chrono::steady_clock::time_point lastDraw_;
    std::mutex mutex_;
    bool finished_ = false;
};

}  // namespace mcnr
