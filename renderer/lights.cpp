#include "lights.h"

#include <cmath>

#include "renderer/sampler.h"

namespace mcnr {

SphereLightCone::SphereLightCone(const WorldSphereLight& light, const glm::vec3& point) {
    toCenter_ = light.center - point;
    d2_ = glm::dot(toCenter_, toCenter_);
    r2_ = light.radius * light.radius;
    if (d2_ <= r2_) return;
    valid_ = true;
    w_ = toCenter_ / std::sqrt(d2_);
    // 1 - cos(theta_max) written as sin^2 / (1 + cos) keeps precision for small lights.
    const float sin2Max = r2_ / d2_;
    const float cosMax = std::sqrt(std::max(0.0f, 1.0f - sin2Max));
    oneMinusCosMax_ = sin2Max / (1.0f + cosMax);
    solidAngle_ = 2.0f * float(M_PI) * oneMinusCosMax_;
    // Orthonormal basis around w (Duff et al. 2017).
    const float sign = std::copysign(1.0f, w_.z);
    const float a = -1.0f / (sign + w_.z);
    const float b = w_.x * w_.y * a;
    t1_ = glm::vec3(1.0f + sign * w_.x * w_.x * a, sign * b, -sign * w_.x);
    t2_ = glm::vec3(b, sign + w_.y * w_.y * a, -w_.y);
}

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
