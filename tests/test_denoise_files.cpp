// The denoiser on real renders: in process and from the files `mcnr render` writes.
#include <tbb/global_control.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "denoise/denoiser.h"
#include "denoise/motion.h"
#include "denoise/predict_detail.h"
#include "renderer/integrator.h"
#include "synthetic.h"
#include "test_helpers.h"
#include "tools/frame_io.h"
#include "tools/metrics.h"

using namespace mcnr;

TEST_CASE("denoising from files gives the pixels of denoising in process", "[denoiser][files]") {
    Scene scene = test::smallPaperScene("paper-wood.json", 48, 36);
    scene.settings.frameCount = 6;
    Renderer renderer(scene);
    const auto dir = std::filesystem::temp_directory_path() / "mcnr_test_denoise_files";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);

    DenoiseOptions options;
    options.window = 5;
    Denoiser inProcess(options);
    std::vector<DenoisedFrame> a, b;
    writeSequence((dir / "sequence.json").string(), sequenceOf(renderer));
    for (int f = 0; f < 6; ++f) {
        Frame frame = renderer.renderFrame(f);
        writeFrameExr(framePath(dir.string(), f, "exr"), frame);
        for (DenoisedFrame& d : inProcess.push(std::move(frame))) a.push_back(std::move(d));
    }
    for (DenoisedFrame& d : inProcess.finish()) a.push_back(std::move(d));

    const Sequence read = readSequence((dir / "sequence.json").string());
    Denoiser fromFiles(options);
    for (int f = 0; f < 6; ++f) {
        Frame frame = readFrameExr(framePath(dir.string(), f, "exr"));
        frame.transforms = read.frames[size_t(f)];
        for (DenoisedFrame& d : fromFiles.push(std::move(frame))) b.push_back(std::move(d));
    }
    for (DenoisedFrame& d : fromFiles.finish()) b.push_back(std::move(d));

    REQUIRE(a.size() == 6);
    REQUIRE(b.size() == 6);
    for (size_t i = 0; i < 6; ++i) {
        const size_t bytes = a[i].frame.pixelCount() * sizeof(glm::vec3);
        CHECK(std::memcmp(a[i].frame.beauty.data(), b[i].frame.beauty.data(), bytes) == 0);
        for (int k = 0; k < kFieldCount; ++k) {
            CHECK(std::memcmp(a[i].frame.fields[k].data(), b[i].frame.fields[k].data(), bytes) ==
                  0);
            CHECK(a[i].acceptance[size_t(k)].accepted == b[i].acceptance[size_t(k)].accepted);
        }
    }
    // And the denoiser did something on this scene: the floor's albedo was averaged.
    int averaged = 0;
    for (uint8_t n : a[2].acceptance[int(Field::Albedo)].accepted) averaged += n >= 4;
    CHECK(averaged > int(a[2].frame.pixelCount()) / 3);
}

TEST_CASE("the rolling ball's shadow is not predictable and the static floor's is",
          "[denoiser][files]") {
    Scene scene = test::smallPaperScene("paper-gray.json", 80, 61);
    Renderer renderer(scene);
    DenoiseOptions options;
    options.window = 5;
    Denoiser d(options);
    std::vector<DenoisedFrame> out;
    for (int f = 10; f < 15; ++f)
        for (DenoisedFrame& r : d.push(renderer.renderFrame(f))) out.push_back(std::move(r));
    for (DenoisedFrame& r : d.finish()) out.push_back(std::move(r));
    const DenoisedFrame& mid = out[2];
    REQUIRE(mid.frame.index == 12);
    uint32_t ballId = 0, floorId = 0;
    for (size_t i = 0; i < scene.objects.size(); ++i) {
        if (scene.objects[i].name == "red_ball") ballId = uint32_t(i + 1);
        if (scene.objects[i].name == "floor") floorId = uint32_t(i + 1);
    }
    int ballShadowed = 0, ballShadowUnpredictable = 0, ballShadowFlagged = 0, clearFloor = 0,
        clearFloorPredictable = 0;
    for (size_t p = 0; p < mid.frame.pixelCount(); ++p) {
        if (mid.frame.id[p] != floorId) continue;
        const IdSet& occ = mid.frame.occluders[p];
        const bool byBall = std::find(occ.ids.begin(), occ.ids.end(), ballId) != occ.ids.end();
        const FieldAcceptance& a = mid.acceptance[int(Field::Shadow)];
        if (byBall) {
            ++ballShadowed;
            ballShadowUnpredictable += a.accepted[p] == 1;  // nothing averaged
            ballShadowFlagged += a.unpredictable[p] > 0;    // and the predictability rule said so
        } else if (occ.empty() && a.offscreen[p] + a.idMismatch[p] + a.singular[p] == 0) {
            ++clearFloor;
            clearFloorPredictable += a.unpredictable[p] == 0;
        }
    }
    CHECK(ballShadowed > 20);
    CHECK(ballShadowUnpredictable == ballShadowed);
    CHECK(ballShadowFlagged > ballShadowed * 8 / 10);
    CHECK(clearFloor > 200);
    // Unoccluded floor pixels can still be unpredictable where the ball's shadow reaches them
    // in another frame of the window; most are predictable.
    CHECK(clearFloorPredictable > clearFloor * 6 / 10);
}

