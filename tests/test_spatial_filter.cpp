// The spatial stage after the temporal mean (denoise/spatial_filter.h), on synthetic frames.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "denoise/block_mask.h"
#include "denoise/denoiser.h"
#include "denoise/noise_estimate.h"
#include "denoise/predict.h"
#include "denoise/simd.h"
#include "renderer/integrator.h"
#include "synthetic.h"
#include "test_helpers.h"
#include "tests/reference_spatial_filter.h"

using namespace mcnr;
using test::SyntheticCamera;
using test::SyntheticObject;

namespace {

DenoiseOptions withSpatial(int iterations) {
    DenoiseOptions o;
    o.window = 5;
    o.spatial.iterations = iterations;
    o.spotTurnDegrees = 0.0f;  // the highlights stay unpredictable: the stage's case
    return o;
}

// A wall with a highlight, and a disc in front of it with a far brighter one, under an eye
// that moves: the spot field is never averaged over the window, the albedo is (away from the
// disc's edge, which moves against the wall).
std::vector<Frame> highlightFrames(float discSpot, float noise = 0.05f) {
    std::vector<Frame> frames;
    for (int i = 0; i < 5; ++i) {
        SyntheticObject wall, disc;
        wall.albedo = [](glm::vec2 uv) { return glm::vec3(0.5f + 0.1f * uv.x, 0.5f, 0.4f); };
        wall.shadow = glm::vec3(0.8f);
        wall.spot = glm::vec3(0.3f);
        disc.radius = 0.4f;
        disc.model = glm::translate(glm::mat4(1.0f), glm::vec3(0.1f, 0.0f, 0.5f));
        disc.spot = glm::vec3(discSpot);
        SyntheticCamera cam;
        cam.eye = glm::vec3(0.04f * float(i), 0.0f, 5.0f);
        frames.push_back(test::syntheticFrame(i, 48, 36, cam, {wall, disc}, {noise, 11}));
    }
    return frames;
}

DenoisedFrame middleFrame(const std::vector<Frame>& frames, const DenoiseOptions& options) {
    Denoiser d(options);
    std::vector<DenoisedFrame> out;
    for (const Frame& f : frames)
        for (DenoisedFrame& r : d.push(f)) out.push_back(std::move(r));
    for (DenoisedFrame& r : d.finish()) out.push_back(std::move(r));
    REQUIRE(out.size() == frames.size());
    return std::move(out[frames.size() / 2]);
}

double varianceAbout(const Image3& image, const Frame& ids, uint32_t id, float truth) {
    double sum = 0.0;
    int count = 0;
    for (size_t p = 0; p < image.size(); ++p) {
        if (ids.id[p] != id) continue;
        sum += double(image[p].x - truth) * double(image[p].x - truth);
        ++count;
    }
    return sum / count;
}

}  // namespace

TEST_CASE("the spatial stage never mixes ids", "[spatial]") {
    // The disc's highlight is 2 in one run and 50 in the other: if any weight crossed the
    // silhouette, the wall's pixels would differ between the runs.
    const std::vector<Frame> dim = highlightFrames(2.0f), bright = highlightFrames(50.0f);
    const DenoisedFrame a = middleFrame(dim, withSpatial(5)),
                        b = middleFrame(bright, withSpatial(5));
    const Frame& noisy = dim[2];
    int wall = 0;
    for (size_t p = 0; p < noisy.pixelCount(); ++p) {
        if (noisy.id[p] != 1) continue;
        ++wall;
        REQUIRE(a.frame.field(Field::Spot)[p] == b.frame.field(Field::Spot)[p]);
    }
    REQUIRE(wall > 500);
    // And it did filter: the wall's spot noise (sigma 0.05 at 1 spp, never averaged over the
    // window) is down several-fold.
    const double before = varianceAbout(noisy.field(Field::Spot), noisy, 1, 0.3f),
                 after = varianceAbout(a.frame.field(Field::Spot), noisy, 1, 0.3f);
    INFO("wall spot variance " << before << " -> " << after);
    CHECK(after < before / 4.0);
}

