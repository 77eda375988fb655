#include <bit>
#include <catch2/catch.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <random>

#include "renderer/integrator.h"
#include "renderer/wood.h"
#include "renderer/wood_noise.h"
#include "test_helpers.h"

using namespace mcnr;

namespace {
Material woodMaterial() {
    Material m;
    m.hasWood = true;
    m.wood.axis = glm::normalize(glm::vec3(1, 0.2f, 0));
    m.wood.center = {0.0f, -1.0f, 0.3f};
    return m;
}
}  // namespace

TEST_CASE("wood at a surface point is unchanged when the object and the point move together",
          "[wood]") {
    const Material m = woodMaterial();
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(-2.0f, 2.0f);
    for (int i = 0; i < 500; ++i) {
        const glm::vec3 p(u(rng), u(rng), u(rng));
        RigidTransform motion;
        motion.translation = {u(rng) * 3, u(rng) * 3, u(rng) * 3};
        motion.rotation =
            glm::angleAxis(u(rng), glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + 0.01f));
        motion.scale = 1.0f + 0.2f * u(rng);
        const glm::mat4 model = motion.matrix();
        const glm::vec3 moved(model * glm::vec4(p, 1.0f));
        const glm::vec3 atRest = reflectanceAt(m, glm::mat4(1.0f), p);
        const glm::vec3 carried = reflectanceAt(m, glm::inverse(model), moved);
        CHECK(glm::length(atRest - carried) < 2e-3f);
    }
}

TEST_CASE("wood is not constant: rings and grain vary across the surface", "[wood]") {
    const Material m = woodMaterial();
    float lo = 1e9f, hi = -1e9f;
    for (int i = 0; i < 400; ++i) {
        const float v = reflectanceAt(m, glm::mat4(1.0f), {0.0f, 0.0f, i * 0.01f}).r;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    CHECK(hi - lo > 0.2f);
    CHECK(perlinNoise({1.0f, 2.0f, 3.0f}) == 0.0f);  // gradient noise vanishes at lattice points
}

TEST_CASE("a rendered wood floor moved together with the camera renders the same albedo",
          "[wood]") {
    // Two scenes: the floor and camera at rest, and both moved by the same rigid motion.
    // Same frame, same seed, so the same jitter: the albedo must agree to float rounding.
    const char* text = R"({
        "settings": {"width": 48, "height": 36, "frames": 1},
        "camera": {"position": [0, 3, 4], "look_at": [0, 0, 0], "fov": 50, "animation": [{"time": 0 %s}]},
        "objects": [{"type": "quad", "size": [30, 30],
                     "material": {"wood": {"ring_frequency": 6, "axis": [1, 0, 0], "center": [0, -0.5, 0]}},
                     "animation": [{"time": 0 %s}]}]
    })";
    auto make = [&](const char* motion) {
        char buf[2048];
        std::snprintf(buf, sizeof buf, text, motion, motion);
        return test::sceneFromJson(buf);
    };
    Renderer rest(make("")),
        moved(make(R"(, "translation": [1.5, 0.2, -0.7], "axis_angle": [0, 1, 0, 35])"));
    const Frame a = rest.renderFrame(0), b = moved.renderFrame(0);
    float varied = 0.0f;
    for (size_t i = 0; i < a.pixelCount(); ++i) {
        CHECK(glm::length(a.field(Field::Albedo)[i] - b.field(Field::Albedo)[i]) < 2e-3f);
        CHECK(a.z[i] == Approx(b.z[i]).epsilon(1e-4));
        varied =
            std::max(varied, std::abs(a.field(Field::Albedo)[i].r - a.field(Field::Albedo)[0].r));
    }
    CHECK(varied > 0.1f);  // the rings are in the picture
}

TEST_CASE("the AVX-512 VBMI noise lanes give perlinNoise's bits", "[wood]") {
    if (!hasVbmi()) {
        WARN("no AVX-512 VBMI here: nothing to compare");
        return;
    }
    std::mt19937 rng(3);
    // Lattice cells on both sides of zero, past the permutation's 256-cell period, and the
    // wood's grain scale.
    std::uniform_real_distribution<float> u(-700.0f, 700.0f);
    int differing = 0;
    for (int round = 0; round < 20000; ++round) {
        float x[8], y[8], z[8], noise[8];
        const float scale = round % 2 ? 1.0f : 0.01f;
        for (int i = 0; i < 8; ++i) {
            x[i] = u(rng) * scale;
            y[i] = u(rng) * scale;
            z[i] = round % 3 ? u(rng) * scale : float(int(u(rng)));  // some on lattice planes
        }
        noiseAtPointsVbmi(x, y, z, noise);
        for (int i = 0; i < 8; ++i)
            differing += std::bit_cast<uint32_t>(noise[i]) !=
                         std::bit_cast<uint32_t>(perlinNoise({x[i], y[i], z[i]}));
    }
    CHECK(differing == 0);
}

TEST_CASE("the wood's colours at many points together are woodColor's bits at each", "[wood]") {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-3.0f, 3.0f);
    Material m = woodMaterial();
    int differing = 0;
    for (int round = 0; round < 300; ++round) {
        // Counts that fill the lane groups and leave a remainder, and textures that vary.
        m.wood.ringFrequency = 1.0f + float(round % 7);
        m.wood.grain = 0.05f * float(round % 5);
        std::vector<glm::vec3> points(size_t(1 + round % 19));
        for (glm::vec3& p : points) p = {u(rng), u(rng), u(rng)};
        std::vector<glm::vec3> colors(points.size());
        woodColors(m.wood, points, colors);
        for (size_t i = 0; i < points.size(); ++i) {
            const glm::vec3 one = woodColor(m.wood, points[i]);
            for (int c = 0; c < 3; ++c)
                differing +=
                    std::bit_cast<uint32_t>(colors[i][c]) != std::bit_cast<uint32_t>(one[c]);
        }
    }
    CHECK(differing == 0);
}
