// The specular spot: Cook-Torrance D G F / (4 (N.L) (N.V)) with the GGX distribution, the
// height-correlated Smith masking term and Schlick's Fresnel for the material's index of
// refraction (within 0.03 of the exact dielectric reflectance below 72 degrees, at a fraction
// of the cost; it runs once per unoccluded shadow ray).
#pragma once

#include <glm/glm.hpp>

namespace mcnr {

// Unpolarised Fresnel reflectance of a dielectric for the cosine of the incident angle.
float fresnelDielectric(float cosThetaI, float ior);

// Schlick's approximation with F0 = ((n - 1) / (n + 1))^2.
float fresnelSchlick(float cosThetaI, float ior);

// GGX normal distribution for cos(theta_h) and alpha = roughness^2.
float ggxDistribution(float cosThetaH, float roughness);

// The BRDF at one shading point (n, v fixed), evaluated for many light directions.
class CookTorrance {
  public:
    CookTorrance(const glm::vec3& n, const glm::vec3& v, float roughness, float ior);
    // BRDF value (without the specular colour) for a unit direction l to the light.
    float operator()(const glm::vec3& l) const;

  private:
    glm::vec3 n_, v_;
    float nv_, a2_, lambdaV_, f0_;
};

inline float cookTorrance(const glm::vec3& n, const glm::vec3& l, const glm::vec3& v,
                          float roughness, float ior) {
    return CookTorrance(n, v, roughness, ior)(l);
}

}  // namespace mcnr