TEST_CASE("a field averaged over all n frames is unchanged by the spatial stage", "[spatial]") {
    const std::vector<Frame> frames = highlightFrames(2.0f);
    const DenoisedFrame off = middleFrame(frames, withSpatial(0)),
                        on = middleFrame(frames, withSpatial(5));
    int full = 0, spotChanged = 0;
    for (size_t p = 0; p < frames[2].pixelCount(); ++p) {
        for (int k = 0; k < kFieldCount; ++k) {
            if (on.acceptance[size_t(k)].accepted[p] < 5) continue;
            full += k == int(Field::Albedo);
            REQUIRE(on.frame.fields[size_t(k)][p] == off.frame.fields[size_t(k)][p]);
            REQUIRE(on.effectiveCount[size_t(k)][p] == 5.0f);
        }
        spotChanged += on.frame.field(Field::Spot)[p] != off.frame.field(Field::Spot)[p];
    }
    REQUIRE(full > int(frames[2].pixelCount()) / 2);
    CHECK(spotChanged > int(frames[2].pixelCount()) / 2);
    CHECK(off.effectiveCount[int(Field::Spot)].empty());  // the stage is off
}

TEST_CASE("the spatial stage's effective count does not overstate the variance it removed",
          "[spatial]") {
    const std::vector<Frame> frames = highlightFrames(2.0f);
    const DenoisedFrame d = middleFrame(frames, withSpatial(5));
    const Frame& noisy = frames[2];
    // The predicted variance ratio over the wall: the harmonic mean of the effective counts.
    double inverse = 0.0;
    int wall = 0;
    for (size_t p = 0; p < noisy.pixelCount(); ++p)
        if (noisy.id[p] == 1) {
            inverse += 1.0 / d.effectiveCount[int(Field::Spot)][p];
            ++wall;
        }
    const double predicted = wall / inverse;
    const double measured = varianceAbout(noisy.field(Field::Spot), noisy, 1, 0.3f) /
                            varianceAbout(d.frame.field(Field::Spot), noisy, 1, 0.3f);
    INFO("predicted variance ratio " << predicted << ", measured " << measured);
    CHECK(predicted > 4.0);
    // Supersampling trusts it: it may understate the gain (the bias estimate is noisy), it must
    // not overstate it much.
    CHECK(predicted < 1.5 * measured);
}

TEST_CASE("a field given fewer passes is filtered no further than they reach", "[spatial]") {
    // A change to the spot's temporal mean 6 pixels from a wall pixel: one pass (the default
    // for the spot) reaches 2 pixels, and the blend's bias estimate 2 more, so the pixel keeps
    // its value; three passes reach 14 and change it.
    const std::vector<Frame> frames = highlightFrames(2.0f);
    const DenoisedFrame temporal = middleFrame(frames, withSpatial(0));
    const Frame& noisy = frames[2];
    const int w = noisy.width, x = 6, y = noisy.height / 2;
    const size_t p = size_t(y) * size_t(w) + size_t(x), far = p + 6;
    for (int i = 0; i <= 8; ++i) REQUIRE(noisy.id[p + size_t(i)] == 1);  // all on the wall
    REQUIRE(temporal.acceptance[int(Field::Spot)].accepted[p] < 5);
    auto spotAt = [&](bool changed, bool allPasses) {
        DenoisedFrame d = temporal;
        if (changed) d.frame.field(Field::Spot)[far] += glm::vec3(0.2f);
        SpatialFilterOptions s;
        if (allPasses) s.fieldIterations.fill(-1);
        REQUIRE(s.passesOf(Field::Spot) == (allPasses ? 3 : 1));
        filterSpatially(noisy, d, 5, s);
        return d.frame.field(Field::Spot)[p];
    };
    CHECK(spotAt(true, false) == spotAt(false, false));
    CHECK(spotAt(true, true) != spotAt(false, true));
}

