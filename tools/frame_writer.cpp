#include "frame_writer.h"

#include <chrono>

#include "tools/render_options.h"

namespace mcnr {
namespace {
using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

struct Outcome {
    double seconds = 0;
    std::exception_ptr error;
};

// The job's frames are freed (the job destroyed) before the producer is told it is done.
Outcome run(std::function<void()> job) {
    const auto start = Clock::now();
    Outcome done;
    try {
        job();
    } catch (...) {
        done.error = std::current_exception();
    }
    job = nullptr;
    done.seconds = secondsSince(start);
    return done;
}
}  // namespace

FrameWriter::FrameWriter(size_t capacity) : capacity_(capacity) {
    if (capacity_ > 0) thread_ = std::thread([this] { loop(); });
}

FrameWriter::~FrameWriter() {
    if (!thread_.joinable()) return;
    {
        std::unique_lock lock(mutex_);
        stopping_ = true;
    }
    changed_.notify_all();
    thread_.join();
}

void FrameWriter::loop() {
    std::unique_lock lock(mutex_);
    for (;;) {
        changed_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
        if (queue_.empty()) return;  // stopping, and everything written
        std::function<void()> job = std::move(queue_.front());
        queue_.pop_front();
        busy_ = true;
        lock.unlock();
        changed_.notify_all();  // the queue has room again
        const Outcome done = run(std::move(job));
        lock.lock();
        writeSeconds_ += done.seconds;
        busy_ = false;
        if (done.error && !error_) error_ = done.error;
        if (error_) queue_.clear();  // nothing more after a failed write
        changed_.notify_all();
    }
}

void FrameWriter::rethrow() {
    if (!error_) return;
    try {
        std::rethrow_exception(error_);
    } catch (const InputError&) {
        throw;
    } catch (const std::exception& e) {
        throw InputError(std::string("writing files: ") + e.what());
    }
}

void FrameWriter::add(std::function<void()> job) {
    if (capacity_ == 0) return runInline(std::move(job));
    const auto start = Clock::now();
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return error_ || queue_.size() < capacity_; });
    waitSeconds_ += secondsSince(start);
    rethrow();
    queue_.push_back(std::move(job));
    changed_.notify_all();
}

void FrameWriter::runInline(std::function<void()> job) {
    std::unique_lock lock(mutex_);
    rethrow();
    lock.unlock();
    const Outcome done = run(std::move(job));
    lock.lock();
    writeSeconds_ += done.seconds;
    error_ = done.error;
    rethrow();
}

void FrameWriter::finish() {
    const auto start = Clock::now();
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return error_ || (queue_.empty() && !busy_); });
    waitSeconds_ += secondsSince(start);
    rethrow();
}

double FrameWriter::writeSeconds() const {
    std::lock_guard lock(mutex_);
    return writeSeconds_;
}

double FrameWriter::waitSeconds() const {
    std::lock_guard lock(mutex_);
    return waitSeconds_;
}

}  // namespace mcnr
