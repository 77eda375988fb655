#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

#include "denoise/denoiser.h"
#include "denoise/predict.h"
#include "renderer/integrator.h"
#include "synthetic.h"
#include "test_helpers.h"

using namespace mcnr;
using test::denoiseAll;
using test::SyntheticCamera;
using test::SyntheticObject;

namespace {

// A textured plane facing the camera, filling the view.
SyntheticObject wall(std::function<glm::vec3(glm::vec2)> albedo) {
    SyntheticObject o;
    o.albedo = std::move(albedo);
    o.shadow = glm::vec3(0.8f);
    return o;
}

}  // namespace

TEST_CASE("on a static scene nine frames lower the noise variance at least 8-fold", "[denoiser]") {
    std::vector<Frame> frames;
    for (int i = 0; i < 9; ++i)
        frames.push_back(test::syntheticFrame(
            i, 80, 60, {}, {wall([](glm::vec2) { return glm::vec3(0.5f); })}, {0.05f, 3}));
    const Frame noisy = frames[4];
    const auto out = denoiseAll(std::move(frames), DenoiseOptions{});
    REQUIRE(out.size() == 9);
    const DenoisedFrame& mid = out[4];
    std::vector<double> before, after;
    for (size_t p = 0; p < noisy.pixelCount(); ++p) {
        REQUIRE(mid.acceptance[int(Field::Albedo)].accepted[p] == 9);
        before.push_back(noisy.field(Field::Albedo)[p].x);
        after.push_back(mid.frame.field(Field::Albedo)[p].x);
    }
    const double ratio = test::variance(before) / test::variance(after);
    INFO("variance ratio " << ratio);
    CHECK(ratio >= 8.0);
    CHECK(ratio <= 11.0);  // the mean of 9 independent samples: 9-fold, no more
}

TEST_CASE("Figure 2: a dark disc moving over a bright background leaves no dark halo",
          "[denoiser]") {
    std::vector<Frame> frames;
    for (int i = 0; i < 5; ++i) {
        SyntheticObject background = wall([](glm::vec2) { return glm::vec3(1.0f); });
        SyntheticObject disc;
        disc.radius = 0.35f;
        disc.albedo = [](glm::vec2) { return glm::vec3(0.05f); };
        disc.model =
            glm::translate(glm::mat4(1.0f), glm::vec3(0.5f - 0.12f * i, 0.4f - 0.12f * i, 0.5f));
        frames.push_back(test::syntheticFrame(i, 64, 48, {}, {background, disc}));
    }
    const Frame current = frames[2];
    const auto out = denoiseAll(std::move(frames), DenoiseOptions{});
    const DenoisedFrame& mid = out[2];
    int idDrops = 0, background = 0;
    for (size_t p = 0; p < current.pixelCount(); ++p) {
        if (current.id[p] != 1) continue;
        ++background;
        idDrops += mid.acceptance[int(Field::Albedo)].idMismatch[p] > 0;
        INFO("pixel " << p);
        REQUIRE(mid.frame.field(Field::Albedo)[p].x == Approx(1.0f).margin(1e-4));
    }
    // The id test did the work: background pixels near the disc dropped predictors in which
    // the disc was inside the kernel.
    CHECK(idDrops > 40);
    CHECK(idDrops < background / 2);
}

TEST_CASE("reprojection of a rigidly moving textured plane matches the other frame", "[denoiser]") {
    auto texture = [](glm::vec2 q) {
        return glm::vec3(0.5f + 0.4f * std::sin(3.0f * q.x) * std::cos(2.0f * q.y));
    };
    auto frameAt = [&](int i) {
        SyntheticObject board = wall(texture);
        board.model =
            glm::rotate(glm::translate(glm::mat4(1.0f), glm::vec3(0.15f * i, -0.1f * i, -0.2f * i)),
                        0.08f * i, glm::normalize(glm::vec3(0.3f, 1.0f, 0.2f)));
        SyntheticCamera cam;
        cam.eye = glm::vec3(0.1f * i, 0.05f * i, 5.0f);
        return test::syntheticFrame(i, 64, 48, cam, {board});
    };
    const Frame fi = frameAt(0), fj = frameAt(2);
    const DenoiseOptions options;
    const PreparedFrame current = prepareFrame(fi, options.shadow),
                        predictor = prepareFrame(fj, options.shadow);
    // Mean relative error of the predicted albedo against frame i's own, where accepted.
    auto meanError = [&](const PredictedFrame& predicted, int& accepted) {
        double sum = 0.0;
        accepted = 0;
        for (size_t p = 0; p < fi.pixelCount(); ++p) {
            if (predicted.status[p] != PredictStatus::Accepted) continue;
            ++accepted;
            sum +=
                std::abs(predicted.fields[int(Field::Albedo)][p].x - fi.field(Field::Albedo)[p].x) /
                fi.field(Field::Albedo)[p].x;
        }
        return sum / std::max(1, accepted);
    };
    int accepted = 0;
    const double error = meanError(predictFrame(current, predictor, options), accepted);
    INFO("mean relative error " << error << " over " << accepted << " pixels");
    CHECK(accepted > int(fi.pixelCount()) * 6 / 10);
    CHECK(error < 0.01);

    // The same prediction as if the board had not moved is far off: the test sees motion.
    Frame still = fj;
    still.transforms.model[1] = fi.transforms.model[1];
    int wrongCount = 0;
    const double wrongError =
        meanError(predictFrame(current, prepareFrame(still, options.shadow), options), wrongCount);
    CHECK(wrongError > 5 * error);
}

