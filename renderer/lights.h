// Spherical area lights: directions sampled uniformly in the solid angle of the cap the
// light subtends from a point, so E = integral L cos(theta) d(omega) is estimated without bias
// by L cos(theta) V Omega (pdf = 1 / Omega, Omega = 2 pi (1 - cos theta_max)).
#pragma once

#include <glm/glm.hpp>

#include "renderer/scene.h"

namespace mcnr {

struct LightSample {
    glm::vec3 direction;  // unit, from the shading point towards the light
    float distance;       // to the light's surface along direction
    float solidAngle;     // Omega, 1 / pdf
};

// False when the point is inside the light (no cap to sample).
bool sampleSphereLight(const WorldSphereLight& light, const glm::vec3& point, const glm::vec2& u,
                       LightSample& sample);

// Irradiance at a point with normal n from an unoccluded sphere light, estimated from `count`
// samples with the estimator above (for tests: the closed form is pi L (r/d)^2 overhead).
glm::vec3 estimateIrradiance(const WorldSphereLight& light, const glm::vec3& point, const glm::vec3& n,
                         int count, uint64_t seed);

}  // namespace mcnr
