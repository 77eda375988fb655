#include "progress.h"

#include <unistd.h>

#include <cstdio>

namespace mcnr {

ProgressBar::ProgressBar(std::string label, int totalFrames, bool quiet)
    : label_(std::move(label)),
      total_(totalFrames),
      enabled_(!quiet && isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()),
      lastDraw_(start_) {}

ProgressBar::~ProgressBar() {
    done();
}

void ProgressBar::frameProgress(int framesDone, double fraction) {
    if (!enabled_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    const auto now = std::chrono::steady_clock::now();
    if (now - lastDraw_ < std::chrono::milliseconds(100) && fraction < 1.0) return;
    lastDraw_ = now;
    draw(framesDone + fraction);
}

void ProgressBar::draw(double framesDone) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double f = total_ > 0 ? framesDone / total_ : 1.0;
    constexpr int kWidth = 30;
    const int filled = int(f * kWidth);
    std::string bar(size_t(filled), '=');
    bar.resize(kWidth, ' ');
    const double mrays = elapsed > 0 ? double(rays_.load()) / elapsed * 1e-6 : 0.0;
    const double left = f > 0 ? elapsed * (1.0 - f) / f : 0.0;
    std::fprintf(stderr, "\r%s [%s] %5.1f/%d frames  %6.2f Mrays/s  %4.0fs left ", label_.c_str(),
                 bar.c_str(), framesDone, total_, mrays, left);
    std::fflush(stderr);
}

void ProgressBar::done() {
    if (!enabled_ || finished_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    finished_ = true;
    draw(total_);
    std::fprintf(stderr, "\n");
}

}  // namespace mcnr
