#include "microfacet.h"

#include <cmath>

namespace mcnr {

float fresnelDielectric(float cosThetaI, float ior) {
    cosThetaI = glm::clamp(cosThetaI, 0.0f, 1.0f);
    const float sin2T = (1.0f - cosThetaI * cosThetaI) / (ior * ior);
    if (sin2T >= 1.0f) return 1.0f;
    const float cosT = std::sqrt(1.0f - sin2T);
    const float rs = (cosThetaI - ior * cosT) / (cosThetaI + ior * cosT);
    const float rp = (ior * cosThetaI - cosT) / (ior * cosThetaI + cosT);
    return 0.5f * (rs * rs + rp * rp);
}

float ggxDistribution(float nh, float roughness) {
    if (nh <= 0.0f) return 0.0f;
    const float alpha = roughness * roughness;
    const float a2 = alpha * alpha;
    const float denom = nh * nh * (a2 - 1.0f) + 1.0f;
    return a2 / (float(M_PI) * denom * denom);
}

float cookTorrance(const glm::vec3& n, const glm::vec3& l, const glm::vec3& v, float roughness, float ior) {
    const float nl = glm::dot(n, l), nv = glm::dot(n, v);
    if (nl <= 0.0f || nv <= 0.0f) return 0.0f;
    const glm::vec3 h = glm::normalize(l + v);
    const float nh = glm::max(glm::dot(n, h), 0.0f);
    const float alpha = roughness * roughness;
    const float a2 = alpha * alpha;
    const float D = ggxDistribution(nh, roughness);
    auto lambda = [a2](float c) { return 0.5f * (std::sqrt(1.0f + a2 * (1.0f - c * c) / (c * c)) - 1.0f); };
    const float G = 1.0f / (1.0f + lambda(nl) + lambda(nv));
    const float F = fresnelDielectric(glm::dot(v, h), ior);
    return D * G * F / (4.0f * nl * nv);
}

}  // namespace mcnr
