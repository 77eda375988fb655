#include "lights.h"

#include <cmath>

#include "renderer/sampler.h"

namespace mcnr {

glm::vec3 estimateIrradiance(const WorldSphereLight& light, const glm::vec3& point,
                             const glm::vec3& n, int count, uint64_t seed) {
    const SphereLightCone cone(light, point);
    if (!cone.valid()) return glm::vec3(0.0f);
    double sum = 0.0;
    for (int i = 0; i < count; ++i) {
        Sampler sampler(seed, 0, 0, uint32_t(i));
        const LightSample s = cone.sample(sampler.get2D());
        sum += double(std::max(0.0f, glm::dot(n, s.direction)));
    }
    return float(sum / count * cone.solidAngle()) * light.radiance;
}

}  // namespace mcnr