TEST_CASE("denoised pixels do not depend on the thread count", "[denoiser][files][determinism]") {
    Scene scene = test::smallPaperScene("paper-wood.json", 40, 30);
    Renderer renderer(scene);
    std::vector<Frame> frames;
    for (int f = 0; f < 5; ++f) frames.push_back(renderer.renderFrame(f));
    auto run = [&](int threads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
        DenoiseOptions options;
        options.window = 5;
        Denoiser d(options);
        std::vector<DenoisedFrame> out;
        for (const Frame& f : frames)
            for (DenoisedFrame& r : d.push(f)) out.push_back(std::move(r));
        for (DenoisedFrame& r : d.finish()) out.push_back(std::move(r));
        return out;
    };
    const auto one = run(1), two = run(2);
    REQUIRE(one.size() == two.size());
    for (size_t i = 0; i < one.size(); ++i)
        for (int k = 0; k < kFieldCount; ++k)
            CHECK(std::memcmp(one[i].frame.fields[k].data(), two[i].frame.fields[k].data(),
                              one[i].frame.pixelCount() * sizeof(glm::vec3)) == 0);
}

TEST_CASE("a denoised frame keeps only what predicting its neighbours needs, and predicts the same",
          "[denoiser][memory]") {
    for (int spp : {1, 2}) {  // 2 spp: with the renderer's per-pixel variances
        Scene scene = test::smallPaperScene("paper-wood.json", 48, 36);
        scene.settings.samplesPerPixel = spp;
        Renderer renderer(scene);
        const DenoiseOptions options;
        const PreparedFrame current = prepareFrame(renderer.renderFrame(3), options.shadow);
        PreparedFrame predictor = prepareFrame(renderer.renderFrame(4), options.shadow);
        const PredictedFrame before = predictFrame(current, predictor, options);
        const size_t full = heldBytes(predictor);
        keepOnlyPredictorData(predictor);
        INFO(spp << " spp: " << full << " bytes held, " << heldBytes(predictor) << " kept");
        CHECK(heldBytes(predictor) < full / 2);
        const PredictedFrame after = predictFrame(current, predictor, options);
        REQUIRE(after.status == before.status);
        int accepted = 0;
        for (PredictStatus s : before.status) accepted += s == PredictStatus::Accepted;
        CHECK(accepted > int(before.status.size()) / 3);  // the test predicts something
        for (int k = 0; k < kFieldCount; ++k)
            CHECK(std::memcmp(after.fields[size_t(k)].data(), before.fields[size_t(k)].data(),
                              before.fields[size_t(k)].size() * sizeof(glm::vec3)) == 0);
    }
}