namespace {
// Gradient energy of a field over the interior: a sharpness measure.
double sharpness(const Frame& f, const Image3& field) {
    double e = 0.0;
    for (int y = 4; y < f.height - 4; ++y)
        for (int x = 4; x < f.width - 4; ++x) {
            const size_t p = size_t(y) * f.width + x;
            const float gx = field[p + 1].x - field[p - 1].x,
                        gy = field[p + f.width].x - field[p - f.width].x;
            e += gx * gx + gy * gy;
        }
    return e;
}
}  // namespace

TEST_CASE(
    "zooming in: the singular-value test drops the shrunken predictors and keeps the output sharp",
    "[denoiser]") {
    // The camera moves towards a finely textured wall, 15% closer each frame.
    auto texture = [](glm::vec2 q) {
        return glm::vec3(0.5f + 0.4f * std::sin(25.0f * q.x) * std::sin(21.0f * q.y));
    };
    std::vector<Frame> frames;
    for (int i = 0; i < 9; ++i) {
        SyntheticCamera cam;
        cam.eye = glm::vec3(0.0f, 0.0f, 6.0f * std::pow(0.87f, float(i)));
        frames.push_back(test::syntheticFrame(i, 64, 48, cam, {wall(texture)}));
    }
    const Frame input = frames[4];
    const double inputSharpness = sharpness(input, input.field(Field::Albedo));

    DenoiseOptions temporalOnly;  // the temporal stage's sharpness, without the spatial stage
    temporalOnly.spatial.iterations = 0;
    const auto out = denoiseAll(frames, temporalOnly);
    const DenoisedFrame& mid = out[4];
    const double outputSharpness = sharpness(mid.frame, mid.frame.field(Field::Albedo));
    // Frames 0-2 show the wall at 0.66x, 0.57x, 0.76x... of its size now: M has a singular
    // value above 1.3 there, so they are dropped; frame 3 (0.87x) and the magnified frames stay.
    const size_t centre = size_t(24) * 64 + 32;
    CHECK(mid.acceptance[int(Field::Albedo)].singular[centre] == 3);
    CHECK(mid.acceptance[int(Field::Albedo)].accepted[centre] == 6);

    DenoiseOptions permissive = temporalOnly;
    permissive.svThreshold = 100.0f;
    const auto blurred = denoiseAll(frames, permissive);
    const double blurredSharpness =
        sharpness(blurred[4].frame, blurred[4].frame.field(Field::Albedo));
    INFO("sharpness input " << inputSharpness << ", output " << outputSharpness
                            << ", without the test " << blurredSharpness);
    CHECK(outputSharpness >= 0.9 * inputSharpness);
    CHECK(blurredSharpness < 0.97 * outputSharpness);
}

TEST_CASE("the shadow filter keeps a hard shadow edge sharp and averages either side",
          "[denoiser]") {
    // Left half in shadow (0.2), right half lit (1.0), with noise well inside the ratio of 2.
    Frame f =
        test::syntheticFrame(0, 40, 30, {}, {wall([](glm::vec2) { return glm::vec3(0.5f); })});
    std::mt19937 rng(5);
    std::normal_distribution<float> g(0.0f, 1.0f);
    for (int y = 0; y < f.height; ++y)
        for (int x = 0; x < f.width; ++x) {
            const float truth = x < 20 ? 0.2f : 1.0f;
            f.field(Field::Shadow)[size_t(y) * f.width + x] =
                glm::vec3(truth * (1.0f + 0.08f * g(rng)));
        }
    Image3 filtered;
    filterShadow(f, ShadowFilterOptions{}, filtered);
    std::vector<double> leftBefore, leftAfter, rightAfter, rightBefore;
    double edgeLeft = 0, edgeRight = 0;
    for (int y = 1; y < f.height - 1; ++y) {
        const size_t row = size_t(y) * f.width;
        edgeLeft += filtered[row + 19].x;
        edgeRight += filtered[row + 20].x;
        for (int x = 1; x < 18; ++x) {
            leftBefore.push_back(f.field(Field::Shadow)[row + x].x);
            leftAfter.push_back(filtered[row + x].x);
        }
        for (int x = 22; x < 39; ++x) {
            rightBefore.push_back(f.field(Field::Shadow)[row + x].x);
            rightAfter.push_back(filtered[row + x].x);
        }
    }
    // The columns on either side of the edge keep their own level: no blur across it.
    CHECK(edgeLeft / (f.height - 2) == Approx(0.2).epsilon(0.03));
    CHECK(edgeRight / (f.height - 2) == Approx(1.0).epsilon(0.03));
    // Either side is averaged over 3x3: variance down several-fold.
    CHECK(test::variance(leftBefore) / test::variance(leftAfter) > 5.0);
    CHECK(test::variance(rightBefore) / test::variance(rightAfter) > 5.0);

    // A plain 3x3 box filter would blur the edge; the ratio test is what keeps it.
    ShadowFilterOptions loose;
    loose.ratio = 100.0f;
    Image3 boxed;
    filterShadow(f, loose, boxed);
    double boxedEdge = 0;
    for (int y = 1; y < f.height - 1; ++y) boxedEdge += boxed[size_t(y) * f.width + 19].x;
    CHECK(boxedEdge / (f.height - 2) > 0.4);
}

