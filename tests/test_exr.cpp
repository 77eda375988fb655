#include <OpenImageIO/imageio.h>

#include <bit>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "renderer/integrator.h"
#include "test_helpers.h"
#include "tools/cryptomatte.h"
#include "tools/frame_io.h"
#include "tools/render_options.h"
#include "tools/version.h"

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
        if (i % 5 == 0) f.id[i] = 3;
        f.z[i] = i % 7 == 0 ? std::numeric_limits<float>::infinity() : u(rng);
        f.alpha[i] = std::fabs(u(rng)) / 10.0f;
        f.coverage.push_back(std::fabs(u(rng)) / 10.0f);
        for (auto& v : f.fieldVariance) v.push_back(std::fabs(u(rng)));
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
    CHECK(bookkeepingPath(path) == (dir / "frame_0042.mcnr.exr").string());
    auto in = OIIO::ImageInput::open(path);
    REQUIRE(in);
    const OIIO::ImageSpec& spec = in->spec();
    const std::vector<std::string> expected = {"R",
                                               "G",
                                               "B",
                                               "A",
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
                                               "N.X",
                                               "N.Y",
                                               "N.Z",
                                               "Z",
                                               "IndexOB.X",
                                               "CryptoObject00.R",
                                               "CryptoObject00.G",
                                               "CryptoObject00.B",
                                               "CryptoObject00.A"};
    std::set<std::string> names(spec.channelnames.begin(), spec.channelnames.end());
    CHECK(names == std::set<std::string>(expected.begin(), expected.end()));
    CHECK(spec.alpha_channel == spec.channelindex("A"));
    for (const std::string& c : expected) {
        INFO(c);
        CHECK(spec.channelformat(spec.channelindex(c)) == OIIO::TypeDesc::FLOAT);
    }
    // The bookkeeping: the exact ids and the predictability record, as uint32.
    auto book = OIIO::ImageInput::open(bookkeepingPath(path));
    REQUIRE(book);
    for (const char* c :
         {"id", "occluders.0", "occluders.3", "mirrored.0", "mirrored.3", "lights"}) {
        INFO(c);
        const int index = book->spec().channelindex(c);
        REQUIRE(index >= 0);
        CHECK(book->spec().channelformat(index) == OIIO::TypeDesc::UINT32);
    }
    CHECK(book->spec().nchannels == 10 + 1 + kFieldCount);  // and coverage, fieldVariance.*
}

TEST_CASE("EXR values round-trip bit-exactly", "[exr]") {
    const auto dir = tempDir("roundtrip");
    // Not a multiple of any tile or block size; the rows span three of the writer's bands of 64,
    // the last one short.
    const Frame f = randomFrame(37, 150);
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
    CHECK(std::memcmp(g.alpha.data(), f.alpha.data(), f.pixelCount() * sizeof(float)) == 0);
    CHECK(g.coverage == f.coverage);
    CHECK(g.fieldVariance == f.fieldVariance);
    CHECK(std::memcmp(g.normal.data(), f.normal.data(), f.pixelCount() * sizeof(glm::vec3)) == 0);
    CHECK(g.occluders == f.occluders);
    CHECK(g.mirrored == f.mirrored);
    CHECK(g.lightMask == f.lightMask);
    // Nothing left behind under the temporary names.
    std::set<std::string> files;
    for (const auto& e : std::filesystem::directory_iterator(dir))
        files.insert(e.path().filename().string());
    CHECK(files == std::set<std::string>{"f.exr", "f.mcnr.exr"});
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
    CHECK_THROWS_WITH(readFrameExr(path), Catch::Contains("plain.exr: missing channel A"));
    CHECK_THROWS_WITH(readFrameExr((dir / "nope.exr").string()), Catch::Contains("nope.exr"));
    // A frame without its bookkeeping, or with another frame's.
    const std::string a = (dir / "a.exr").string(), b = (dir / "b.exr").string();
    Frame f = randomFrame(4, 4);
    writeFrameExr(a, f);
    f.index = 43;
    writeFrameExr(b, f);
    std::filesystem::rename(bookkeepingPath(b), bookkeepingPath(a));
    CHECK_THROWS_WITH(readFrameExr(a), Catch::Contains("a.mcnr.exr: expected the bookkeeping of"));
    CHECK_THROWS_WITH(checkFrameExr(b), Catch::Contains("b.mcnr.exr: cannot read"));
    CHECK(readRenderKey(b).empty());
}