TEST_CASE("the window holds the frames already denoised in their predictor form",
          "[denoiser][memory]") {
    Scene scene = test::smallPaperScene("paper-wood.json", 48, 36);
    Renderer renderer(scene);
    DenoiseOptions options;
    options.window = 5;
    Denoiser d(options);
    const size_t full = heldBytes(prepareFrame(renderer.renderFrame(0), options.shadow));
    std::vector<DenoisedFrame> out;
    for (int f = 0; f < 5; ++f)
        for (DenoisedFrame& r : d.push(renderer.renderFrame(f))) out.push_back(std::move(r));
    // Frames 1 to 4 are held; 1 and 2 have been denoised.
    REQUIRE(d.framesHeld() == 4);
    // Frames 3 and 4 wait for their turn, compactly: about two thirds of a prepared frame.
    const size_t waiting = heldBytes(prepareWaiting(renderer.renderFrame(0), options.shadow));
    INFO(d.bytesHeld() << " bytes held, a prepared frame " << full << ", a waiting one "
                       << waiting);
    CHECK(waiting < full * 7 / 10);
    CHECK(d.bytesHeld() < full * 23 / 10);  // two waiting, two in the predictor form
    CHECK(d.bytesHeld() > 2 * waiting);
    // What the window freed of frames 0 to 2, supersampling reads: it comes out with them.
    REQUIRE(out.size() == 3);
    for (const DenoisedFrame& r : out) {
        const Frame rendered = renderer.renderFrame(r.frame.index);
        CHECK(r.noisy.index == rendered.index);
        CHECK(r.noisy.id == rendered.id);
        CHECK(r.noisy.coverage == rendered.coverage);
        REQUIRE(r.noisy.beauty.size() == rendered.pixelCount());
        for (const Image3& field : r.noisy.fields) REQUIRE(field.size() == rendered.pixelCount());
        const size_t bytes = rendered.pixelCount() * sizeof(glm::vec3);
        // The beauty and the fields as the denoiser read them: at half precision.
        const Frame read = prepareFrame(rendered, options.shadow).frame;
        CHECK(std::memcmp(r.noisy.beauty.data(), read.beauty.data(), bytes) == 0);
        for (int k = 0; k < kFieldCount; ++k)
            CHECK(std::memcmp(r.noisy.fields[size_t(k)].data(), read.fields[size_t(k)].data(),
                              bytes) == 0);
        // Which is the rendered values to within a half's rounding.
        for (size_t p = 0; p < rendered.pixelCount(); ++p)
            for (int c = 0; c < 3; ++c) {
                const float b = rendered.beauty[p][c], s = rendered.field(Field::Shadow)[p][c];
                REQUIRE(std::abs(read.beauty[p][c] - b) <= std::abs(b) * 0x1p-11f + 0x1p-25f);
                REQUIRE(std::abs(read.field(Field::Shadow)[p][c] - s) <=
                        std::abs(s) * 0x1p-11f + 0x1p-25f);
            }
    }
}

namespace {
template <class T>
bool sameBytes(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}
}  // namespace