TEST_CASE("window ends: the first and last frames come out of a cut-short window", "[denoiser]") {
    std::vector<Frame> frames;
    for (int i = 0; i < 5; ++i)
        frames.push_back(test::syntheticFrame(
            i, 24, 16, {}, {wall([](glm::vec2) { return glm::vec3(0.5f); })}, {0.05f, 9}));
    DenoiseOptions options;  // n = 9: the window is longer than the sequence
    const auto out = denoiseAll(frames, options);
    REQUIRE(out.size() == 5);
    for (int i = 0; i < 5; ++i) CHECK(out[size_t(i)].frame.index == i);
    for (size_t p = 0; p < frames[0].pixelCount(); ++p) {
        // Every frame of the short sequence was averaged, and nothing else: no frame outside it.
        for (int i : {0, 4}) {
            const FieldAcceptance& a = out[size_t(i)].acceptance[int(Field::Albedo)];
            REQUIRE(a.accepted[p] == 5);
            REQUIRE(a.offscreen[p] + a.idMismatch[p] + a.singular[p] + a.unpredictable[p] == 0);
        }
    }
}

TEST_CASE("what the denoiser does not filter comes out as rendered", "[denoiser]") {
    std::vector<Frame> frames;
    for (int i = 0; i < 3; ++i) {
        Frame f = test::syntheticFrame(
            i, 20, 12, {}, {wall([](glm::vec2 uv) { return glm::vec3(uv.x, 0.5f, uv.y); })},
            {0.05f, 5});
        // Every pass-through member holds something other than its default.
        for (size_t p = 0; p < f.pixelCount(); ++p) {
            f.lightMask[p] = uint32_t(p % 3);
            f.occluders[p].insert(uint32_t(1 + p % 2));
            f.mirrored[p].insert(uint32_t(2 + p % 3));
        }
        f.sampleCount.assign(f.pixelCount(), 7u);
        f.beautyVariance.assign(f.pixelCount(), glm::vec3(0.25f, 0.5f, float(i)));
        f.ambient = glm::vec3(0.1f, 0.2f, 0.3f);
        frames.push_back(std::move(f));
    }
    const auto out = denoiseAll(frames, DenoiseOptions{});
    REQUIRE(out.size() == 3);
    for (size_t i = 0; i < 3; ++i) {
        const Frame &in = frames[i], &o = out[i].frame;
        CHECK(o.index == in.index);
        CHECK(o.width == in.width);
        CHECK(o.height == in.height);
        CHECK(o.id == in.id);
        CHECK(o.z == in.z);
        CHECK(o.normal == in.normal);
        CHECK(o.occluders == in.occluders);
        CHECK(o.mirrored == in.mirrored);
        CHECK(o.lightMask == in.lightMask);
        CHECK(o.sampleCount == in.sampleCount);
        CHECK(o.beautyVariance == in.beautyVariance);
        CHECK(o.transforms.view == in.transforms.view);
        CHECK(o.transforms.projection == in.transforms.projection);
        CHECK(o.transforms.model == in.transforms.model);
        CHECK(o.transforms.light == in.transforms.light);
        CHECK(o.ambient == in.ambient);
        CHECK(o.beauty.size() == in.pixelCount());
        for (const Image3& field : o.fields) CHECK(field.size() == in.pixelCount());
    }
}