TEST_CASE("NaN and infinity in the spatial stage's input stay where they are", "[spatial]") {
    std::vector<Frame> frames = highlightFrames(2.0f);
    const size_t hole = 10 * 48 + 7, inf = 20 * 48 + 30;
    frames[2].field(Field::Spot)[hole] = glm::vec3(std::nanf(""));
    frames[2].field(Field::Spot)[inf] = glm::vec3(std::numeric_limits<float>::infinity());
    const DenoisedFrame d = middleFrame(frames, withSpatial(5));
    for (size_t p = 0; p < frames[2].pixelCount(); ++p) {
        if (p == hole || p == inf) continue;
        INFO("pixel " << p);
        for (const Image3& field : d.frame.fields) REQUIRE(std::isfinite(field[p].x));
        REQUIRE(std::isfinite(d.frame.beauty[p].x));
        REQUIRE(std::isfinite(d.effectiveCount[int(Field::Spot)][p]));
    }
    CHECK(std::isnan(d.frame.field(Field::Spot)[hole].x));
    CHECK(std::isinf(d.frame.field(Field::Spot)[inf].x));
}

TEST_CASE("bad spatial stage options are refused", "[spatial]") {
    DenoiseOptions o;
    o.spatial.iterations = -1;
    CHECK_THROWS_AS(o.validate(), std::invalid_argument);
    o.spatial.iterations = 3;
    o.spatial.fieldIterations[int(Field::Spot)] = 9;
    CHECK_THROWS_AS(o.validate(), std::invalid_argument);
    o.spatial.fieldIterations[int(Field::Spot)] = 1;
    o.spatial.sigmaValue = 0.0f;
    CHECK_THROWS_AS(o.validate(), std::invalid_argument);
    o.spatial.sigmaValue = std::nanf("");
    CHECK_THROWS_AS(o.validate(), std::invalid_argument);
}

namespace {
// A frame of one object whose albedo alternates between two colours pixel by pixel (texture,
// no noise at all) and whose renderer-kept variance alternates between 0 and 2e-4: a pixel's
// own variance from a few samples is as noisy as that.
Frame texturedFrameWithVariance(int w, int h) {
    Frame f(0, w, h);
    for (uint32_t& id : f.id) id = 1;
    for (float& z : f.z) z = 1.0f;
    for (auto& n : f.normal) n = glm::vec3(0, 0, 1);
    f.fieldVariance[int(Field::Albedo)].assign(f.pixelCount(), 0.0f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const size_t p = size_t(y) * size_t(w) + size_t(x);
            const bool odd = (x + y) % 2;
            f.field(Field::Albedo)[p] =
                odd ? glm::vec3(0.8f, 0.5f, 0.3f) : glm::vec3(0.2f, 0.1f, 0.05f);
            f.fieldVariance[int(Field::Albedo)][p] = odd ? 2e-4f : 0.0f;
        }
    return f;
}
}  // namespace

TEST_CASE("the noise estimate takes the renderer's variances where it kept them, not the texture",
          "[noise]") {
    const Frame f = texturedFrameWithVariance(12, 10);
    const glm::vec3 local = localVariance(f, f.field(Field::Albedo), 5, 5, 2);
    const glm::vec3 noise = pixelNoise(f, int(Field::Albedo), 5, 5, 2);
    // The checkerboard's variance is what the neighbourhood sees; the renderer saw 1e-4 on
    // average (13 of the 25 neighbours at 2e-4), shared among R, G, B as the texture's.
    CHECK(local.x + local.y + local.z > 0.1f);
    CHECK(noise.x + noise.y + noise.z == Approx(2e-4 * 12.0 / 25.0).epsilon(1e-3));
    CHECK(noise.x > noise.z);
    // Without them, the neighbourhood's.
    Frame bare = f;
    for (auto& v : bare.fieldVariance) v.clear();
    CHECK(pixelNoise(bare, int(Field::Albedo), 5, 5, 2) == local);
    // The temporal blend's noise is the same-id 3x3 mean of the renderer's variances: one
    // pixel's own (0 or 2e-4 here) would make it refuse good predictions or take bad ones.
    const PreparedFrame held = prepareFrame(f, ShadowFilterOptions{});
    const float v = held.variance[int(Field::Albedo)][5 * 12 + 5];
    CHECK(v == Approx(2e-4 * 4.0 / 9.0).epsilon(1e-3));
}