TEST_CASE("a waiting frame, made current, holds every plane as prepareFrame makes it",
          "[denoiser][memory]") {
    for (int spp : {1, 2}) {
        Scene scene = test::smallPaperScene("paper-wood.json", 48, 36);
        scene.settings.samplesPerPixel = spp;
        Renderer renderer(scene);
        const DenoiseOptions options;
        Frame rendered = renderer.renderFrame(3);
        // Unusable pixels (a non-finite field) have zeroed taps: their values must come back
        // from elsewhere.
        rendered.field(Field::Albedo)[100] = glm::vec3(std::nanf(""), 0.5f, 0.25f);
        rendered.field(Field::Spot)[101] = glm::vec3(INFINITY, 0.0f, 1.0f);
        rendered.field(Field::Shadow)[102] = glm::vec3(std::nanf(""));
        // ... or a value beyond the half floats' range.
        rendered.field(Field::Emission)[103] = glm::vec3(1e6f, 0.0f, 2.0f);
        // A beauty beyond that range makes its pixel unusable too, and is kept as rendered.
        rendered.beauty[104] = glm::vec3(0.5f, 7e4f, 1.0f);
        const glm::vec3 shadow104 = rendered.field(Field::Shadow)[104];
        const PreparedFrame whole = prepareFrame(rendered, options.shadow);
        PreparedFrame held = prepareWaiting(rendered, options.shadow);
        INFO(spp << " spp: " << heldBytes(whole) << " bytes prepared, " << heldBytes(held)
                 << " waiting");
        CHECK(heldBytes(held) < heldBytes(whole) * 7 / 10);
        CHECK(held.frame.fields[int(Field::Albedo)].empty());
        CHECK(held.frame.fields[int(Field::Shadow)].empty());
        CHECK(held.frame.beauty.empty());
        CHECK(held.frame.occluders.empty());
        makeCurrent(held);
        CHECK(!held.stowed);
        for (int k = 0; k < kFieldCount; ++k) {
            CHECK(sameBytes(held.frame.fields[size_t(k)], whole.frame.fields[size_t(k)]));
            CHECK(sameBytes(held.variance[size_t(k)], whole.variance[size_t(k)]));
        }
        CHECK(sameBytes(held.filteredShadow, whole.filteredShadow));
        CHECK(expandIdSets(held.occluders) == rendered.occluders);
        CHECK(expandIdSets(whole.occluders) == rendered.occluders);
        CHECK(expandIdSets(held.mirrored) == rendered.mirrored);
        CHECK(expandIdSets(whole.mirrored) == rendered.mirrored);
        CHECK(sameBytes(held.taps, whole.taps));
        // Into a frame's recycled taps, larger or smaller: the same taps.
        for (size_t size : {size_t(7), whole.taps.size() + 100}) {
            std::vector<TapValues> recycled(size);
            for (TapValues& t : recycled) t.v.fill(0x3c00);  // 1.0: must not survive
            CHECK(sameBytes(prepareWaiting(rendered, options.shadow, std::move(recycled)).taps,
                            whole.taps));
        }
        CHECK(held.tapIds == whole.tapIds);
        CHECK(expandIdSets(held.nearOccluders) == expandIdSets(whole.nearOccluders));
        // Those pixels keep their fields as rendered; the others are at half precision.
        CHECK(held.frame.field(Field::Emission)[103] == glm::vec3(1e6f, 0.0f, 2.0f));
        CHECK(std::isnan(held.frame.field(Field::Albedo)[100].x));
        CHECK(held.frame.field(Field::Albedo)[100].y == 0.5f);
        CHECK(held.tapIds[held.tapIndex(103 % 48, 103 / 48)] == kUnusableId);
        CHECK(held.tapIds[held.tapIndex(104 % 48, 104 / 48)] == kUnusableId);
        CHECK(held.frame.beauty[104] == glm::vec3(0.5f, 7e4f, 1.0f));
        CHECK(held.frame.field(Field::Shadow)[104] == shadow104);
        CHECK(sameBytes(held.frame.beauty, whole.frame.beauty));
        CHECK(held.frame.beauty[105] != rendered.beauty[105]);  // the others at half precision
        int rounded = 0;
        for (size_t p = 0; p < rendered.pixelCount(); ++p) {
            const glm::vec3 a = rendered.field(Field::Albedo)[p],
                            b = held.frame.field(Field::Albedo)[p];
            if (p == 100) continue;
            rounded += a != b;
            for (int c = 0; c < 3; ++c) CHECK(std::fabs(b[c] - a[c]) <= std::fabs(a[c]) * 0x1p-11f);
        }
        CHECK(rounded > 0);
        makeCurrent(held);  // a frame that is current already is left as it is
        CHECK(sameBytes(held.frame.fields[int(Field::Spot)], whole.frame.fields[int(Field::Spot)]));
    }
}

TEST_CASE("id sets interned: one entry per distinct set, every pixel's set given back",
          "[denoiser][memory]") {
    std::vector<IdSet> plane(1000);
    for (size_t p = 0; p < plane.size(); ++p) {
        if (p % 7 == 0) plane[p].insert(3);
        if (p % 11 == 0) plane[p].insert(5);
        if (p % 13 == 0) plane[p].insert(uint32_t(p % 2 + 8));
    }
    for (uint32_t id = 1; id <= 5; ++id) plane[999].insert(id + 20);  // overflowed
    const IdSetPlane interned = internIdSets(plane);
    CHECK(expandIdSets(interned) == plane);
    std::vector<IdSet> distinct = interned.sets;
    CHECK(distinct.size() <= 12);
    for (size_t i = 0; i < distinct.size(); ++i)
        for (size_t j = i + 1; j < distinct.size(); ++j) CHECK(!(distinct[i] == distinct[j]));
    CHECK(interned[999].overflowed());
    CHECK(internIdSets({}).size() == 0);
}