namespace {
// Every pixel of one channel of an EXR, as float.
std::vector<float> readChannel(const std::string& path, const std::string& name) {
    auto in = OIIO::ImageInput::open(path);
    REQUIRE(in);
    const int c = in->spec().channelindex(name);
    REQUIRE(c >= 0);
    std::vector<float> v(size_t(in->spec().width) * size_t(in->spec().height));
    REQUIRE(in->read_image(0, 0, c, c + 1, OIIO::TypeDesc::FLOAT, v.data()));
    return v;
}
}  // namespace

TEST_CASE("the background's depth is written finite and read back as +inf", "[exr]") {
    const auto dir = tempDir("zsentinel");
    const Frame f = randomFrame(9, 4);
    const std::string path = (dir / "z.exr").string();
    writeFrameExr(path, f);
    const std::vector<float> z = readChannel(path, "Z");
    for (size_t i = 0; i < f.pixelCount(); ++i) {
        INFO(i);
        CHECK(std::isfinite(z[i]));
        CHECK(z[i] == (std::isinf(f.z[i]) ? kBackgroundDepth : f.z[i]));
    }
    CHECK(std::isinf(readFrameExr(path).z[0]));
}

TEST_CASE("half colour is the float rounded to half, the rest stays exact", "[exr]") {
    const auto dir = tempDir("half");
    Frame f = randomFrame(11, 70);             // two of the writer's bands of rows
    f.beauty[0] = {1e6f, -1e6f, 1.0f / 3.0f};  // beyond half's range: clamped, not inf
    f.beauty[1].x = std::numeric_limits<float>::quiet_NaN();  // stays NaN
    ExrHeader header;
    header.colour = ColourDepth::Half;
    const std::string path = (dir / "h.exr").string();
    writeFrameExr(path, f, header);
    {
        auto in = OIIO::ImageInput::open(path);
        REQUIRE(in);
        for (const char* c : {"R", "A", "albedo.G", "spot.B"})
            CHECK(in->spec().channelformat(in->spec().channelindex(c)) == OIIO::TypeDesc::HALF);
        for (const char* c : {"N.X", "Z", "IndexOB.X", "CryptoObject00.R", "CryptoObject00.G"})
            CHECK(in->spec().channelformat(in->spec().channelindex(c)) == OIIO::TypeDesc::FLOAT);
    }
    const Frame g = readFrameExr(path);
    auto half = [](float v) {
        float out;
        uint16_t h;  // through OpenImageIO's own conversion
        OIIO::convert_pixel_values(OIIO::TypeDesc::FLOAT, &v, OIIO::TypeDesc::HALF, &h, 1);
        OIIO::convert_pixel_values(OIIO::TypeDesc::HALF, &h, OIIO::TypeDesc::FLOAT, &out, 1);
        return out;
    };
    CHECK(g.beauty[0] == glm::vec3(kHalfMax, -kHalfMax, half(1.0f / 3.0f)));
    CHECK(g.beauty[0].z != 1.0f / 3.0f);
    CHECK(std::isnan(g.beauty[1].x));
    for (size_t i = 2; i < f.pixelCount(); ++i) {
        INFO(i);
        CHECK(g.beauty[i].x == half(f.beauty[i].x));
        CHECK(g.field(Field::Shadow)[i].y == half(f.field(Field::Shadow)[i].y));
        CHECK(g.alpha[i] == half(f.alpha[i]));
        CHECK(std::fabs(g.beauty[i].x - f.beauty[i].x) <= std::fabs(f.beauty[i].x) / 1024.0f);
    }
    CHECK(g.id == f.id);
    CHECK(g.occluders == f.occluders);
    CHECK(std::memcmp(g.normal.data(), f.normal.data(), f.pixelCount() * sizeof(glm::vec3)) == 0);
    CHECK(std::memcmp(g.z.data(), f.z.data(), f.pixelCount() * sizeof(float)) == 0);
}