namespace {
// Frames 0-4 of a small scene as rendered, and the temporal means of frames 0-2 (n = 5, the
// spatial stage off), for the spatial stage to be tried on.
std::pair<std::vector<Frame>, std::vector<DenoisedFrame>> temporalMeans(const char* name, int width,
                                                                        int height, int spp) {
    Scene scene = test::smallPaperScene(name, width, height);
    scene.settings.samplesPerPixel = spp;
    Renderer renderer(scene);
    DenoiseOptions o;
    o.window = 5;
    o.spatial.iterations = 0;
    Denoiser d(o);
    std::vector<Frame> noisy;
    std::vector<DenoisedFrame> temporal;
    for (int f = 0; f < 5; ++f) {
        noisy.push_back(renderer.renderFrame(f));
        for (DenoisedFrame& r : d.push(noisy.back())) temporal.push_back(std::move(r));
    }
    REQUIRE(temporal.size() == 3);
    return {std::move(noisy), std::move(temporal)};
}
}  // namespace

TEST_CASE("the vectorised spatial stage follows the plain one", "[spatial]") {
    // paper-wood and the orbiting mirror at 1 and 4 spp, small: textures, silhouettes, mixed
    // pixels, highlights. The temporal mean first (stage off), then both spatial stages on
    // copies of it. They differ by rounding only: FMA and the order of the sums.
    for (const char* name : {"paper-wood.json", "shot-orbit-mirror.json"})
        for (int spp : {1, 4}) {
            const auto [noisy, temporal] = temporalMeans(name, 70, 45, spp);
            for (int iterations : {1, 3, -3}) {  // -3: every field three passes
                SpatialFilterOptions s;
                s.iterations = std::abs(iterations);
                if (iterations < 0) s.fieldIterations.fill(-1);
                DenoisedFrame plain = temporal[2];
                const Frame& frame = noisy[2];
                reference::filterSpatially(frame, plain, 5, s);
                for (const Isa isa : test::processorIsas()) {
                    const test::IsaForced build(isa);
                    INFO("kernel build " << test::isaName(isa));
                    DenoisedFrame fast = temporal[2];
                    filterSpatially(frame, fast, 5, s);
                    int changed = 0;
                    for (int k = 0; k < kFieldCount; ++k)
                        for (size_t p = 0; p < frame.pixelCount(); ++p) {
                            const glm::vec3 a = fast.frame.fields[k][p],
                                            b = plain.frame.fields[k][p];
                            changed += a != temporal[2].frame.fields[k][p];
                            for (int c = 0; c < 3; ++c)
                                REQUIRE(std::abs(a[c] - b[c]) <= 1e-4f * (std::abs(b[c]) + 1e-2f));
                            const float ea = fast.effectiveCount[k][p],
                                        eb = plain.effectiveCount[k][p];
                            REQUIRE(std::abs(ea - eb) <= 1e-3f * eb);
                        }
                    CHECK(changed > 100);  // the stage did filter
                }
            }
        }
}

