// The specular spot: Cook-Torrance D G F / (4 (N.L) (N.V)) with the GGX distribution, the
// height-correlated Smith masking term and Schlick's Fresnel for the material's index of
// refraction (within 0.03 of the exact dielectric reflectance below 72 degrees, at a fraction
// of the cost; it runs once per unoccluded shadow ray).
#pragma once

#include <cmath>
#include <glm/glm.hpp>

namespace mcnr {

// Smith's Lambda for GGX, from alpha^2 and the cosine of the angle to the normal (0 at or below
// the horizon). Branch-free, like the BRDF below.
inline float smithLambda(float a2, float c) {
    const float c2 = c * c;
    const float lambda = 0.5f * (std::sqrt(1.0f + a2 * (1.0f - c2) / c2) - 1.0f);
    return c <= 0.0f ? 0.0f : lambda;
}

// Unpolarised Fresnel reflectance of a dielectric for the cosine of the incident angle.
float fresnelDielectric(float cosThetaI, float ior);

// Schlick's approximation with F0 = ((n - 1) / (n + 1))^2.
float fresnelSchlick(float cosThetaI, float ior);

// GGX normal distribution for cos(theta_h) and alpha = roughness^2.
float ggxDistribution(float cosThetaH, float roughness);

// The BRDF at one shading point (n, v fixed), evaluated for many light directions; inline and
// branch-free so that the integrator's loop over the light samples vectorises.
class CookTorrance {
  public:
    CookTorrance(const glm::vec3& n, const glm::vec3& v, float roughness, float ior);
    // BRDF value (without the specular colour) for a unit direction l to the light.
    float operator()(const glm::vec3& l) const {
        const float nl = glm::dot(n_, l);
        const glm::vec3 h = glm::normalize(l + v_);
        const float nh = glm::dot(n_, h);
        const float m = 1.0f - glm::clamp(glm::dot(v_, h), 0.0f, 1.0f);
        const float m2 = m * m;
        const float F = f0_ + (1.0f - f0_) * m2 * m2 * m;
        const float denom = nh * nh * (a2_ - 1.0f) + 1.0f;
        // D G F / (4 nl nv) with D = a2 / (pi denom^2) and G = 1 / (1 + Lambda_l + Lambda_v): one
        // division.
        const float value = a2_ * F /
                            (float(4.0 * M_PI) * denom * denom *
                             (1.0f + smithLambda(a2_, nl) + lambdaV_) * nl * nv_);
        return ((nl <= 0.0f) | (nv_ <= 0.0f) | (nh <= 0.0f)) ? 0.0f : value;  // no branches
    }

  private:
    glm::vec3 n_, v_;
    float nv_, a2_, lambdaV_, f0_;
};

inline float cookTorrance(const glm::vec3& n, const glm::vec3& l, const glm::vec3& v,
                          float roughness, float ior) {
    return CookTorrance(n, v, roughness, ior)(l);
}

}  // namespace mcnr