TEST_CASE("a prepared frame's 4x4 block codes are the plain definition's, and one key each",
          "[denoiser][kernel]") {
    // The codes let the tile kernel test a 4x4 by its first tap (detail::blockCode): made a
    // row of blocks at a time from the frame's depths, they must be the plain 16-tap loop's,
    // and the taps of a uniform block must have one key in a pair. Scenes with textures, a
    // mirror and a self-occluding shape, with unusable (NaN) pixels; paper-wood large enough
    // that most of its blocks' depths spread by less than the codes hold (at 61x45 none do).
    struct Shot {
        const char* name;
        int width, height;
    };
    for (const Shot shot :
         {Shot{"paper-wood.json", 160, 120}, Shot{"shot-orbit-mirror.json", 61, 45},
          Shot{"shot-spin-ushape.json", 61, 45}}) {
        const char* name = shot.name;
        Scene scene = test::smallPaperScene(name, shot.width, shot.height);
        Renderer renderer(scene);
        Frame rendered = renderer.renderFrame(4);
        for (int x = 20; x < 26; ++x)
            for (int y = 10; y < 16; ++y)
                rendered.field(Field::Spot)[size_t(y * shot.width + x)] = glm::vec3(NAN);
        const PreparedFrame held = prepareFrame(std::move(rendered), ShadowFilterOptions{});
        const PreparedFrame other = prepareFrame(renderer.renderFrame(2), ShadowFilterOptions{});
        const detail::PairPredictor pair(other, held);
        REQUIRE(held.blockCodes.size() == held.taps.size() + 3);
        int uniform = 0, unknown = 0, unusable = 0;
        for (size_t q = 0; q < held.taps.size(); ++q) {
            const uint8_t code = held.blockCodes[q];
            REQUIRE(code == detail::blockCode(held, q));
            if (code == detail::kMixedBlock) continue;
            ++uniform;
            unknown += code == detail::kUnknownSpread;
            unusable += held.tapIds[q] == kUnusableId;
            float low = INFINITY, high = -INFINITY;
            for (int j = 0; j < 4; ++j)
                for (int i = 0; i < 4; ++i) {
                    const size_t t = q + size_t(j * held.stride + i);
                    REQUIRE(pair.keys[t] == pair.keys[q]);
                    low = std::min(low, detail::tapDepth(held.taps[t]));
                    high = std::max(high, detail::tapDepth(held.taps[t]));
                }
            if (code != detail::kUnknownSpread)
                CHECK(high - low <= float(code - 1) * detail::kBlockSpreadUnit * low);
        }
        INFO(name << ": " << uniform << " uniform blocks, " << unknown << " of unknown spread, "
                  << unusable << " unusable");
        CHECK(uniform > int(held.taps.size()) / 4);
        CHECK(uniform < int(held.taps.size()));
        if (shot.width == 160) CHECK(uniform - unknown > uniform / 4);
    }
}