TEST_CASE("frames stream out as soon as their window is full, holding O(n) frames", "[denoiser]") {
    DenoiseOptions options;
    options.window = 5;
    Denoiser d(options);
    std::vector<int> emitted;
    for (int i = 10; i < 30; ++i) {  // a sequence need not start at 0
        for (const DenoisedFrame& r : d.push(test::syntheticFrame(
                 i, 8, 6, {}, {wall([](glm::vec2) { return glm::vec3(0.5f); })})))
            emitted.push_back(r.frame.index);
        CHECK(d.framesHeld() <= 5);
        // Frame i - 2 is out once frame i is in.
        CHECK(emitted.size() == size_t(std::max(0, i - 10 - 1)));
    }
    for (const DenoisedFrame& r : d.finish()) emitted.push_back(r.frame.index);
    REQUIRE(emitted.size() == 20);
    for (int i = 0; i < 20; ++i) CHECK(emitted[size_t(i)] == 10 + i);
    CHECK(d.framesHeld() == 0);
}

TEST_CASE("finish(1) gives the last frames one at a time, as finish() gives them together",
          "[denoiser]") {
    DenoiseOptions options;
    options.window = 5;
    auto frame = [](int i) {
        return test::syntheticFrame(
            i, 8, 6, {}, {wall([i](glm::vec2 p) {
                return glm::vec3(0.3f + 0.05f * float((i * 7 + int(p.x)) % 5));
            })});
    };
    Denoiser together(options), oneByOne(options);
    std::vector<DenoisedFrame> a, b;
    for (int i = 0; i < 7; ++i) {
        for (DenoisedFrame& r : together.push(frame(i))) a.push_back(std::move(r));
        for (DenoisedFrame& r : oneByOne.push(frame(i))) b.push_back(std::move(r));
    }
    for (DenoisedFrame& r : together.finish()) a.push_back(std::move(r));
    std::vector<DenoisedFrame> next = oneByOne.finish(1);  // frames 5 and 6 remain
    REQUIRE(next.size() == 1);
    CHECK(oneByOne.framesHeld() > 0);
    b.push_back(std::move(next.front()));
    next = oneByOne.finish(1);
    REQUIRE(next.size() == 1);
    b.push_back(std::move(next.front()));
    CHECK(oneByOne.framesHeld() == 0);  // reset with the last one
    CHECK(oneByOne.finish(1).empty());
    REQUIRE(a.size() == 7);
    REQUIRE(b.size() == 7);
    for (size_t i = 0; i < a.size(); ++i) {
        CHECK(b[i].frame.index == int(i));
        for (int k = 0; k < kFieldCount; ++k)
            CHECK(std::memcmp(a[i].frame.fields[k].data(), b[i].frame.fields[k].data(),
                              a[i].frame.pixelCount() * sizeof(glm::vec3)) == 0);
    }
    CHECK(oneByOne.push(frame(3)).empty());  // a new sequence may start anywhere
}

TEST_CASE("a highlight under a moving eye passes through unfiltered", "[denoiser]") {
    std::vector<Frame> frames;
    for (int i = 0; i < 5; ++i) {
        SyntheticObject o = wall([](glm::vec2) { return glm::vec3(0.5f); });
        o.spot = glm::vec3(0.3f);
        SyntheticCamera cam;
        cam.eye = glm::vec3(0.05f * i, 0.0f, 5.0f);
        frames.push_back(test::syntheticFrame(i, 32, 24, cam, {o}, {0.05f, 4}));
    }
    const Frame input = test::asDenoiserReads(frames[2]);
    DenoiseOptions temporalOnly;  // the spatial stage would filter the highlight
    temporalOnly.spatial.iterations = 0;
    temporalOnly.spotTurnDegrees = 0.0f;  // the paper's rule alone
    const auto out = denoiseAll(frames, temporalOnly);
    const DenoisedFrame& mid = out[2];
    int albedoChanged = 0;
    for (size_t p = 0; p < input.pixelCount(); ++p) {
        REQUIRE(mid.frame.field(Field::Spot)[p] == input.field(Field::Spot)[p]);
        CHECK(mid.acceptance[int(Field::Spot)].accepted[p] == 1);
        albedoChanged += mid.frame.field(Field::Albedo)[p] != input.field(Field::Albedo)[p];
    }
    // The interior's spot was dropped as unpredictable from all four other frames, while the
    // albedo, which moves with the wall, was averaged.
    CHECK(mid.acceptance[int(Field::Spot)].unpredictable[12 * 32 + 16] == 4);
    CHECK(albedoChanged > int(input.pixelCount()) * 8 / 10);

    // The eye turns about the wall by about 0.57 degrees a frame: within --spot-turn 1 for
    // the nearest frame on each side only, within 3 for all four.
    for (const auto& [turn, accepted] : {std::pair{1.0f, 3}, std::pair{3.0f, 5}}) {
        DenoiseOptions nearlyStill = temporalOnly;
        nearlyStill.spotTurnDegrees = turn;
        const DenoisedFrame m = denoiseAll(frames, nearlyStill)[2];
        INFO("spot turn " << turn);
        CHECK(m.acceptance[int(Field::Spot)].accepted[12 * 32 + 16] == accepted);
        CHECK(m.acceptance[int(Field::Spot)].unpredictable[12 * 32 + 16] == 5 - accepted);
    }
}