TEST_CASE("a rendered frame's Cryptomatte layer, index and metadata", "[exr][cryptomatte]") {
    Scene scene = test::smallPaperScene("paper-wood.json", 40, 30);
    scene.settings.samplesPerPixel = 4;
    Renderer renderer(scene);
    FrameStats stats;
    const Frame f = renderer.renderFrame(7, &stats);
    const auto dir = tempDir("crypto");
    const std::string path = framePath(dir.string(), 7, "exr");
    writeFrameExr(
        path, f,
        exrHeaderFor(renderer, renderKey(renderer.scene(), 7), ColourDepth::Half, stats.seconds));

    auto in = OIIO::ImageInput::open(path);
    REQUIRE(in);
    const OIIO::ImageSpec& spec = in->spec();
    // The specification's metadata, under the key that names the layer.
    const std::string key = "cryptomatte/" + cryptomatteKey("CryptoObject") + "/";
    CHECK(spec.get_string_attribute(key + "name") == "CryptoObject");
    CHECK(spec.get_string_attribute(key + "hash") == "MurmurHash3_32");
    CHECK(spec.get_string_attribute(key + "conversion") == "uint32_to_float32");
    const auto manifest = nlohmann::json::parse(spec.get_string_attribute(key + "manifest"));
    REQUIRE(manifest.size() == scene.objects.size());
    for (const Object& o : scene.objects) {
        char hex[9];
        std::snprintf(hex, sizeof hex, "%08x", cryptomatteHashBits(o.name));
        CHECK(manifest.at(o.name) == hex);
    }
    // Rank 0 is the centre object's hash with its coverage; IndexOB is the id as a float.
    const std::vector<float> rank0 = readChannel(path, "CryptoObject00.R"),
                             coverage0 = readChannel(path, "CryptoObject00.G"),
                             index = readChannel(path, "IndexOB.X"), alpha = readChannel(path, "A");
    std::set<uint32_t> seen;
    for (size_t i = 0; i < f.pixelCount(); ++i) {
        INFO(i);
        const uint32_t id = f.id[i];
        CHECK(index[i] == float(id));
        if (id == kBackgroundId) {
            CHECK(rank0[i] == 0.0f);
            continue;
        }
        seen.insert(id);
        CHECK(std::bit_cast<uint32_t>(rank0[i]) == cryptomatteHashBits(scene.objects[id - 1].name));
        REQUIRE(f.coverage.size() == f.pixelCount());
        CHECK(coverage0[i] == f.coverage[i]);
        CHECK(f.coverage[i] <= f.alpha[i]);
        CHECK(alpha[i] == f.alpha[i]);  // k / 4 is exact in half
    }
    CHECK(seen.size() >= 3);

    // What a frame says about itself.
    CHECK(spec.get_string_attribute("Software") == std::string("mcnr ") + kVersion);
    CHECK(spec.get_int_attribute("mcnr:frame") == 7);
    CHECK(spec.get_string_attribute("mcnr:render_key") == renderKey(scene, 7));
    CHECK(spec.get_string_attribute("mcnr:scene") == scene.path);
    const OIIO::ParamValue* background = spec.find_attribute("mcnr:background");
    REQUIRE(background);
    CHECK(std::memcmp(background->data(), &scene.settings.background[0], 12) == 0);
    CHECK(spec.get_int_attribute("samplesPerPixel") == 4);
    CHECK(spec.get_float_attribute("renderTimeSeconds", -1.0f) == float(stats.seconds));
    // worldToCamera (left-handed, +z forward) and worldToNDC ((0, 0) top left, (1, 1) bottom
    // right), row vectors as in Imath: the first object's origin lands where the renderer's
    // own transforms put it.
    const OIIO::ParamValue* toCamera = spec.find_attribute("worldToCamera", OIIO::TypeMatrix44);
    const OIIO::ParamValue* toNdc = spec.find_attribute("worldToNDC", OIIO::TypeMatrix44);
    REQUIRE(toCamera);
    REQUIRE(toNdc);
    glm::mat4 camera, ndc;
    std::memcpy(&camera[0][0], toCamera->data(), 64);
    std::memcpy(&ndc[0][0], toNdc->data(), 64);
    const glm::vec4 world = f.transforms.model[1] * glm::vec4(0, 0, 0, 1);
    const glm::vec4 cam = camera * world, n = ndc * world;
    const glm::vec4 px = f.transforms.objectToScreen(1) * glm::vec4(0, 0, 0, 1);
    CHECK(cam.z == Approx(-(f.transforms.view * world).z));
    CHECK(cam.z > 0.0f);
    CHECK(n.x / n.w * 40.0f == Approx(px.x / px.w));
    CHECK(n.y / n.w * 30.0f == Approx(px.y / px.w));
    // The bookkeeping carries the same frame and key.
    auto book = OIIO::ImageInput::open(bookkeepingPath(path));
    REQUIRE(book);
    CHECK(book->spec().get_string_attribute("mcnr:render_key") == renderKey(scene, 7));
    CHECK(readRenderKey(path) == renderKey(scene, 7));
}

