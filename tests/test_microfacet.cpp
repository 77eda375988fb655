#include <catch2/catch.hpp>
#include <cmath>

#include "renderer/microfacet.h"

using namespace mcnr;

TEST_CASE("Fresnel reflectance at normal and grazing incidence", "[microfacet]") {
    for (float n : {1.33f, 1.5f, 2.4f}) {
        const float r0 = (n - 1) * (n - 1) / ((n + 1) * (n + 1));
        CHECK(fresnelDielectric(1.0f, n) == Approx(r0).epsilon(1e-5));
        CHECK(fresnelDielectric(0.0f, n) == Approx(1.0f));
        // Monotone towards grazing.
        CHECK(fresnelDielectric(0.3f, n) > fresnelDielectric(0.8f, n));
        // Schlick's form (what the renderer evaluates) agrees at both ends and in between.
        CHECK(fresnelSchlick(1.0f, n) == Approx(r0).epsilon(1e-5));
        CHECK(fresnelSchlick(0.0f, n) == Approx(1.0f));
        for (float c = 0.3f; c <= 1.0f; c += 0.1f)
            CHECK(fresnelSchlick(c, n) == Approx(fresnelDielectric(c, n)).margin(0.03));
    }
}

TEST_CASE("Cook-Torrance equals D G F over 4 (N.L) (N.V) written out", "[microfacet]") {
    const glm::vec3 n(0, 0, 1), l = glm::normalize(glm::vec3(0.3f, 0.1f, 0.9f)),
                                v = glm::normalize(glm::vec3(-0.5f, 0.2f, 0.7f));
    const float roughness = 0.4f, ior = 1.6f, a2 = std::pow(roughness, 4.0f);
    const glm::vec3 h = glm::normalize(l + v);
    auto lambda = [&](float c) {
        return 0.5f * (std::sqrt(1.0f + a2 * (1.0f - c * c) / (c * c)) - 1.0f);
    };
    const float D = ggxDistribution(glm::dot(n, h), roughness);
    const float G = 1.0f / (1.0f + lambda(glm::dot(n, l)) + lambda(glm::dot(n, v)));
    const float F = fresnelSchlick(glm::dot(v, h), ior);
    CHECK(cookTorrance(n, l, v, roughness, ior) ==
          Approx(D * G * F / (4 * glm::dot(n, l) * glm::dot(n, v))).epsilon(1e-5));
}

TEST_CASE("the GGX distribution integrates to one over projected solid angle", "[microfacet]") {
    // Integral over the hemisphere of D(h) cos(theta_h) d(omega) = 1; midpoint rule in cos(theta).
    for (float roughness : {0.3f, 0.5f, 0.9f}) {
        const int n = 200000;
        double sum = 0.0;
        for (int i = 0; i < n; ++i) {
            const double c = (i + 0.5) / n;
            sum += ggxDistribution(float(c), roughness) * c * 2.0 * M_PI / n;
        }
        INFO("roughness " << roughness);
        CHECK(sum == Approx(1.0).epsilon(2e-3));
    }
}

TEST_CASE("Cook-Torrance is reciprocal and conserves energy", "[microfacet]") {
    const glm::vec3 n(0, 0, 1);
    auto dir = [](float theta, float phi) {
        return glm::vec3(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                         std::cos(theta));
    };
    const glm::vec3 l = dir(0.7f, 0.3f), v = dir(0.4f, 2.5f);
    CHECK(cookTorrance(n, l, v, 0.4f, 1.5f) ==
          Approx(cookTorrance(n, v, l, 0.4f, 1.5f)).epsilon(1e-5));
    CHECK(cookTorrance(n, dir(2.0f, 0.0f), v, 0.4f, 1.5f) == 0.0f);  // light below the surface

    // Directional albedo: integral of f cos(theta_l) over the hemisphere is at most 1.
    for (float roughness : {0.2f, 0.6f}) {
        const int nt = 400, np = 200;
        double albedo = 0.0;
        for (int i = 0; i < nt; ++i) {
            const float c = (i + 0.5f) / nt;
            const float theta = std::acos(c);
            for (int j = 0; j < np; ++j) {
                const float phi = float(2 * M_PI) * (j + 0.5f) / np;
                albedo += cookTorrance(n, dir(theta, phi), v, roughness, 1.5f) * c *
                          (2 * M_PI / (double(nt) * np));
            }
        }
        CHECK(albedo > 0.01);
        CHECK(albedo < 1.0);
    }
}