TEST_CASE("a moving occluder makes the shadow unpredictable, a rigid one does not", "[denoiser]") {
    for (bool moving : {false, true}) {
        std::vector<Frame> frames;
        for (int i = 0; i < 3; ++i) {
            SyntheticObject floor = wall([](glm::vec2) { return glm::vec3(0.5f); });
            SyntheticObject blocker;  // off screen: it only casts the recorded shadow
            blocker.model = glm::translate(glm::mat4(1.0f),
                                           glm::vec3(100.0f + (moving ? float(i) : 0.0f), 0, 0));
            blocker.radius = 0.1f;
            Frame f = test::syntheticFrame(i, 16, 12, {}, {floor, blocker}, {0.05f, 2});
            for (IdSet& s : f.occluders) s.insert(2);
            frames.push_back(std::move(f));
        }
        DenoiseOptions temporalOnly;  // the spatial stage would filter the moving shadow
        temporalOnly.spatial.iterations = 0;
        const auto out = denoiseAll(frames, temporalOnly);
        const size_t p = 6 * 16 + 8;
        INFO("moving " << moving);
        CHECK(out[1].acceptance[int(Field::Shadow)].accepted[p] == (moving ? 1 : 3));
        CHECK(out[1].acceptance[int(Field::Albedo)].accepted[p] == 3);
        if (moving)  // its own value, as the denoiser reads it
            CHECK(out[1].frame.field(Field::Shadow)[p] ==
                  test::asDenoiserReads(frames[1]).field(Field::Shadow)[p]);
    }
}

TEST_CASE("NaN in a predictor does not spread; NaN in the current pixel stays there",
          "[denoiser]") {
    std::vector<Frame> frames;
    for (int i = 0; i < 3; ++i)
        frames.push_back(test::syntheticFrame(
            i, 16, 12, {}, {wall([](glm::vec2) { return glm::vec3(0.5f); })}, {0.05f, 6}));
    const size_t hole = 5 * 16 + 7;
    frames[0].field(Field::Albedo)[hole] = glm::vec3(std::nanf(""));
    frames[1].field(Field::Spot)[hole + 3] = glm::vec3(std::numeric_limits<float>::infinity());
    const auto out = denoiseAll(frames, DenoiseOptions{});
    for (size_t p = 0; p < frames[1].pixelCount(); ++p) {
        if (p == hole + 3) continue;
        for (int k = 0; k < kFieldCount; ++k) REQUIRE(std::isfinite(out[1].frame.fields[k][p].x));
        REQUIRE(std::isfinite(out[1].frame.beauty[p].x));
    }
    // Around the NaN of frame 0, frame 1's pixels could not use frame 0.
    CHECK(out[1].acceptance[int(Field::Albedo)].accepted[hole] == 2);
    CHECK(std::isinf(out[1].frame.field(Field::Spot)[hole + 3].x));
}

TEST_CASE("edge sizes: one pixel, one frame, a window of one", "[denoiser]") {
    const Frame tiny =
        test::syntheticFrame(0, 1, 1, {}, {wall([](glm::vec2) { return glm::vec3(0.5f); })});
    const auto one = denoiseAll({tiny}, DenoiseOptions{});
    REQUIRE(one.size() == 1);
    CHECK(one[0].frame.field(Field::Albedo)[0] ==
          test::asDenoiserReads(tiny).field(Field::Albedo)[0]);
    DenoiseOptions single;
    single.window = 1;
    std::vector<Frame> frames;
    for (int i = 0; i < 3; ++i)
        frames.push_back(test::syntheticFrame(
            i, 5, 4, {}, {wall([](glm::vec2) { return glm::vec3(0.5f); })}, {0.1f, 1}));
    const auto out = denoiseAll(frames, single);
    REQUIRE(out.size() == 3);
    CHECK(out[1].frame.field(Field::Albedo) ==
          test::asDenoiserReads(frames[1]).field(Field::Albedo));
}

