#include <OpenImageIO/imageio.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>

#include "renderer/integrator.h"
#include "test_helpers.h"
#include "tools/frame_io.h"

using namespace mcnr;

namespace {
std::filesystem::path tempDir(const char* name) {
    const auto dir = std::filesystem::temp_directory_path() / (std::string("mcnr_test_") + name);
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

Frame randomFrame(int w, int h) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-10.0f, 10.0f);
    Frame f(42, w, h);
    f.ambient = {0.1f, 0.2f, 0.3f};
    for (size_t i = 0; i < f.pixelCount(); ++i) {
        f.beauty[i] = {u(rng), u(rng), u(rng)};
        for (auto& field : f.fields) field[i] = {u(rng), u(rng), u(rng)};
        f.id[i] = uint32_t(rng());  // ids above 2^24 must survive: they are not floats
        f.z[i] = i % 7 == 0 ? std::numeric_limits<float>::infinity() : u(rng);
        f.normal[i] = {u(rng), u(rng), u(rng)};
        f.occluders[i].insert(uint32_t(rng() % 5));
        f.occluders[i].insert(uint32_t(rng() % 5));
        f.mirrored[i].ids = {1, 2, 3, IdSet::kOverflow};
        f.lightMask[i] = uint32_t(rng());
    }
    return f;
}
}  // namespace

TEST_CASE("EXR channel names are the documented ones", "[exr]") {
    const auto dir = tempDir("names");
    const Frame f = randomFrame(5, 3);
    const std::string path = (dir / "frame_0042.exr").string();
    writeFrameExr(path, f);
    auto in = OIIO::ImageInput::open(path);
    REQUIRE(in);
    std::set<std::string> names(in->spec().channelnames.begin(), in->spec().channelnames.end());
    for (const char* expected : {"R",
                                 "G",
                                 "B",
                                 "albedo.R",
                                 "albedo.G",
                                 "albedo.B",
                                 "emission.R",
                                 "emission.G",
                                 "emission.B",
                                 "shadow.R",
                                 "shadow.G",
                                 "shadow.B",
                                 "reflection.R",
                                 "reflection.G",
                                 "reflection.B",
                                 "spot.R",
                                 "spot.G",
                                 "spot.B",
                                 "id",
                                 "Z",
                                 "N.X",
                                 "N.Y",
                                 "N.Z",
                                 "occluders.0",
                                 "occluders.3",
                                 "mirrored.0",
                                 "mirrored.3",
                                 "lights"}) {
        INFO(expected);
        CHECK(names.count(expected) == 1);
    }
    CHECK(in->spec().channelformat(in->spec().channelindex("id")) == OIIO::TypeDesc::UINT32);
    CHECK(in->spec().channelformat(in->spec().channelindex("Z")) == OIIO::TypeDesc::FLOAT);
}

TEST_CASE("EXR values round-trip bit-exactly", "[exr]") {
    const auto dir = tempDir("roundtrip");
    const Frame f = randomFrame(37, 19);  // not a multiple of any tile or block size
    const std::string path = (dir / "f.exr").string();
    writeFrameExr(path, f);
    const Frame g = readFrameExr(path);
    CHECK(g.index == 42);
    CHECK(g.ambient == f.ambient);
    REQUIRE(g.width == f.width);
    REQUIRE(g.height == f.height);
    CHECK(std::memcmp(g.beauty.data(), f.beauty.data(), f.pixelCount() * sizeof(glm::vec3)) == 0);
    for (int k = 0; k < kFieldCount; ++k)
        CHECK(std::memcmp(g.fields[k].data(), f.fields[k].data(),
                          f.pixelCount() * sizeof(glm::vec3)) == 0);
    CHECK(g.id == f.id);
    CHECK(std::memcmp(g.z.data(), f.z.data(), f.pixelCount() * sizeof(float)) == 0);
    CHECK(std::memcmp(g.normal.data(), f.normal.data(), f.pixelCount() * sizeof(glm::vec3)) == 0);
    CHECK(g.occluders == f.occluders);
    CHECK(g.mirrored == f.mirrored);
    CHECK(g.lightMask == f.lightMask);
    // Nothing left behind under the temporary name.
    for (const auto& e : std::filesystem::directory_iterator(dir))
        CHECK(e.path().filename() == "f.exr");
}

