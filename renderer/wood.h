// Procedural wood (after Peachey and Perlin): concentric rings around an axis, displaced by
// Perlin turbulence, with fine grain. Evaluated in object space so it moves with its object.
#pragma once

#include <glm/glm.hpp>
#include <span>

#include "renderer/scene.h"

namespace mcnr {

// Ken Perlin's improved gradient noise, in [-1, 1] roughly.
float perlinNoise(const glm::vec3& p);

// Colour of the wood at an object-space point.
glm::vec3 woodColor(const WoodTexture& wood, const glm::vec3& objectPoint);

// The same at many points, a colour each (the same bits), faster than one at a time where
// the processor has AVX-512 VBMI.
void woodColors(const WoodTexture& wood, std::span<const glm::vec3> objectPoints,
                std::span<glm::vec3> colors);

// A world point in the object space of worldToObject, as reflectanceAt takes it there.
glm::vec3 toObjectSpace(const glm::mat4& worldToObject, const glm::vec3& worldPoint);

// Reflectance (rho) of a material at a world point on an object with the given model matrix.
glm::vec3 reflectanceAt(const Material& m, const glm::mat4& worldToObject,
                        const glm::vec3& worldPoint);

}  // namespace mcnr
