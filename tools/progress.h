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

    // One line naming the job (describeJob), printed before any progress.
    void announce(const std::string& line);
    // Fraction of the current frame done (from the tile callback).
    void frameProgress(int framesDone, double fractionOfCurrent);
    // A frame's rays and the seconds its rendering took: the rate shown is rays over render
    // seconds, the figure the summaries print too.
    void addRays(uint64_t rays, double renderSeconds);
    double mraysPerSecond() const;
    void done();

  private:
    void draw(double framesDone, bool line);

    std::string label_;
    int total_;
    bool enabled_;   // not silenced
    bool terminal_;  // stderr is a terminal: redraw in place
    std::atomic<uint64_t> rays_{0};
    std::atomic<double> renderSeconds_{0.0};
    std::chrono::steady_clock::time_point start_;
    std::chrono::steady_clock::time_point lastDraw_;
    std::mutex mutex_;
    bool finished_ = false;
};

// "12 s", "3 min 20 s" or, before the first tenth of the work or the first whole frame is
// done (an estimate from an almost empty clock is mostly start-up), "estimating".
std::string timeLeftText(double elapsedSeconds, double framesDone, int totalFrames);

}  // namespace mcnr
