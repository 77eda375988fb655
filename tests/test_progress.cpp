#include <catch2/catch.hpp>

#include "tools/progress.h"

using namespace mcnr;

TEST_CASE("the time left is no guess from an almost empty clock", "[progress]") {
    // 10 s into a 10-frame job with 0.02 frames done: mostly start-up, no estimate yet.
    CHECK(timeLeftText(10.0, 0.02, 10) == "estimating");
    CHECK(timeLeftText(0.5, 0.5, 10) == "estimating");
    // After a whole frame, or a tenth of the work, the rate so far.
    CHECK(timeLeftText(4.0, 1.0, 10) == "36 s");
    CHECK(timeLeftText(30.0, 0.5, 3) == "2 min 30 s");
    CHECK(timeLeftText(12.0, 10.0, 10) == "0 s");
}

TEST_CASE("the bar's rate is rays over render seconds, as the summaries print", "[progress]") {
    ProgressBar bar("test", 2, /*quiet=*/true);
    CHECK(bar.mraysPerSecond() == 0.0);
    bar.addRays(3'000'000, 1.0);
    bar.addRays(1'000'000, 1.0);
    CHECK(bar.mraysPerSecond() == Approx(2.0));
}