TEST_CASE("the spatial stage where few pixels are left to filter follows the plain one",
          "[spatial]") {
    // The stage makes its planes and noise estimates only around the pixels to filter: a few
    // patches of them, at the corners, the edges and inside, in a frame whose other pixels were
    // averaged over all n frames. The filtered pixels must read the same taps as the plain
    // stage does, whole and in bands of rows.
    const auto [noisy, temporal] = temporalMeans("paper-wood.json", 70, 45, 4);
    DenoisedFrame sparse = temporal[2];
    const Frame& frame = noisy[2];
    auto inPatch = [](int x, int y) {
        for (const glm::ivec2 c : {glm::ivec2(0, 0), glm::ivec2(69, 44), glm::ivec2(35, 22),
                                   glm::ivec2(17, 44), glm::ivec2(69, 10)})
            if (std::abs(x - c.x) <= 1 && std::abs(y - c.y) <= 1) return true;
        return false;
    };
    for (int k = 0; k < kFieldCount; ++k)
        for (int y = 0; y < frame.height; ++y)
            for (int x = 0; x < frame.width; ++x) {
                uint8_t& a = sparse.acceptance[size_t(k)].accepted[size_t(y * frame.width + x)];
                a = inPatch(x, y) ? 2 : 5;
            }
    for (int iterations : {1, 3, -3, 2}) {  // 2: the window's blend
        SpatialFilterOptions s;
        s.iterations = std::abs(iterations);
        if (iterations < 0) s.fieldIterations.fill(-1);
        if (iterations == 2) s.blend = SpatialBlend::Window;
        INFO("iterations " << iterations);
        DenoisedFrame plain = sparse;
        reference::filterSpatially(frame, plain, 5, s);
        DenoisedFrame whole = sparse;
        filterSpatially(frame, whole, 5, s, 1 << 20);
        int changed = 0;
        for (int k = 0; k < kFieldCount; ++k)
            for (size_t p = 0; p < frame.pixelCount(); ++p) {
                const glm::vec3 a = whole.frame.fields[k][p], b = plain.frame.fields[k][p];
                changed += a != sparse.frame.fields[k][p];
                if (!inPatch(int(p) % frame.width, int(p) / frame.width))
                    REQUIRE(a == sparse.frame.fields[k][p]);
                for (int c = 0; c < 3; ++c)
                    REQUIRE(std::abs(a[c] - b[c]) <= 1e-4f * (std::abs(b[c]) + 1e-2f));
                REQUIRE(std::abs(whole.effectiveCount[k][p] - plain.effectiveCount[k][p]) <=
                        1e-3f * plain.effectiveCount[k][p]);
            }
        CHECK(changed > 40);  // the patches were filtered
        DenoisedFrame banded = sparse;
        filterSpatially(frame, banded, 5, s, spatialReachRows(s));
        for (int k = 0; k < kFieldCount; ++k) {
            CHECK(banded.frame.fields[k] == whole.frame.fields[k]);
            CHECK(banded.effectiveCount[k] == whole.effectiveCount[k]);
        }
    }
}

