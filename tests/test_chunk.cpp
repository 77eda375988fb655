#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "tools/chunk.h"
#include "tools/output_dir.h"

using namespace mcnr;

TEST_CASE("a frame's window is n/2 frames on each side, clipped to the sequence", "[chunk]") {
    CHECK(windowOf(5, 9, 30).first == 1);
    CHECK(windowOf(5, 9, 30).last == 9);
    CHECK(windowOf(1, 9, 30).first == 0);
    CHECK(windowOf(28, 9, 30).last == 29);
    CHECK(windowOf(3, 1, 30).first == 3);
    CHECK(windowOf(3, 1, 30).last == 3);
}

TEST_CASE("the frames to render for some frames are their windows, merged", "[chunk]") {
    // A chunk 5-9 of 10 frames with n = 5: the halo 3-4 before it, nothing after the end.
    auto r = rangesToRender({5, 6, 7, 8, 9}, 5, 10);
    REQUIRE(r.size() == 1);
    CHECK(r[0].first == 3);
    CHECK(r[0].last == 9);
    // Frames left to do far apart need separate ranges; windows that touch are one.
    r = rangesToRender({2, 20, 25}, 5, 30);
    REQUIRE(r.size() == 2);
    CHECK((r[0].first == 0 && r[0].last == 4));
    CHECK((r[1].first == 18 && r[1].last == 27));
    r = rangesToRender({2, 7}, 5, 30);
    REQUIRE(r.size() == 1);
    CHECK((r[0].first == 0 && r[0].last == 9));
    CHECK(rangesToRender({}, 5, 30).empty());
}

TEST_CASE("temporary names are unique, hidden, keep the extension and name their writer",
          "[output]") {
    const std::string a = temporaryPathFor("/out/final/frame_0003.exr");
    const std::string b = temporaryPathFor("/out/final/frame_0003.exr");
    CHECK(a != b);
    const std::string name = std::filesystem::path(a).filename().string();
    CHECK(name.rfind(".frame_0003.", 0) == 0);
    CHECK(std::filesystem::path(a).extension() == ".exr");
    CHECK(std::filesystem::path(a).parent_path() == "/out/final");
    CHECK(temporaryWriterPid(name) == int(getpid()));
    CHECK(temporaryWriterPid("frame_0003.exr") == 0);
    CHECK(temporaryWriterPid(".frame_0003.12-xyz.tmp.exr") == 0);
}

TEST_CASE("a folder's lock is exclusive and goes with its holder", "[output]") {
    const auto dir = std::filesystem::temp_directory_path() / "mcnr_test_lock";
    std::filesystem::remove_all(dir);
    {
        const OutputLock held(dir.string());
        // flock locks belong to the open file: a second open in the same process conflicts too.
        CHECK_THROWS_WITH(OutputLock(dir.string()),
                          Catch::Contains("another mcnr (pid " + std::to_string(getpid()) + ")"));
    }
    CHECK_NOTHROW(OutputLock(dir.string()));
    std::filesystem::remove_all(dir);
}
