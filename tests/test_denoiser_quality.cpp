// The denoiser's defences on shots beyond the paper's (issue 14): the depth test, mixed taps,
// conservative shadow predictability, the variance-aware blend; and the kernel against a plain
// double-precision implementation of eq. 4-7 (issue 15).
#include <catch2/catch.hpp>
#include <cmath>

#include "denoise/denoiser.h"
#include "denoise/kernel.h"
#include "denoise/predict.h"
#include "denoise/predict_detail.h"
#include "synthetic.h"

using namespace mcnr;
using test::denoiseAll;
using test::SyntheticCamera;
using test::SyntheticObject;

namespace {

SyntheticObject plane(float albedo) {
    SyntheticObject o;
    o.albedo = [albedo](glm::vec2) { return glm::vec3(albedo); };
    o.shadow = glm::vec3(0.8f);
    return o;
}

// Nine 48x36 frames of a board with the texture 0.5 + 0.4 sin(k x) under a camera that
// slides by fractions of a pixel, with Gaussian noise sigma (seeds 7 + seedStep i) and the
// renderer's per-pixel variance set to match.
std::vector<Frame> slidingSineFrames(float k, float sigma, uint32_t seedStep) {
    std::vector<Frame> frames;
    for (int i = 0; i < 9; ++i) {
        SyntheticObject board = plane(0.0f);
        board.albedo = [k](glm::vec2 q) { return glm::vec3(0.5f + 0.4f * std::sin(k * q.x)); };
        SyntheticCamera cam;
        cam.eye = glm::vec3(0.013f * float(i), 0.007f * float(i), 5.0f);
        cam.target = cam.eye - glm::vec3(0, 0, 5);
        Frame f =
            test::syntheticFrame(i, 48, 36, cam, {board}, {sigma, 7 + seedStep * uint32_t(i)});
        for (std::vector<float>& v : f.fieldVariance)
            v.assign(f.pixelCount(), 3.0f * sigma * sigma);
        frames.push_back(std::move(f));
    }
    return frames;
}

// A bright back plane and a dark disc in front of it, both parts of ONE object (one id, one
// motion), seen by a camera sliding sideways: parallax hides different parts of the plane
// behind the disc in each frame, with the same transformation number.
std::vector<Frame> oneObjectTwoDepths() {
    std::vector<Frame> frames;
    for (int i = 0; i < 5; ++i) {
        SyntheticObject back = plane(1.0f), front = plane(0.0f);
        front.radius = 0.6f;
        front.model = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.0f, 2.0f));
        SyntheticCamera cam;
        cam.eye = glm::vec3(0.25f * float(i - 2), 0.0f, 5.0f);
        cam.target = cam.eye - glm::vec3(0, 0, 5);
        Frame f = test::syntheticFrame(i, 64, 48, cam, {back, front});
        for (uint32_t& id : f.id)
            if (id == 2) id = 1;       // the disc is part of the plane's object
        f.transforms.model.resize(2);  // one object
        frames.push_back(std::move(f));
    }
    return frames;
}

}  // namespace

TEST_CASE("depth test: a part of the object that passes behind another part is not averaged",
          "[denoiser][quality]") {
    std::vector<Frame> frames = oneObjectTwoDepths();
    const Frame current = frames[2];
    DenoiseOptions temporalOnly;  // the temporal stage's depth test, without the spatial stage
    temporalOnly.spatial.iterations = 0;
    const auto out = denoiseAll(std::move(frames), temporalOnly);
    const DenoisedFrame& mid = out[2];
    int backPixels = 0, occludedDrops = 0;
    double worst = 0.0;
    for (size_t p = 0; p < current.pixelCount(); ++p) {
        if (!(current.z[p] > 4.5f)) continue;  // the back plane (depth 5), not the disc (3)
        ++backPixels;
        worst = std::max(worst, std::abs(1.0 - mid.frame.field(Field::Albedo)[p].x));
        occludedDrops += mid.acceptance[int(Field::Albedo)].occluded[p] > 0;
    }
    INFO("back-plane pixels " << backPixels << ", with an occlusion drop " << occludedDrops);
    REQUIRE(backPixels > 1000);
    CHECK(occludedDrops > 50);  // the plane's pixels the disc covers in another frame
    CHECK(worst < 1e-3);        // and none of the disc's darkness reached the plane
}