TEST_CASE("bad options and out-of-order frames are refused", "[denoiser]") {
    DenoiseOptions o;
    o.window = 4;
    CHECK_THROWS_WITH(Denoiser(o), Catch::Contains("--window"));
    o = {};
    o.svThreshold = 0.5f;
    CHECK_THROWS_WITH(Denoiser(o), Catch::Contains("--sv-threshold"));
    o = {};
    o.kernelA = 0.5f;
    CHECK_THROWS_AS(Denoiser(o), std::invalid_argument);
    o = {};
    o.shadow.ratio = 1.0f;
    CHECK_THROWS_AS(Denoiser(o), std::invalid_argument);
    for (float magnification : {0.9f, 4.5f, NAN}) {
        o = {};
        o.unwarpedMagnification = magnification;
        CHECK_THROWS_WITH(Denoiser(o), Catch::Contains("--unwarped-magnification"));
    }

    Denoiser d(DenoiseOptions{});
    auto wallFrame = [](int i, int w) {
        return test::syntheticFrame(i, w, 4, {}, {wall([](glm::vec2) { return glm::vec3(0.5f); })});
    };
    d.push(wallFrame(3, 6));
    CHECK_THROWS_WITH(d.push(wallFrame(5, 6)), Catch::Contains("expected frame 4, found frame 5"));
    CHECK_THROWS_WITH(d.push(wallFrame(4, 7)), Catch::Contains("7x4"));
    d.reset();
    CHECK(d.framesHeld() == 0);
    CHECK_NOTHROW(d.push(wallFrame(0, 7)));
}

TEST_CASE("a light that lights the point only in the predictor frame must not move", "[denoiser]") {
    std::vector<Frame> frames;
    for (int i = 0; i < 3; ++i) {
        SyntheticObject o = wall([](glm::vec2) { return glm::vec3(0.5f); });
        o.shadow = glm::vec3(i == 1 ? 0.0f : 1.0f);  // lit in frames 0 and 2 only
        Frame f = test::syntheticFrame(i, 12, 8, {}, {o});
        f.transforms.light = {
            glm::translate(glm::mat4(1.0f), glm::vec3(float(i), 5.0f, 0.0f))};  // the light moves
        std::fill(f.lightMask.begin(), f.lightMask.end(), i == 1 ? 0u : 1u);
        frames.push_back(std::move(f));
    }
    const auto out = denoiseAll(frames, DenoiseOptions{});
    const size_t p = 4 * 12 + 6;
    CHECK(out[1].frame.field(Field::Shadow)[p] == glm::vec3(0.0f));
    CHECK(out[1].acceptance[int(Field::Shadow)].unpredictable[p] == 2);
}

TEST_CASE("silhouettes of a static scene are averaged: zero-weight taps do not test ids",
          "[denoiser]") {
    std::vector<Frame> frames;
    for (int i = 0; i < 5; ++i) {
        SyntheticObject disc;
        disc.radius = 0.6f;
        disc.model = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.0f, 0.5f));
        frames.push_back(test::syntheticFrame(
            i, 48, 36, {}, {wall([](glm::vec2) { return glm::vec3(0.9f); }), disc}, {0.05f, 8}));
    }
    const auto out = denoiseAll(frames, DenoiseOptions{});
    const Frame& f = frames[2];
    int edgePixels = 0, averaged = 0;
    for (int y = 1; y < f.height - 1; ++y)
        for (int x = 1; x < f.width - 1; ++x) {
            const size_t p = size_t(y) * f.width + x;
            const bool edge = f.id[p - 1] != f.id[p] || f.id[p + 1] != f.id[p] ||
                              f.id[p - f.width] != f.id[p] || f.id[p + f.width] != f.id[p];
            if (!edge) continue;
            ++edgePixels;
            averaged += out[2].acceptance[int(Field::Albedo)].accepted[p] == 5;
        }
    CHECK(edgePixels > 30);
    CHECK(averaged == edgePixels);
}

TEST_CASE("with per-pixel variances the shadow filter blurs a penumbra no more than its noise",
          "[denoiser]") {
    // A soft shadow (a sine, every neighbour within the ratio of 2) with the renderer's
    // variance per pixel. Noise far below the 3x3's blur: the guard keeps the pixels' own
    // values, the paper's filter does not. Noise far above it: both average it away.
    auto meanSquaredErrors = [](float sigma, float amplitude) {
        Frame f =
            test::syntheticFrame(0, 40, 30, {}, {wall([](glm::vec2) { return glm::vec3(0.5f); })});
        std::mt19937 rng(11);
        std::normal_distribution<float> g(0.0f, 1.0f);
        std::vector<float> truth(f.pixelCount());
        for (size_t p = 0; p < f.pixelCount(); ++p) {
            truth[p] = 0.6f + amplitude * std::sin(0.8f * float(p % size_t(f.width)));
            f.field(Field::Shadow)[p] = glm::vec3(truth[p] + sigma * g(rng));
        }
        f.fieldVariance[size_t(Field::Shadow)].assign(f.pixelCount(), 3.0f * sigma * sigma);
        auto error = [&](const Image3& image) {
            double sum = 0.0;
            int n = 0;
            for (int y = 1; y < f.height - 1; ++y)
                for (int x = 1; x < f.width - 1; ++x, ++n)
                    sum += std::pow(
                        image[size_t(y) * f.width + x].x - truth[size_t(y) * f.width + x], 2);
            return sum / n;
        };
        ShadowFilterOptions paper;
        paper.guard = 0.0f;
        Image3 guarded, plain;
        filterShadow(f, ShadowFilterOptions{}, guarded);
        filterShadow(f, paper, plain);
        return std::array<double, 3>{error(f.field(Field::Shadow)), error(guarded), error(plain)};
    };
    const auto [ownLow, guardedLow, plainLow] = meanSquaredErrors(0.002f, 0.3f);
    INFO("low noise: own " << ownLow << ", guarded " << guardedLow << ", paper " << plainLow);
    CHECK(guardedLow < 1.5 * ownLow);
    CHECK(plainLow > 10.0 * ownLow);
    const auto [ownHigh, guardedHigh, plainHigh] = meanSquaredErrors(0.05f, 0.0f);
    INFO("high noise: own " << ownHigh << ", guarded " << guardedHigh << ", paper " << plainHigh);
    CHECK(guardedHigh < ownHigh / 5.0);
    CHECK(guardedHigh < 1.2 * plainHigh);
}