TEST_CASE("the noise estimates asked for in blocks are the whole frame's there, and zero elsewhere",
          "[noise]") {
    Scene scene = test::smallPaperScene("paper-wood.json", 53, 23);
    scene.settings.samplesPerPixel = 4;
    const Frame f = Renderer(scene).renderFrame(3);
    for (const glm::ivec2 rows : {glm::ivec2(0, 23), glm::ivec2(6, 15)}) {
        const std::array<Image3, kFieldCount> all = pixelNoises(f, 2, rows.x, rows.y);
        const int lanes = simd::kLanes;
        std::array<BlockMask, kFieldCount> need;
        for (int k = 0; k < kFieldCount; ++k) {
            // Masks reaching past the band's rows and the frame's columns, which are ignored.
            need[size_t(k)] = BlockMask(lanes, -3, rows.y - rows.x + 3, -lanes, f.width + lanes);
            for (int y = -3; y < rows.y - rows.x + 3; ++y)
                for (int b = -1; b * lanes < f.width + lanes; ++b)
                    if ((y + 2 * b + k) % 3 == 0) need[size_t(k)].set(y, b);
        }
        const std::array<Image3, kFieldCount> asked = pixelNoises(f, 2, rows.x, rows.y, need);
        int on = 0;
        for (int k = 0; k < kFieldCount; ++k)
            for (int y = 0; y < rows.y - rows.x; ++y)
                for (int x = 0; x < f.width; ++x) {
                    const size_t p = size_t(y * f.width + x);
                    const bool wanted = need[size_t(k)].at(y, x / lanes);
                    on += wanted && all[k][p] != glm::vec3(0.0f);
                    REQUIRE(asked[k][p] == (wanted ? all[k][p] : glm::vec3(0.0f)));
                }
        CHECK(on > 100);
        need[int(Field::Spot)] = BlockMask(lanes, 0, rows.y - rows.x, 0, f.width);  // none on
        CHECK(pixelNoises(f, 2, rows.x, rows.y, need)[int(Field::Spot)].empty());
    }
    CHECK_THROWS_AS(pixelNoises(f, 2, 0, 5, std::span<const BlockMask>()), std::invalid_argument);
}

TEST_CASE("the noise estimates of a whole frame are pixelNoise's", "[noise]") {
    // A rendered frame at 1 and 4 spp (with and without the renderer's variances): textures,
    // silhouettes, ids with fewer than four pixels in a neighbourhood, the image border.
    for (int spp : {1, 4}) {
        Scene scene = test::smallPaperScene("paper-wood.json", 37, 23);
        scene.settings.samplesPerPixel = spp;
        const Frame f = Renderer(scene).renderFrame(3);
        for (int radius : {1, 2, 3})
            for (const Isa isa : test::processorIsas()) {
                const test::IsaForced build(isa);
                INFO("kernel build " << test::isaName(isa) << ", radius " << radius);
                const std::array<Image3, kFieldCount> all = pixelNoises(f, radius);
                for (int k = 0; k < kFieldCount; ++k)
                    for (int y = 0; y < f.height; ++y)
                        for (int x = 0; x < f.width; ++x) {
                            // To within rounding: FMA, and the renderer's variances summed in
                            // float.
                            const glm::vec3 fast = all[k][size_t(y * f.width + x)],
                                            plain = pixelNoise(f, k, x, y, radius);
                            const float scale = plain.x + plain.y + plain.z;
                            for (int c = 0; c < 3; ++c)
                                REQUIRE(std::abs(fast[c] - plain[c]) <= 1e-5f * scale + 1e-12f);
                        }
            }
    }
}

TEST_CASE("the noise estimates of a band of rows are the whole frame's, bit for bit", "[noise]") {
    // Bands at the top and bottom edges, inside, of one row and of every row, at 1 and 4 spp:
    // the rows a band's neighbourhoods reach come from the frame, not the padding.
    for (int spp : {1, 4}) {
        Scene scene = test::smallPaperScene("paper-wood.json", 37, 23);
        scene.settings.samplesPerPixel = spp;
        const Frame f = Renderer(scene).renderFrame(3);
        for (int radius : {1, 3}) {
            const std::array<Image3, kFieldCount> all = pixelNoises(f, radius);
            for (const glm::ivec2 rows : {glm::ivec2(0, 23), glm::ivec2(0, 5), glm::ivec2(7, 8),
                                          glm::ivec2(9, 20), glm::ivec2(18, 23)}) {
                INFO("radius " << radius << ", rows " << rows.x << " to " << rows.y);
                const std::array<Image3, kFieldCount> band = pixelNoises(f, radius, rows.x, rows.y);
                const size_t from = size_t(rows.x * f.width),
                             count = size_t((rows.y - rows.x) * f.width);
                for (int k = 0; k < kFieldCount; ++k) {
                    REQUIRE(band[k].size() == count);
                    CHECK(std::equal(band[k].begin(), band[k].end(),
                                     all[k].begin() + ptrdiff_t(from)));
                }
            }
        }
        CHECK_THROWS_AS(pixelNoises(f, 1, 5, 24), std::invalid_argument);
        CHECK_THROWS_AS(pixelNoises(f, 1, 6, 5), std::invalid_argument);
        CHECK(pixelNoises(f, 1, 4, 4)[0].empty());
    }
}

