#include "progress.h"

#include <unistd.h>

#include <cstdio>

namespace mcnr {

ProgressBar::ProgressBar(std::string label, int totalFrames, bool quiet)
    : label_(std::move(label)),
      total_(totalFrames),
      enabled_(!quiet),
      terminal_(isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()),
      lastDraw_(start_) {}

ProgressBar::~ProgressBar() {
    done();
}

void ProgressBar::announce(const std::string& line) {
    if (enabled_) std::fprintf(stderr, "%s: %s\n", label_.c_str(), line.c_str());
}

void ProgressBar::addRays(uint64_t rays, double renderSeconds) {
    rays_ += rays;
    double s = renderSeconds_.load();
    while (!renderSeconds_.compare_exchange_weak(s, s + renderSeconds)) {
    }
}

double ProgressBar::mraysPerSecond() const {
    const double s = renderSeconds_.load();
    return s > 0 ? double(rays_.load()) / s * 1e-6 : 0.0;
}

void ProgressBar::frameProgress(int framesDone, double fraction) {
    if (!enabled_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    const auto now = std::chrono::steady_clock::now();
    const auto interval = terminal_ ? std::chrono::milliseconds(100) : std::chrono::seconds(10);
    if (now - lastDraw_ < interval && (fraction < 1.0 || !terminal_)) return;
    lastDraw_ = now;
    draw(framesDone + fraction, !terminal_);
}

std::string timeLeftText(double elapsed, double framesDone, int total) {
    const double f = total > 0 ? framesDone / total : 1.0;
    if (f >= 1.0) return "0 s";
    if (framesDone < 1.0 && f < 0.1) return "estimating";
    const double left = elapsed * (1.0 - f) / f;
    char text[64];
    if (left < 60)
        std::snprintf(text, sizeof text, "%.0f s", left);
    else
        std::snprintf(text, sizeof text, "%d min %02d s", int(left / 60), int(left) % 60);
    return text;
}

void ProgressBar::draw(double framesDone, bool line) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double f = total_ > 0 ? framesDone / total_ : 1.0;
    const std::string left = timeLeftText(elapsed, framesDone, total_);
    if (line) {
        std::fprintf(stderr, "%s: %.1f/%d frames, %.2f Mrays/s, %.0f s elapsed, time left: %s\n",
                     label_.c_str(), framesDone, total_, mraysPerSecond(), elapsed, left.c_str());
        return;
    }
    constexpr int kWidth = 30;
    const int filled = int(f * kWidth);
    std::string bar(size_t(filled), '=');
    bar.resize(kWidth, ' ');
    std::fprintf(stderr, "\r%s [%s] %5.1f/%d frames  %6.2f Mrays/s  time left: %s   ",
                 label_.c_str(), bar.c_str(), framesDone, total_, mraysPerSecond(), left.c_str());
    std::fflush(stderr);
}

void ProgressBar::done() {
    if (!enabled_ || finished_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    finished_ = true;
    draw(total_, !terminal_);
    if (terminal_) std::fprintf(stderr, "\n");
}

}  // namespace mcnr
