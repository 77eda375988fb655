// The specular spot: Cook-Torrance D G F / (4 (N.L) (N.V)) with the GGX distribution, the
// height-correlated Smith masking term and the exact dielectric Fresnel reflectance.
#pragma once

#include <glm/glm.hpp>

namespace mcnr {

// Unpolarised Fresnel reflectance of a dielectric for the cosine of the incident angle.
float fresnelDielectric(float cosThetaI, float ior);

// GGX normal distribution for cos(theta_h) and alpha = roughness^2.
float ggxDistribution(float cosThetaH, float roughness);

// BRDF value (without the specular colour) for unit n, l (to light), v (to eye).
float cookTorrance(const glm::vec3& n, const glm::vec3& l, const glm::vec3& v, float roughness, float ior);

}  // namespace mcnr