TEST_CASE("the noise estimate is zero exactly where a field's neighbourhood is zero", "[noise]") {
    // One non-zero pixel (and one renderer's variance) in zero fields: the estimate skips the
    // sums of a block whose neighbourhood is zero, and must not skip one that reaches it.
    for (int radius : {1, 2, 5, 8})
        for (const glm::ivec2 at : {glm::ivec2(0, 0), glm::ivec2(16, 7), glm::ivec2(38, 19)}) {
            Frame f(0, 39, 20);
            std::fill(f.id.begin(), f.id.end(), 1u);
            f.field(Field::Emission)[size_t(at.y * f.width + at.x)] = glm::vec3(1.0f, 0.5f, 0.0f);
            f.fieldVariance[int(Field::Spot)].assign(f.pixelCount(), 0.0f);
            f.fieldVariance[int(Field::Spot)][size_t(at.y * f.width + at.x)] = 0.25f;
            const std::array<Image3, kFieldCount> all = pixelNoises(f, radius);
            for (int y = 0; y < f.height; ++y)
                for (int x = 0; x < f.width; ++x) {
                    INFO("radius " << radius << ", pixel " << x << ", " << y);
                    const bool near = std::abs(x - at.x) <= radius && std::abs(y - at.y) <= radius;
                    for (Field k : {Field::Emission, Field::Spot}) {
                        const glm::vec3 fast = all[int(k)][size_t(y * f.width + x)],
                                        plain = pixelNoise(f, int(k), x, y, radius);
                        CHECK((fast != glm::vec3(0.0f)) == near);
                        for (int c = 0; c < 3; ++c) CHECK(std::abs(fast[c] - plain[c]) <= 1e-6f);
                    }
                    CHECK(all[int(Field::Albedo)][size_t(y * f.width + x)] == glm::vec3(0.0f));
                }
        }
}

TEST_CASE("the spatial stage in bands of rows gives the pixels of the whole frame at once",
          "[spatial][memory]") {
    for (int spp : {1, 4}) {  // 4: with the renderer's variances
        const auto [noisy, temporal] = temporalMeans("paper-wood.json", 40, 120, spp);
        for (int iterations : {1, 3, -2}) {  // -2: every field two passes
            SpatialFilterOptions s;
            s.iterations = std::abs(iterations);
            if (iterations < 0) s.fieldIterations.fill(-1);
            const int reach = spatialReachRows(s);
            DenoisedFrame whole = temporal[2];
            filterSpatially(noisy[2], whole, 5, s, 1 << 20);
            int changed = 0;
            for (int k = 0; k < kFieldCount; ++k)
                for (size_t p = 0; p < noisy[2].pixelCount(); ++p)
                    changed += whole.frame.fields[k][p] != temporal[2].frame.fields[k][p];
            CHECK(changed > 100);  // the stage did filter
            // Bands as small as allowed, and bands whose last one is short.
            for (int rows : {reach, reach + 7, 1}) {
                INFO("spp " << spp << ", iterations " << iterations << ", bands of " << rows);
                REQUIRE(noisy[2].height > std::max(rows, reach) + 2 * reach);  // it does band
                DenoisedFrame banded = temporal[2];
                filterSpatially(noisy[2], banded, 5, s, rows);
                for (int k = 0; k < kFieldCount; ++k) {
                    CHECK(banded.frame.fields[k] == whole.frame.fields[k]);
                    CHECK(banded.effectiveCount[k] == whole.effectiveCount[k]);
                }
            }
        }
    }
}