TEST_CASE("mixed taps: a predictor pixel whose jittered sample saw another object is refused",
          "[denoiser][quality]") {
    // A dark disc on a bright plane, and a camera that moves (so the views differ): in the
    // predictor frames a ring of plane pixels around the disc is mixed, their value darkened by
    // a sample of the disc; in the current frame they are pure.
    std::vector<Frame> frames;
    for (int i = 0; i < 5; ++i) {
        SyntheticObject disc = plane(0.0f);
        disc.radius = 0.5f;
        disc.model = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.0f, 0.01f));
        SyntheticCamera cam;
        cam.eye = glm::vec3(0.0f, 0.0f, 5.0f + 0.001f * float(i));  // moves, but by a hair
        Frame f = test::syntheticFrame(i, 48, 36, cam, {plane(1.0f), disc});
        f.coverage.assign(f.pixelCount(), 1.0f);
        if (i != 2)
            for (int y = 1; y + 1 < f.height; ++y)
                for (int x = 1; x + 1 < f.width; ++x) {
                    const size_t p = size_t(y) * size_t(f.width) + size_t(x);
                    const bool nearDisc = f.id[p] == 1 && (f.id[p - 1] == 2 || f.id[p + 1] == 2);
                    if (!nearDisc) continue;
                    f.coverage[p] = 0.5f;
                    f.field(Field::Albedo)[p] = glm::vec3(0.5f);
                }
        frames.push_back(std::move(f));
    }
    const Frame current = frames[2];
    const auto out = denoiseAll(std::move(frames), DenoiseOptions{});
    double worst = 0.0;
    for (size_t p = 0; p < current.pixelCount(); ++p)
        if (current.id[p] == 1)
            worst = std::max(worst, std::abs(1.0 - out[2].frame.field(Field::Albedo)[p].x));
    CHECK(worst < 1e-3);
}

TEST_CASE("mixed taps are averaged when the whole view is the same (temporal antialiasing)",
          "[denoiser][quality]") {
    std::vector<Frame> frames;
    for (int i = 0; i < 5; ++i) {
        Frame f = test::syntheticFrame(i, 16, 12, {}, {plane(1.0f)});
        f.coverage.assign(f.pixelCount(), i == 2 ? 1.0f : 0.5f);
        frames.push_back(std::move(f));
    }
    const auto out = denoiseAll(std::move(frames), DenoiseOptions{});
    CHECK(out[2].acceptance[int(Field::Albedo)].accepted[6 * 16 + 8] == 5);
}

TEST_CASE("a pixel whose shadow rays missed a nearby moving occluder keeps its own shadow",
          "[denoiser][quality]") {
    // A floor (id 1) and a moving occluder (id 2, out of view). In every frame the pixels of a
    // band record the occluder, but the band's centre pixel's own rays missed it.
    std::vector<Frame> frames;
    const int w = 24, h = 16;
    const size_t centre = size_t(8) * w + 12;
    for (int i = 0; i < 5; ++i) {
        SyntheticObject occluder = plane(0.5f);
        occluder.radius = 0.01f;
        occluder.model = glm::translate(glm::mat4(1.0f), glm::vec3(100.0f + float(i), 0, 0));
        Frame f = test::syntheticFrame(i, w, h, {}, {plane(1.0f), occluder});
        for (int y = 6; y <= 10; ++y)
            for (int x = 10; x <= 14; ++x)
                if (size_t(y) * w + size_t(x) != centre) f.occluders[size_t(y) * w + x].insert(2);
        frames.push_back(std::move(f));
    }
    const auto out = denoiseAll(std::move(frames), DenoiseOptions{});
    const FieldAcceptance& shadow = out[2].acceptance[int(Field::Shadow)];
    CHECK(shadow.unpredictable[centre] == 4);
    CHECK(shadow.accepted[centre] == 1);
    CHECK(shadow.accepted[0] == 5);  // far from the band the floor's shadow is averaged
}

