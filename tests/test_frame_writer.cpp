// The writer thread behind `mcnr run`: jobs in order, a bounded queue, errors back to the
// producer and nothing written after a failure.
#include <catch2/catch.hpp>
#include <chrono>
#include <future>
#include <stdexcept>
#include <thread>
#include <vector>

#include "tools/frame_writer.h"
#include "tools/render_options.h"

using namespace mcnr;
using namespace std::chrono_literals;

TEST_CASE("the writer runs every job in order before finish returns", "[writer]") {
    std::vector<int> done;
    FrameWriter writer(2);
    for (int k = 0; k < 20; ++k) writer.add([&done, k] { done.push_back(k); });
    writer.finish();
    REQUIRE(done.size() == 20);
    for (int k = 0; k < 20; ++k) CHECK(done[size_t(k)] == k);
    CHECK(writer.writeSeconds() >= 0.0);
}

TEST_CASE("the writer's queue is bounded: add waits while it is full", "[writer]") {
    std::promise<void> release;
    std::shared_future<void> released = release.get_future().share();
    FrameWriter writer(1);
    writer.add([released] { released.wait(); });  // being written
    // Returns once the writer has taken the first job (the queue has one place): then the
    // first is being written, held, and this one waits in the queue.
    writer.add([] {});
    auto third = std::async(std::launch::async, [&] { writer.add([] {}); });
    CHECK(third.wait_for(100ms) == std::future_status::timeout);  // blocked: the queue is full
    release.set_value();
    CHECK(third.wait_for(10s) == std::future_status::ready);
    third.get();
    writer.finish();
}

TEST_CASE("a failed write comes back as one input error and stops the writer", "[writer]") {
    bool laterJobRan = false;
    FrameWriter writer(4);
    writer.add([] { throw std::runtime_error("out/noisy/frame_0002.exr: No space left"); });
    // Whether this add comes before or after the failure, it never runs once the error is in.
    try {
        writer.add([&] { laterJobRan = true; });
    } catch (const InputError&) {
    }
    CHECK_THROWS_AS(writer.finish(), InputError);
    CHECK_THROWS_WITH(writer.finish(), Catch::Contains("frame_0002.exr: No space left"));
    CHECK_THROWS_AS(writer.add([&] { laterJobRan = true; }), InputError);
    CHECK_FALSE(laterJobRan);
}

TEST_CASE("an inline writer runs each job inside add, and stops at the first failure", "[writer]") {
    const std::thread::id caller = std::this_thread::get_id();
    std::vector<int> done;
    FrameWriter writer(0);
    for (int k = 0; k < 5; ++k)
        writer.add([&done, k, caller] {
            CHECK(std::this_thread::get_id() == caller);
            done.push_back(k);
        });
    REQUIRE(done == std::vector<int>{0, 1, 2, 3, 4});  // each written before add returned
    CHECK(writer.waitSeconds() == 0.0);
    CHECK_THROWS_WITH(writer.add([] { throw std::runtime_error("final/frame_0005.exr: full"); }),
                      Catch::Contains("frame_0005.exr: full"));
    bool laterJobRan = false;
    CHECK_THROWS_AS(writer.add([&] { laterJobRan = true; }), InputError);
    CHECK_THROWS_AS(writer.finish(), InputError);
    CHECK_FALSE(laterJobRan);
}
