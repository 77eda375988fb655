// Writes files either on the caller's thread as each job is added (capacity 0, what `mcnr run`
// does by default) or on a thread of its own, overlapped with rendering and denoising: jobs
// (closures that write one or more files, atomically) queue up to a bound, so the frames waiting
// to be written stay a fixed few whatever the sequence length. Each queued job holds a frame
// (0.3 GB at 1080p), and where the stages already keep every core busy the overlap gains no
// time (docs/memory.md, session 20), so writing inline is the default and the queue an option.
// The first job that throws stops the writer: the jobs after it are dropped, and the error
// comes back to the producer from that add() (inline) or from the next add() or finish(), as
// an InputError naming the file (one line, exit status 2).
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
    // Jobs queued besides the one being written; 0: each job runs inside add().
    explicit FrameWriter(size_t capacity);
    ~FrameWriter();  // waits for the queued jobs; never throws
    FrameWriter(const FrameWriter&) = delete;
    FrameWriter& operator=(const FrameWriter&) = delete;

    // Queues a job, waiting while the queue is full; throws the error of an earlier job.
    void add(std::function<void()> job);
    // Waits until every queued job is written; throws the first job's error.
    void finish();

    double writeSeconds() const;  // spent in jobs, on the writer thread or inline
    double waitSeconds() const;   // the producer spent waiting in add() and finish()

  private:
    void loop();
    void runInline(std::function<void()> job);
    void rethrow();  // with the lock held

    const size_t capacity_;
    mutable std::mutex mutex_;
    std::condition_variable changed_;
    std::deque<std::function<void()>> queue_;
    bool busy_ = false, stopping_ = false;
    std::exception_ptr error_;
    double writeSeconds_ = 0, waitSeconds_ = 0;
    std::thread thread_;  // last: started once the members above exist; none inline
};

}  // namespace mcnr
