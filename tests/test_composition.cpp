#include <catch2/catch.hpp>

#include "renderer/integrator.h"
#include "test_helpers.h"

using namespace mcnr;

TEST_CASE("beauty = albedo * (ambient + shadow) + emission + reflection + spot at one sample",
          "[fields]") {
    for (const char* name : {"paper-wood.json", "paper-gray.json"}) {
        Scene scene = test::smallPaperScene(name, 80, 61);
        scene.settings.samplesPerPixel = 1;
        const glm::vec3 ambient = scene.settings.ambient;
        Renderer renderer(scene);
        const Frame f = renderer.renderFrame(12);
        int nonzero[kFieldCount] = {};
        for (size_t i = 0; i < f.pixelCount(); ++i) {
            const glm::vec3 composed =
                f.field(Field::Albedo)[i] * (ambient + f.field(Field::Shadow)[i]) +
                f.field(Field::Emission)[i] + f.field(Field::Reflection)[i] +
                f.field(Field::Spot)[i];
            for (int c = 0; c < 3; ++c) {
                INFO(name << " pixel " << i << " channel " << c);
                REQUIRE(f.beauty[i][c] == Approx(composed[c]).epsilon(1e-5).margin(1e-6));
            }
            for (int k = 0; k < kFieldCount; ++k) nonzero[k] += f.fields[k][i] != glm::vec3(0.0f);
        }
        // The identity must not hold trivially: every field is present somewhere.
        for (int k = 0; k < kFieldCount; ++k) {
            INFO(kFieldNames[k]);
            CHECK(nonzero[k] > 20);
        }
    }
}

TEST_CASE("with several samples each field is the mean of its own samples", "[fields]") {
    Scene scene = test::smallPaperScene("paper-gray.json", 40, 30);
    scene.settings.samplesPerPixel = 4;
    Renderer renderer(scene);
    const Frame f = renderer.renderFrame(3);
    // Emission is the background radiance on background samples, 0 on objects: the mean of
    // four samples is a multiple of background / 4.
    const glm::vec3 bg = scene.settings.background;
    for (size_t i = 0; i < f.pixelCount(); ++i) {
        const float quarters = f.field(Field::Emission)[i].z / bg.z * 4.0f;
        CHECK(quarters == Approx(std::round(quarters)).margin(1e-4));
    }
}