TEST_CASE("the shadow filter keeps a negative pixel as it is and its neighbours finite",
          "[denoiser]") {
    Frame f = test::syntheticFrame(0, 5, 5, {}, {wall([](glm::vec2) { return glm::vec3(0.5f); })});
    f.field(Field::Shadow)[12] = glm::vec3(-0.01f);
    Image3 out;
    filterShadow(f, ShadowFilterOptions{}, out);
    CHECK(out[12] == glm::vec3(-0.01f));
    for (const glm::vec3& v : out) CHECK(std::isfinite(v.x));
    CHECK(out[11].x ==
          Approx(f.field(Field::Shadow)[11].x));  // the negative pixel is not averaged in
}

TEST_CASE("the shadow filter's eight-pixel lanes filter as the rule says, bit for bit",
          "[denoiser]") {
    // Random ids and intensities around the ratio, with zeros, negatives, inf and NaN, at
    // sizes whose rows end in part of a group of eight.
    for (const auto& [w, h] : {std::pair{37, 23}, std::pair{10, 3}, std::pair{9, 5}}) {
        Frame f =
            test::syntheticFrame(0, w, h, {}, {wall([](glm::vec2) { return glm::vec3(0.5f); })});
        std::mt19937 rng(uint32_t(w * h));
        std::uniform_real_distribution<float> u(0.0f, 1.0f);
        Image3& shadow = f.field(Field::Shadow);
        for (size_t p = 0; p < f.pixelCount(); ++p) {
            f.id[p] = u(rng) < 0.2f ? 2u : 1u;
            const float r = u(rng);
            glm::vec3 v(0.3f + u(rng), 0.3f + u(rng), 0.3f + u(rng));
            if (r < 0.1f)
                v = glm::vec3(0.0f);
            else if (r < 0.13f)
                v = glm::vec3(-0.0f, 0.0f, -0.0f);
            else if (r < 0.16f)
                v.y = -0.5f;
            else if (r < 0.18f)
                v.x = std::numeric_limits<float>::infinity();
            else if (r < 0.2f)
                v.z = std::nanf("");
            else if (r < 0.25f)
                v *= 4.0f;  // beyond the ratio of most neighbours
            shadow[p] = v;
        }
        Image3 out;
        filterShadow(f, ShadowFilterOptions{}, out);
        int averaged = 0, mismatches = 0;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const size_t p = size_t(y) * w + x;
                const glm::vec3 c = shadow[p];
                const float a = c.x + c.y + c.z;
                glm::vec3 expected = c;
                if (std::isfinite(a)) {
                    glm::vec3 sum = c;
                    int count = 1;
                    for (int dy = -1; dy <= 1; ++dy)
                        for (int dx = -1; dx <= 1; ++dx) {
                            const int xx = x + dx, yy = y + dy;
                            if ((dx == 0 && dy == 0) || xx < 0 || yy < 0 || xx >= w || yy >= h)
                                continue;
                            const size_t q = size_t(yy) * w + xx;
                            const glm::vec3 n = shadow[q];
                            const float b = n.x + n.y + n.z;
                            if (f.id[q] == f.id[p] &&
                                ((a == 0.0f && b == 0.0f) ||
                                 (a > 0.0f && b > 0.0f && a < 2.0f * b && b < 2.0f * a))) {
                                sum += n;
                                ++count;
                            }
                        }
                    expected = sum / float(count);
                    averaged += count > 1;
                }
                mismatches += std::memcmp(&expected, &out[p], sizeof expected) != 0;
            }
        CHECK(mismatches == 0);
        CHECK(averaged > w * h / 4);
    }
}

