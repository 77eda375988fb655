#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

#include "renderer/integrator.h"
#include "test_helpers.h"
#include "tools/frame_io.h"
#include "tools/metrics.h"
#include "tools/render_options.h"

using namespace mcnr;

namespace {
// A floor under one sphere light, half of it in the penumbra of a thin blocker.
Scene penumbraScene() {
    Scene s = test::sceneFromJson(R"({
        "settings": {"width": 32, "height": 24, "frames": 1, "light_samples": 1, "seed": 4},
        "camera": {"position": [0, 6, 0.01], "look_at": [0, 0, 0], "up": [0, 0, -1], "fov": 40},
        "objects": [{"name": "floor", "type": "quad", "size": [20, 20]},
                    {"name": "blade", "type": "box", "size": [0.1, 0.1, 10], "transform": {"translation": [0, 1.0, 0]}}],
        "lights": [{"center": [0, 4, 0], "radius": 1.0, "intensity": 3}]
    })");
    s.settings.adaptive = AdaptiveSampling{0.02f, 8, 512};
    return s;
}
}  // namespace

TEST_CASE("a reference takes more samples where the variance is higher", "[reference]") {
    Renderer renderer(penumbraScene());
    const Frame f = renderer.renderFrame(0);
    REQUIRE(f.sampleCount.size() == f.pixelCount());
    // The blade's penumbra runs along the middle columns; the outer columns are fully lit.
    double penumbra = 0.0, lit = 0.0;
    int nPenumbra = 0, nLit = 0;
    for (int y = 0; y < f.height; ++y)
        for (int x = 0; x < f.width; ++x) {
            const size_t p = size_t(y) * f.width + x;
            CHECK(f.sampleCount[p] >= 8u);
            CHECK(f.sampleCount[p] <= 512u);
            if (f.id[p] != 1) continue;  // the floor only
            if (!f.occluders[p].empty()) {
                penumbra += f.sampleCount[p];
                ++nPenumbra;
            } else {
                lit += f.sampleCount[p];
                ++nLit;
            }
        }
    REQUIRE(nPenumbra > 20);
    REQUIRE(nLit > 20);
    INFO("mean spp in the penumbra " << penumbra / nPenumbra << ", fully lit " << lit / nLit);
    CHECK(penumbra / nPenumbra > 2.0 * lit / nLit);
}

TEST_CASE("a reference is deterministic and its spp channel round-trips", "[reference]") {
    Renderer a(penumbraScene()), b(penumbraScene());
    const Frame fa = a.renderFrame(0), fb = b.renderFrame(0);
    CHECK(fa.sampleCount == fb.sampleCount);
    CHECK(fa.field(Field::Shadow) == fb.field(Field::Shadow));
    const auto dir = std::filesystem::temp_directory_path() / "mcnr_test_reference";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    writeFrameExr((dir / "r.exr").string(), fa);
    CHECK(readFrameExr((dir / "r.exr").string()).sampleCount == fa.sampleCount);
}

TEST_CASE("frame lists for references", "[reference]") {
    CHECK(parseFrameList("27,3,15", 30, "s.json") == std::vector<int>{3, 15, 27});
    CHECK(parseFrameList("0-2,2,5", 30, "s.json") == std::vector<int>{0, 1, 2, 5});
    CHECK_THROWS_WITH(parseFrameList("3,30", 30, "s.json"), Catch::Contains("within 0-29"));
    CHECK_THROWS_AS(parseFrameList("3,,4", 30, "s.json"), InputError);
    CHECK_THROWS_AS(parseFrameList("a", 30, "s.json"), InputError);
}

TEST_CASE("a reference's variance channel predicts how far two references differ", "[reference]") {
    // Two references of one frame with different seeds differ by their two noises: the
    // expected sum of (R1 - R2)^2 is the sum of both variances of the mean. Adaptive stopping
    // makes the estimate a little low (a pixel stops when its estimate happens to be small).
    Scene scene = penumbraScene();
    scene.settings.adaptive = AdaptiveSampling{0.05f, 16, 256};
    Scene other = scene;
    other.settings.seed += 1000;
    const Frame a = Renderer(scene).renderFrame(0), b = Renderer(other).renderFrame(0);
    REQUIRE(a.beautyVariance.size() == a.pixelCount());
    double squared = 0.0, predicted = 0.0;
    for (size_t p = 0; p < a.pixelCount(); ++p)
        for (int c = 0; c < 3; ++c) {
            const double d = double(a.beauty[p][c]) - b.beauty[p][c];
            squared += d * d;
            predicted += double(a.beautyVariance[p][c]) + b.beautyVariance[p][c];
            CHECK(a.beautyVariance[p][c] >= 0.0f);
        }
    INFO("sum of squared differences " << squared << ", of the variances " << predicted);
    REQUIRE(predicted > 0.0);
    CHECK(squared / predicted > 0.8);
    CHECK(squared / predicted < 1.6);

    // The channel round-trips, and the corrected SNR of one reference against the other is
    // higher than the plain one (the other's noise is taken out).
    const auto dir = std::filesystem::temp_directory_path() / "mcnr_test_reference_variance";
    std::filesystem::create_directories(dir);
    const std::string path = (dir / "frame_0000.exr").string();
    writeFrameExr(path, b);
    const Frame back = readFrameExr(path);
    CHECK(back.beautyVariance == b.beautyVariance);
    const ErrorSums e = errorSums(a.beauty, back.beauty, nullptr, &back.beautyVariance);
    CHECK(e.snrDbCorrected() > e.snrDb());
    CHECK(std::isnan(errorSums(a.beauty, back.beauty).snrDbCorrected()));
    std::filesystem::remove_all(dir);
}
