// Writes files on a thread of its own, overlapped with rendering and denoising: jobs (closures
// that write one or more files, atomically) queue up to a bound, so the frames waiting to be
// written stay a fixed few whatever the sequence length. The first job that throws stops the
// writer: the jobs after it are dropped, and the error comes back to the producer from the next
// add() or from finish(), as an InputError naming the file (one line, exit status 2).
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

namespace mcnr {

class FrameWriter {
  public:
    explicit FrameWriter(size_t capacity = 2);  // jobs queued, besides the one being written
    ~FrameWriter();                             // waits for the queued jobs; never throws
    FrameWriter(const FrameWriter&) = delete;
    FrameWriter& operator=(const FrameWriter&) = delete;

    // Queues a job, waiting while the queue is full; throws the error of an earlier job.
    void add(std::function<void()> job);
    // Waits until every queued job is written; throws the first job's error.
    void finish();

    double writeSeconds() const;  // spent in jobs, on the writer thread
    double waitSeconds() const;   // the producer spent waiting in add() and finish()

  private:
    void loop();
    void rethrow();  // with the lock held

    const size_t capacity_;
    mutable std::mutex mutex_;
    std::condition_variable changed_;
    std::deque<std::function<void()>> queue_;
    bool busy_ = false, stopping_ = false;
    std::exception_ptr error_;
    double writeSeconds_ = 0, waitSeconds_ = 0;
    std::thread thread_;  // last: started once the members above exist
};

}  // namespace mcnr