TEST_CASE("frame order is checked even when a window of one has emptied", "[denoiser]") {
    DenoiseOptions single;
    single.window = 1;
    Denoiser d(single);
    auto wallFrame = [](int i) {
        return test::syntheticFrame(i, 4, 3, {}, {wall([](glm::vec2) { return glm::vec3(0.5f); })});
    };
    CHECK(d.push(wallFrame(3)).size() == 1);
    CHECK(d.framesHeld() == 0);
    CHECK_THROWS_WITH(d.push(wallFrame(1)), Catch::Contains("expected frame 4, found frame 1"));
    d.finish();  // a new sequence may start anywhere
    CHECK_NOTHROW(d.push(wallFrame(1)));
}

TEST_CASE("a constant background is not predicted; one that changes is", "[denoiser]") {
    // A disc moving over the background (id 0, every field 0), the eye moving too.
    auto frames = [](float changedEmission) {
        std::vector<Frame> out;
        for (int i = 0; i < 5; ++i) {
            SyntheticObject disc;
            disc.radius = 0.3f;
            disc.albedo = [](glm::vec2) { return glm::vec3(0.6f); };
            disc.model = glm::translate(glm::mat4(1.0f), glm::vec3(0.1f * float(i), 0.0f, 0.5f));
            SyntheticCamera cam;
            cam.eye = glm::vec3(0.02f * float(i), 0.0f, 5.0f);
            out.push_back(test::syntheticFrame(i, 40, 30, cam, {disc}, {0.05f, 9}));
        }
        // One background pixel of a predictor frame that differs: the background is no longer
        // constant over the window.
        if (changedEmission != 0.0f) out[1].field(Field::Emission)[0] = glm::vec3(changedEmission);
        return out;
    };
    DenoiseOptions o;
    o.window = 5;
    o.blendThreshold = 0.0f;  // every accepted prediction counts fully
    const std::vector<Frame> constant = frames(0.0f), changed = frames(0.5f);
    const DenoisedFrame still = denoiseAll(constant, o)[2], moving = denoiseAll(changed, o)[2];
    const Frame& noisy = constant[2];
    int pure = 0;
    for (size_t p = 0; p < noisy.pixelCount(); ++p) {
        if (noisy.id[p] != kBackgroundId) continue;
        ++pure;
        for (int k = 0; k < kFieldCount; ++k) {
            REQUIRE(still.frame.fields[k][p] == noisy.fields[k][p]);
            REQUIRE(still.acceptance[k].accepted[p] == 5);
        }
    }
    CHECK(pure > 300);
    // The changed pixel is predicted into frame 2's pixels near the corner, and averaged.
    CHECK(moving.frame.field(Field::Emission)[0].x > 0.0f);
    CHECK(still.frame.field(Field::Emission)[0].x == 0.0f);
}

TEST_CASE("a frame pushed only to predict is not denoised, and its neighbours do not change",
          "[denoiser]") {
    Renderer renderer(test::smallPaperScene("paper-wood.json", 40, 30));
    std::vector<Frame> frames;
    for (int i = 0; i < 8; ++i) frames.push_back(renderer.renderFrame(i));
    DenoiseOptions options;
    options.window = 5;
    const std::vector<DenoisedFrame> all = denoiseAll(frames, options);
    // Frames 2-4 asked for: 0-1 and 5-7 only predict (5 and 6 are in 4's window, 7 is in none).
    Denoiser d(options);
    std::vector<DenoisedFrame> some;
    for (const Frame& f : frames)
        for (DenoisedFrame& r : d.push(f, f.index >= 2 && f.index <= 4))
            some.push_back(std::move(r));
    for (DenoisedFrame& r : d.finish()) some.push_back(std::move(r));
    REQUIRE(some.size() == 3);
    for (size_t i = 0; i < some.size(); ++i) {
        const DenoisedFrame &got = some[i], &want = all[i + 2];
        REQUIRE(got.frame.index == int(i) + 2);
        CHECK(std::memcmp(got.frame.beauty.data(), want.frame.beauty.data(),
                          got.frame.pixelCount() * sizeof(glm::vec3)) == 0);
        for (int k = 0; k < kFieldCount; ++k) {
            CHECK(std::memcmp(got.frame.fields[k].data(), want.frame.fields[k].data(),
                              got.frame.pixelCount() * sizeof(glm::vec3)) == 0);
            CHECK(got.acceptance[size_t(k)].accepted == want.acceptance[size_t(k)].accepted);
        }
    }
    // Frame 4 averaged predictors from frames 5 and 6, which were never denoised.
    const auto& accepted = some[2].acceptance[int(Field::Albedo)].accepted;
    CHECK(*std::max_element(accepted.begin(), accepted.end()) == 5);
    // A new sequence after finish: nothing is left marked to skip.
    CHECK(d.push(frames[0]).empty());
    CHECK(d.finish().size() == 1);
}