TEST_CASE("the tile kernel's lanes predict as the one-pixel kernel does",
          "[denoiser][files][kernel]") {
    // The tile kernel places, weighs and tests the plain 4x4 for a tile's pixels together in
    // vector lanes (FMA, gathers); predict() does it one pixel at a time and is itself tested
    // against eq. 4-7 in double. They may differ by rounding only: a borderline test may fall
    // the other way for a few pixels, and the fields agree to float rounding. The shots cover
    // a zoom (warped kernels), an orbiting camera with a mirror, and a fast ball (occlusion);
    // with the default magnification for the plain 4x4, and with 1.1, which sends many more
    // pixels to the warped kernel.
    for (const char* name :
         {"paper-wood.json", "shot-zoom.json", "shot-orbit-mirror.json", "shot-fast-ball.json"})
        for (const float magnification : {DenoiseOptions{}.unwarpedMagnification, 1.1f}) {
            Scene scene = test::smallPaperScene(name, 61, 45);  // tiles cut at both edges
            Renderer renderer(scene);
            DenoiseOptions options;
            options.unwarpedMagnification = magnification;
            const PreparedFrame current = prepareFrame(renderer.renderFrame(4), options.shadow);
            for (int other : {1, 3, 6}) {
                const PreparedFrame predictor =
                    prepareFrame(renderer.renderFrame(other), options.shadow);
                const PredictedFrame one = predictFrame(current, predictor, options);
                const detail::PairPredictor pair(current, predictor);
                const CameraUnprojection camera(current.frame.transforms);
                const int w = current.frame.width, h = current.frame.height;
                for (const Isa isa : test::processorIsas()) {
                    const test::IsaForced build(isa);
                    int differ = 0, accepted = 0;
                    double worst = 0.0;
                    for (int y0 = 0; y0 < h; y0 += 8)
                        for (int x0 = 0; x0 < w; x0 += 8) {
                            const int x1 = std::min(x0 + 8, w), y1 = std::min(y0 + 8, h);
                            std::vector<detail::Prediction> lanes(64);
                            detail::predictTile(current, pair, camera, options, x0, y0, x1, y1,
                                                lanes);
                            for (int i = 0; i < (x1 - x0) * (y1 - y0); ++i) {
                                const size_t p = size_t(y0 + i / (x1 - x0)) * size_t(w) +
                                                 size_t(x0 + i % (x1 - x0));
                                if (lanes[size_t(i)].status != one.status[p]) {
                                    ++differ;
                                    continue;
                                }
                                if (one.status[p] != PredictStatus::Accepted) continue;
                                ++accepted;
                                for (int k = 0; k < kFieldCount; ++k)
                                    for (int c = 0; c < 3; ++c) {
                                        const float a = lanes[size_t(i)].values[3 * k + c],
                                                    b = one.fields[size_t(k)][p][c];
                                        worst = std::max(worst,
                                                         double(std::fabs(a - b)) /
                                                             std::max(1.0, double(std::fabs(b))));
                                    }
                            }
                        }
                    INFO(name << " (magnification " << magnification << "), frame 4 from " << other
                              << ", kernel build " << test::isaName(isa) << ": " << accepted
                              << " accepted, " << differ
                              << " statuses differ, worst field difference " << worst);
                    CHECK(accepted > w * h / 4);
                    CHECK(differ <= w * h / 500);
                    CHECK(worst < 1e-5);
                }
            }
        }
}

TEST_CASE("without its drop reasons a frame denoises to the same pixels and counts",
          "[denoiser][memory]") {
    Scene scene = test::smallPaperScene("paper-wood.json", 40, 30);
    Renderer renderer(scene);
    std::vector<Frame> frames;
    for (int f = 0; f < 5; ++f) frames.push_back(renderer.renderFrame(f));
    DenoiseOptions lean;
    lean.window = 5;
    lean.dropReasons = false;
    DenoiseOptions full = lean;
    full.dropReasons = true;
    const auto a = test::denoiseAll(frames, full), b = test::denoiseAll(frames, lean);
    REQUIRE(a.size() == b.size());
    int dropped = 0;
    for (size_t i = 0; i < a.size(); ++i)
        for (int k = 0; k < kFieldCount; ++k) {
            CHECK(sameBytes(a[i].frame.fields[k], b[i].frame.fields[k]));
            CHECK(a[i].acceptance[k].accepted == b[i].acceptance[k].accepted);
            CHECK(a[i].effectiveCount[k] == b[i].effectiveCount[k]);
            CHECK(b[i].acceptance[k].idMismatch.empty());
            CHECK(b[i].acceptance[k].unpredictable.empty());
            for (uint8_t v : a[i].acceptance[k].offscreen) dropped += v;
        }
    CHECK(dropped > 0);  // the full frames do record reasons
    // What reads the reasons says so rather than reading past them.
    CHECK_THROWS_AS(predictableMask(b[2]), std::invalid_argument);
    const auto dir = std::filesystem::temp_directory_path() / "mcnr_test_lean";
    std::filesystem::create_directories(dir);
    const std::string path = (dir / "frame_0002.exr").string();
    CHECK_THROWS_AS(writeDenoisedExr(path, b[2], {}), std::invalid_argument);
    CHECK(!std::filesystem::exists(path));
    std::filesystem::remove_all(dir);
}
