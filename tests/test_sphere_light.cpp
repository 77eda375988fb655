#include <catch2/catch.hpp>
#include <cmath>

#include "renderer/integrator.h"
#include "renderer/lights.h"
#include "test_helpers.h"

using namespace mcnr;

TEST_CASE("sphere-light irradiance matches pi L (r/d)^2 overhead", "[lights]") {
    // E = pi L sin^2(theta_max) exactly for a sphere centred on the normal; sin(theta_max) = r/d.
    // 100000 samples: the estimator's relative standard error is below 1e-3 here.
    for (auto [r, d] : {std::pair{0.5f, 3.0f}, {0.1f, 10.0f}, {1.0f, 1.5f}}) {
        const WorldSphereLight light{{0.0f, d, 0.0f}, r, glm::vec3(7.0f)};
        const glm::vec3 e = estimateIrradiance(light, glm::vec3(0.0f), {0, 1, 0}, 100000, 11);
        const float expected = float(M_PI) * 7.0f * (r / d) * (r / d);
        INFO("r " << r << " d " << d);
        CHECK(e.x == Approx(expected).epsilon(3e-3));
    }
}

TEST_CASE("tilted receiver: E = pi L (r/d)^2 cos(tilt) while the cap stays above the horizon",
          "[lights]") {
    const WorldSphereLight light{{0.0f, 4.0f, 0.0f}, 0.5f, glm::vec3(2.0f)};
    for (float tilt : {0.3f, 0.8f, 1.2f}) {
        const glm::vec3 n(std::sin(tilt), std::cos(tilt), 0.0f);
        const glm::vec3 e = estimateIrradiance(light, glm::vec3(0.0f), n, 100000, 5);
        CHECK(e.x == Approx(float(M_PI) * 2.0f * (0.5f / 4.0f) * (0.5f / 4.0f) * std::cos(tilt))
                         .epsilon(3e-3));
    }
}

TEST_CASE("light samples lie on the sphere inside the visible cap", "[lights]") {
    const WorldSphereLight light{{1.0f, 2.0f, -3.0f}, 0.7f, glm::vec3(1.0f)};
    const glm::vec3 p(0.2f, -0.5f, 0.4f);
    for (uint32_t i = 0; i < 1000; ++i) {
        Sampler s(1, 0, i, 0);
        const SphereLightCone cone(light, p);
        REQUIRE(cone.valid());
        const LightSample ls = cone.sample(s.get2D());
        const glm::vec3 q = p + ls.direction * ls.distance;
        CHECK(glm::length(q - light.center) == Approx(0.7f).epsilon(1e-4));
        // The point faces p: the sphere normal there points back towards p.
        CHECK(glm::dot(q - light.center, p - q) >= -1e-4f);
    }
    CHECK_FALSE(SphereLightCone(light, light.center).valid());
    // A receiver facing away from the whole cap is culled; one grazing it is not.
    const WorldSphereLight overhead{{0, 4, 0}, 1.0f, glm::vec3(1)};
    const glm::vec3 o(0.0f);
    CHECK(SphereLightCone::belowHorizon(overhead, o, {0, -1, 0}));
    CHECK_FALSE(SphereLightCone::belowHorizon(overhead, o, {1, 0, 0}));
    // theta_max = asin(1/4) = 14.5 degrees: tilting the horizon by 11.3 keeps part of the cap, 16.7
    // does not.
    CHECK_FALSE(SphereLightCone::belowHorizon(overhead, o, glm::normalize(glm::vec3(1, -0.2f, 0))));
    CHECK(SphereLightCone::belowHorizon(overhead, o, glm::normalize(glm::vec3(1, -0.3f, 0))));
}

namespace {
const char* kOverheadLight = R"({
    "settings": {"width": 3, "height": 3, "frames": 1, "spp": 400, "light_samples": 2, "seed": 3},
    "camera": {"position": [0, 10, 0.001], "look_at": [0, 0, 0], "up": [0, 0, -1], "fov": 0.5},
    "objects": [{"name": "floor", "type": "quad", "size": [20, 20]} %s],
    "lights": [{"center": [0, 3, 0], "radius": 0.5, "color": [1, 1, 1], "intensity": 5}]
})";
std::string withBlocker(const char* blocker) {
    char buf[2048];
    std::snprintf(buf, sizeof buf, kOverheadLight, blocker);
    return buf;
}
}  // namespace

TEST_CASE("the rendered shadow field is E over pi and a blocker is recorded", "[lights]") {
    SECTION("unoccluded") {
        Renderer renderer(test::sceneFromJson(withBlocker("")));
        const Frame f = renderer.renderFrame(0);
        const size_t centre = 4;
        // shadow = E / pi = L (r/d)^2, so albedo * shadow is the Lambertian radiance.
        CHECK(f.field(Field::Shadow)[centre].x ==
              Approx(5.0f * (0.5f / 3.0f) * (0.5f / 3.0f)).epsilon(5e-3));
        CHECK(f.occluders[centre].empty());
        CHECK(f.lightMask[centre] == 1u);
    }
    SECTION("a box between the floor and the light") {
        Renderer renderer(test::sceneFromJson(withBlocker(
            R"(, {"name": "lid", "type": "box", "size": [2, 0.1, 2], "transform": {"translation": [0, 1.5, 0]}})")));
        const Frame f = renderer.renderFrame(0);
        // The camera sees the lid, not the floor; the lid's top is lit and unoccluded.
        CHECK(f.id[4] == 2u);
        Scene s = test::sceneFromJson(withBlocker(
            R"(, {"name": "lid", "type": "box", "size": [2, 0.1, 2], "transform": {"translation": [3, 1.5, 0]}})"));
        // Move the lid aside but keep it over the light's path to the floor centre: it sits
        // between x = 2 and 4, so make the light come from there.
        s.lights[0].center = {6.0f, 3.0f, 0.0f};
        Renderer aside(s);
        const Frame g = aside.renderFrame(0);
        CHECK(g.id[4] == 1u);
        CHECK(g.field(Field::Shadow)[4].x == 0.0f);
        CHECK(g.occluders[4].ids[0] == 2u);
        CHECK(g.lightMask[4] == 1u);  // the light is above the horizon, only blocked
    }
}

TEST_CASE("the polynomial cos and sin of 2 pi u match libm", "[lights]") {
    double worst = 0.0;
    for (int i = 0; i <= 100000; ++i) {
        const float u = std::min(float(i) / 100000.0f, 0.99999994f);
        const glm::vec2 cs = cosSinTwoPi(u);
        worst = std::max({worst, std::abs(cs.x - std::cos(2 * M_PI * u)),
                          std::abs(cs.y - std::sin(2 * M_PI * u))});
    }
    CHECK(worst < 1e-6);
}