TEST_CASE("with little noise the blend reverts towards the pixel: no resampling blur",
          "[denoiser][quality]") {
    // A fine texture under a camera that moves by fractions of a pixel: every prediction is a
    // cubic resampling that blurs it. With the renderer's per-pixel variance small (many
    // samples per pixel) the result must stay within the noise of the input; the plain mean
    // blurs it far beyond.
    const float sigma = 0.002f;
    const std::vector<Frame> frames = slidingSineFrames(40.0f, sigma, 0);
    const Frame current = frames[4];
    auto meanSquaredChange = [&](float threshold) {
        DenoiseOptions options;
        options.blendThreshold = threshold;
        const auto out = denoiseAll(frames, options);
        double sum = 0.0;
        int n = 0;
        for (int y = 4; y < current.height - 4; ++y)
            for (int x = 4; x < current.width - 4; ++x) {
                const size_t p = size_t(y) * size_t(current.width) + size_t(x);
                const double d =
                    out[4].frame.field(Field::Albedo)[p].x - current.field(Field::Albedo)[p].x;
                sum += d * d;
                ++n;
            }
        return sum / n;
    };
    const double blended = meanSquaredChange(DenoiseOptions{}.blendThreshold);
    const double plainMean = meanSquaredChange(0.0f);
    INFO("mean squared change: blend " << blended << ", plain mean " << plainMean
                                       << ", input noise variance " << sigma * sigma);
    CHECK(blended < 3.0 * sigma * sigma);
    CHECK(plainMean > 10.0 * sigma * sigma);
}

namespace {
// Eq. 4-7 written plainly, in double, over the whole bounding box of the warped kernel: the
// reference the optimised kernel is tested against.
double keys(double x, double a) {
    x = std::abs(x);
    if (x < 1) return ((a + 2) * x - (a + 3)) * x * x + 1;
    if (x < 2) return ((a * x - 5 * a) * x + 8 * a) * x - 4 * a;
    return 0;
}
}  // namespace

