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

void ProgressBar::frameProgress(int framesDone, double fraction) {
    if (!enabled_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    const auto now = std::chrono::steady_clock::now();
    const auto interval = terminal_ ? std::chrono::milliseconds(100) : std::chrono::seconds(10);
    if (now - lastDraw_ < interval && (fraction < 1.0 || !terminal_)) return;
    lastDraw_ = now;
    draw(framesDone + fraction, !terminal_);
}

void ProgressBar::draw(double framesDone, bool line) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double f = total_ > 0 ? framesDone / total_ : 1.0;
    const double mrays = elapsed > 0 ? double(rays_.load()) / elapsed * 1e-6 : 0.0;
    const double left = f > 0 ? elapsed * (1.0 - f) / f : 0.0;
    if (line) {
        std::fprintf(stderr, "%s: %.1f/%d frames, %.2f Mrays/s, %.0f s elapsed, %.0f s left\n",
                     label_.c_str(), framesDone, total_, mrays, elapsed, left);
        return;
    }
    constexpr int kWidth = 30;
    const int filled = int(f * kWidth);
    std::string bar(size_t(filled), '=');
    bar.resize(kWidth, ' ');
    std::fprintf(stderr, "\r%s [%s] %5.1f/%d frames  %6.2f Mrays/s  %4.0fs left ", label_.c_str(),
                 bar.c_str(), framesDone, total_, mrays, left);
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