TEST_CASE("a rendered frame round-trips through EXR and sequence.json", "[exr]") {
    Scene scene = test::smallPaperScene("paper-wood.json", 40, 30);
    Renderer renderer(scene);
    const Frame f = renderer.renderFrame(7);
    const auto dir = tempDir("rendered");
    writeFrameExr(framePath(dir.string(), 7, "exr"), f);
    writeBeautyPng(framePath(dir.string(), 7, "png"), f);
    CHECK(std::filesystem::exists(dir / "frame_0007.png"));
    const Frame g = readFrameExr((dir / "frame_0007.exr").string());
    CHECK(std::memcmp(g.field(Field::Shadow).data(), f.field(Field::Shadow).data(),
                      f.pixelCount() * 12) == 0);
    CHECK(g.id == f.id);

    const Sequence s = sequenceOf(renderer);
    CHECK(s.width == 40);
    writeSequence((dir / "sequence.json").string(), s);
    const Sequence r = readSequence((dir / "sequence.json").string());
    CHECK(r.objectNames == s.objectNames);
    CHECK(r.lightNames.size() == 11);
    REQUIRE(r.frames.size() == 30);
    for (size_t id = 1; id < f.transforms.model.size(); ++id)
        CHECK(r.frames[7].model[id] == f.transforms.model[id]);
    CHECK(r.frames[7].view == f.transforms.view);
    CHECK(r.frames[7].projection == f.transforms.projection);
}

TEST_CASE("reading an EXR without the mcnr channels names the missing one", "[exr]") {
    const auto dir = tempDir("missing");
    const std::string path = (dir / "plain.exr").string();
    OIIO::ImageSpec spec(4, 4, 3, OIIO::TypeDesc::FLOAT);
    std::vector<float> px(48, 0.5f);
    auto out = OIIO::ImageOutput::create(path);
    REQUIRE(out->open(path, spec));
    REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    out->close();
    CHECK_THROWS_WITH(readFrameExr(path), Catch::Contains("missing channel albedo.R"));
    CHECK_THROWS_WITH(readFrameExr((dir / "nope.exr").string()), Catch::Contains("nope.exr"));
}

TEST_CASE("an EXR header attribute larger than its file is refused before OpenEXR reads it",
          "[exr]") {
    // Found by fuzz_exr: OpenEXR 3.1 allocated and cleared the 1.3 GB that a damaged string
    // attribute declared (seconds, a libFuzzer timeout under ASan) before failing.
    const auto dir = tempDir("huge_attribute");
    const std::string good = (dir / "good.exr").string(), bad = (dir / "bad.exr").string();
    writeFrameExr(good, randomFrame(3, 2));
    std::ifstream in(good, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    // The first attribute: its name and type (null-terminated) after the 8-byte magic and
    // version, then its size.
    const size_t type = bytes.find('\0', 8) + 1, size = bytes.find('\0', type) + 1;
    REQUIRE(size + 4 < bytes.size());
    bytes.replace(size, 4, std::string("\x13\x00\x50\x50", 4));  // 0x50500013 bytes
    std::ofstream(bad, std::ios::binary) << bytes;
    CHECK_THROWS_WITH(readFrameExr(bad), Catch::Contains("bad.exr") && Catch::Contains("declares"));
    CHECK_THROWS_WITH(checkFrameExr(bad), Catch::Contains("declares 1347420179 bytes"));
    CHECK(readFileAttributes(bad).empty());
    // A value of a type OpenEXR knows is read by its type, not by its declared size: a channel
    // list that declares 0 bytes had OpenEXR read its channels as attributes, one of them
    // declaring 1.9 GB (found by fuzz_exr after the check above).
    std::string chlist;
    {
        std::ifstream g(good, std::ios::binary);
        chlist.assign((std::istreambuf_iterator<char>(g)), std::istreambuf_iterator<char>());
        const size_t at = chlist.find(std::string("chlist\0", 7)) + 7;
        chlist.replace(at, 4, std::string(4, '\0'));
    }
    std::ofstream(dir / "chlist.exr", std::ios::binary) << chlist;
    CHECK_THROWS_WITH(readFrameExr((dir / "chlist.exr").string()),
                      Catch::Contains("channels of type chlist declares 0 bytes"));
    // Not an EXR at all: refused by the header check, not handed to other readers.
    std::ofstream(dir / "text.exr") << "not an image";
    CHECK_THROWS_WITH(readFrameExr((dir / "text.exr").string()),
                      Catch::Contains("not an OpenEXR file"));
    // The good file still reads.
    CHECK(readFrameExr(good).width == 3);
}
