#include "lights.h"

#include <cmath>

#include "renderer/sampler.h"

namespace mcnr {

glm::vec2 cosSinTwoPi(float u) {
    // Reduce to x in [-pi/4, pi/4] around the nearest quarter turn q, then rotate by q.
    const float quarters = u * 4.0f;
    const float q = std::floor(quarters + 0.5f);
    const float x = (quarters - q) * float(M_PI / 2);
    const float x2 = x * x;
    // Taylor-minimax coefficients, ample for |x| <= pi/4.
    const float s =
        x * (1.0f + x2 * (-1.6666667e-1f +
                          x2 * (8.3333310e-3f + x2 * (-1.9840874e-4f + x2 * 2.7525562e-6f))));
    const float c =
        1.0f + x2 * (-0.5f + x2 * (4.1666638e-2f + x2 * (-1.3888397e-3f + x2 * 2.4760495e-5f)));
    switch (int(q) & 3) {
        case 0:
            return {c, s};
        case 1:
            return {-s, c};
        case 2:
            return {-c, -s};
        default:
            return {s, -c};
    }
}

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