TEST_CASE("the kernel predicts as a plain double-precision eq. 4-7 does", "[denoiser][quality]") {
    auto texture = [](glm::vec2 q) {
        return glm::vec3(0.5f + 0.4f * std::sin(3.0f * q.x) * std::cos(2.0f * q.y));
    };
    auto frameAt = [&](int i) {
        SyntheticObject board = plane(0.0f);
        board.albedo = texture;
        board.model = glm::rotate(glm::mat4(1.0f), 0.2f * float(i), glm::vec3(0.2f, 0.3f, 1.0f));
        SyntheticCamera cam;
        cam.eye = glm::vec3(0.0f, 0.0f, 5.0f - 1.2f * float(i));  // zooms in: warped kernels
        return test::syntheticFrame(i, 40, 30, cam, {board});
    };
    // With the default magnification for the plain 4x4, and with 1.1 (more warped kernels).
    for (const float magnification : {DenoiseOptions{}.unwarpedMagnification, 1.1f}) {
        DenoiseOptions options;
        options.unwarpedMagnification = magnification;
        const PreparedFrame current = prepareFrame(frameAt(0), options.shadow);
        const PreparedFrame predictor = prepareFrame(frameAt(1), options.shadow);
        const PredictedFrame fast = predictFrame(current, predictor, options);
        const detail::PairPredictor pair(current, predictor);
        const CameraUnprojection camera(current.frame.transforms);
        const Frame& pf = predictor.frame;
        int compared = 0, warped = 0;
        double worst = 0.0;
        for (int y = 0; y < current.frame.height; ++y)
            for (int x = 0; x < current.frame.width; ++x) {
                const size_t p = size_t(y) * size_t(current.frame.width) + size_t(x);
                if (fast.status[p] != PredictStatus::Accepted) continue;
                const detail::PixelPoint pt = detail::pixelPoint(current, camera, x, y);
                const glm::dmat4 S(pair.motion.worldToScreen[current.frame.id[p]]);
                const glm::dvec4 s = S * glm::dvec4(pt.X), s1 = S * glm::dvec4(pt.X1),
                                 s2 = S * glm::dvec4(pt.X2);
                const glm::dvec2 pj = glm::dvec2(s) / s.w;
                const glm::dmat2 J(glm::dvec2(s1) / s1.w - pj, glm::dvec2(s2) / s2.w - pj);
                // The same choice as the kernel: the plain 4x4 where J magnifies and turns by at
                // most the options' limits, else J with its singular values clamped to [1, 4].
                const Svd2 dec = svd(glm::mat2(J));
                const double trace = J[0][0] + J[1][1], skew = J[0][1] - J[1][0];
                const double maxSkew = std::sin(glm::radians(double(options.unwarpedTurnDegrees)));
                const bool plain4x4 =
                    dec.sigma.x <= options.unwarpedMagnification && trace > 0 &&
                    glm::determinant(J) > 0 &&
                    std::abs(skew) <= maxSkew * std::sqrt(trace * trace + skew * skew);
                const glm::dvec2 sig = glm::clamp(glm::dvec2(dec.sigma), 1.0, 4.0);
                const glm::dmat2 K = plain4x4 ? glm::dmat2(1.0)
                                              : glm::dmat2(dec.u) * glm::dmat2(sig.x, 0, 0, sig.y) *
                                                    glm::transpose(glm::dmat2(dec.v));
                warped += !plain4x4;
                const glm::dmat2 Kinv = glm::inverse(K);
                double sum = 0, weight = 0;
                for (int cy = 0; cy < pf.height; ++cy)
                    for (int cx = 0; cx < pf.width; ++cx) {
                        const glm::dvec2 uv = Kinv * (glm::dvec2(cx + 0.5, cy + 0.5) - pj);
                        const double wgt = keys(uv.x, -0.75) * keys(uv.y, -0.75);
                        if (std::abs(uv.x) >= 2 || std::abs(uv.y) >= 2 || std::abs(wgt) < 1e-4)
                            continue;
                        sum += wgt * pf.field(Field::Albedo)[size_t(cy) * size_t(pf.width) + cx].x;
                        weight += wgt;
                    }
                worst =
                    std::max(worst, std::abs(sum / weight - fast.fields[int(Field::Albedo)][p].x));
                ++compared;
            }
        INFO("magnification " << magnification << ": " << compared << " predictions compared, "
                              << warped << " warped");
        REQUIRE(compared > 200);
        CHECK(warped > 20);
        CHECK(worst < 2e-4);
    }
}

TEST_CASE("where the resampling error is above the noise the blend keeps the pixel's own value",
          "[denoiser][quality]") {
    // A sine texture under a camera moving by fractions of a pixel: each prediction is a cubic
    // resampling that softens it, in every predictor frame alike, so its error does not average
    // out. At k = 30 (2 to 3 pixels a period) the error is above the noise yet within the
    // per-prediction blend's allowance; at k = 10 (6 to 8 pixels) it is small and the window
    // must still average the noise away. Measured against the noise-free frames.
    const float sigma = 0.01f;
    auto errorRatio = [&](float k) {  // denoised / noisy mean squared error
        const std::vector<Frame> frames = slidingSineFrames(k, sigma, 1),
                                 clean = slidingSineFrames(k, 0.0f, 1);
        const auto out = denoiseAll(frames, DenoiseOptions{});
        double denoised = 0.0, noisy = 0.0;
        for (int y = 4; y < 32; ++y)
            for (int x = 4; x < 44; ++x) {
                const size_t p = size_t(y) * 48 + size_t(x);
                const float truth = clean[4].field(Field::Albedo)[p].x;
                denoised += std::pow(out[4].frame.field(Field::Albedo)[p].x - truth, 2);
                noisy += std::pow(frames[4].field(Field::Albedo)[p].x - truth, 2);
            }
        return denoised / noisy;
    };
    const double fine = errorRatio(30.0f), coarse = errorRatio(10.0f);
    INFO("denoised over noisy squared error: fine " << fine << ", coarse " << coarse);
    CHECK(fine < 1.0);     // 1.055 when the shared bias was not counted
    CHECK(coarse < 0.35);  // 0.30 either way: the noise is still averaged
}
