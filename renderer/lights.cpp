#include "lights.h"

#include <cmath>

#include "renderer/sampler.h"

namespace mcnr {

bool sampleSphereLight(const WorldSphereLight& light, const glm::vec3& point, const glm::vec2& u,
                       LightSample& sample) {
    const glm::vec3 toCenter = light.center - point;
    const float d2 = glm::dot(toCenter, toCenter);
    const float r2 = light.radius * light.radius;
    if (d2 <= r2) return false;
    const float d = std::sqrt(d2);
    const glm::vec3 w = toCenter / d;
    // 1 - cos(theta_max) written as sin^2 / (1 + cos) keeps precision for small lights.
    const float sin2Max = r2 / d2;
    const float cosMax = std::sqrt(std::max(0.0f, 1.0f - sin2Max));
    const float oneMinusCosMax = sin2Max / (1.0f + cosMax);

    const float oneMinusCos = u.x * oneMinusCosMax;
    const float cosTheta = 1.0f - oneMinusCos;
    const float sinTheta = std::sqrt(std::max(0.0f, oneMinusCos * (2.0f - oneMinusCos)));
    const float phi = 2.0f * float(M_PI) * u.y;

    // Orthonormal basis around w (Duff et al. 2017).
    const float sign = std::copysign(1.0f, w.z);
    const float a = -1.0f / (sign + w.z);
    const float b = w.x * w.y * a;
    const glm::vec3 t1(1.0f + sign * w.x * w.x * a, sign * b, -sign * w.x);
    const glm::vec3 t2(b, sign + w.y * w.y * a, -w.y);
    sample.direction =
        glm::normalize(sinTheta * std::cos(phi) * t1 + sinTheta * std::sin(phi) * t2 + cosTheta * w);

    // Nearest intersection with the sphere along the direction.
    const float bb = glm::dot(toCenter, sample.direction);
    const float disc = std::max(0.0f, bb * bb - (d2 - r2));
    sample.distance = bb - std::sqrt(disc);
    sample.solidAngle = 2.0f * float(M_PI) * oneMinusCosMax;
    return true;
}

glm::vec3 estimateIrradiance(const WorldSphereLight& light, const glm::vec3& point, const glm::vec3& n,
                         int count, uint64_t seed) {
    double sum = 0.0;
    for (int i = 0; i < count; ++i) {
        Sampler sampler(seed, 0, 0, uint32_t(i));
        LightSample s;
        if (!sampleSphereLight(light, point, sampler.get2D(), s)) continue;
        sum += double(std::max(0.0f, glm::dot(n, s.direction)) * s.solidAngle);
    }
    return float(sum / count) * light.radiance;
}

}  // namespace mcnr