TEST_CASE("MurmurHash3 and the Cryptomatte hash match published values", "[cryptomatte]") {
    // MurmurHash3_x86_32 with seed 0.
    CHECK(murmurHash3_32("") == 0u);
    CHECK(murmurHash3_32("hello") == 0x248bfa47u);
    CHECK(murmurHash3_32("The quick brown fox jumps over the lazy dog") == 0x2e4ff723u);
    // Names and hashes from the manifests of the specification's sample images
    // (sample_images/cornellBox_CryptoWildcard.0001.exr, debug_images/special_chars.exr).
    CHECK(cryptomatteHashBits("rect_[_top") == 0xc1fa3f1fu);
    CHECK(cryptomatteHashBits("Rect_]_left") == 0x5d230490u);
    CHECK(cryptomatteHashBits("sphere_?_2") == 0x86de553au);
    CHECK(cryptomatteHashBits("name, with, comma") == 0x62fa4db8u);
    CHECK(cryptomatteHashBits("\xd1\x80\xd0\xb0\xd0\xb2\xd0\xbd\xd0\xb8\xd0\xbd\xd0\xb0") ==
          0x9623511eu);  // UTF-8 "равнина"
    // and the keys of their layers' metadata.
    CHECK(cryptomatteKey("uCryptoWildcard") == "2ae4678");
    CHECK(cryptomatteKey("special_chars") == "fbb35e3");
    // The float conversion never gives a denormal, inf or NaN: exponent 0 and 255 flip bit 23.
    for (int i = 0; i < 20000; ++i) {
        const std::string name = "object " + std::to_string(i);
        const uint32_t raw = murmurHash3_32(name), bits = cryptomatteHashBits(name);
        const uint32_t exponent = (raw >> 23) & 0xff;
        CHECK(bits == ((exponent == 0 || exponent == 255) ? raw ^ (1u << 23) : raw));
        CHECK(std::isnormal(cryptomatteId(name)));
    }
    // The manifest is JSON from each name (escaped) to its 8 hex digits.
    const auto m = nlohmann::json::parse(cryptomatteManifest({"a\"b", "floor"}));
    CHECK(m.size() == 2);
    char hex[9];
    std::snprintf(hex, sizeof hex, "%08x", cryptomatteHashBits("a\"b"));
    CHECK(m.at("a\"b") == hex);
}

TEST_CASE("alpha is the fraction of camera samples that hit an object", "[exr][alpha]") {
    Scene scene = test::smallPaperScene("paper-wood.json", 40, 30);
    scene.settings.samplesPerPixel = 8;
    const Frame f = Renderer(scene).renderFrame(7);
    int partial = 0, full = 0, none = 0;
    for (size_t i = 0; i < f.pixelCount(); ++i) {
        INFO(i);
        const float a = f.alpha[i];
        REQUIRE(a >= 0.0f);
        REQUIRE(a <= 1.0f);
        CHECK(a * 8.0f == std::round(a * 8.0f));  // k of the 8 samples
        partial += a > 0.0f && a < 1.0f;
        full += a == 1.0f;
        none += a == 0.0f;
        // A pixel whose centre and every sample miss is background; one whose samples all hit
        // has an object at its centre unless it is a hole between objects.
        if (a == 0.0f) CHECK(f.id[i] == kBackgroundId);
    }
    CHECK(full > int(f.pixelCount()) / 2);
    CHECK(none > 0);
    CHECK(partial > 0);  // the silhouettes against the background
    // The denoiser carries it through.
    Frame copy;
    copyAllButShading(f, copy);
    CHECK(copy.alpha == f.alpha);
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
