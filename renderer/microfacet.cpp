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

float fresnelSchlick(float cosThetaI, float ior) {
    const float r = (ior - 1.0f) / (ior + 1.0f);
    const float f0 = r * r;
    const float m = 1.0f - glm::clamp(cosThetaI, 0.0f, 1.0f);
    const float m2 = m * m;
    return f0 + (1.0f - f0) * m2 * m2 * m;
}

float ggxDistribution(float nh, float roughness) {
    if (nh <= 0.0f) return 0.0f;
    const float alpha = roughness * roughness;
    const float a2 = alpha * alpha;
    const float denom = nh * nh * (a2 - 1.0f) + 1.0f;
    return a2 / (float(M_PI) * denom * denom);
}

CookTorrance::CookTorrance(const glm::vec3& n, const glm::vec3& v, float roughness, float ior)
    : n_(n), v_(v), nv_(glm::dot(n, v)) {
    const float alpha = roughness * roughness;
    a2_ = alpha * alpha;
    lambdaV_ = smithLambda(a2_, nv_);
    const float r = (ior - 1.0f) / (ior + 1.0f);
    f0_ = r * r;
}

}  // namespace mcnr
