// The pinhole camera at one instant: its matrices (OpenGL convention, as in sequence.json)
// and the primary rays, which are generated from the same matrices so they agree exactly.
#pragma once

#include <glm/glm.hpp>

#include "renderer/embree_scene.h"
#include "renderer/scene.h"

namespace mcnr {

struct CameraFrame {
    int width = 0, height = 0;
    glm::mat4 cameraToWorld{1.0f};
    glm::mat4 view{1.0f};        // world -> camera
    glm::mat4 projection{1.0f};  // camera -> clip
    float tanHalfFov = 1.0f;
    float aspect = 1.0f;

    static constexpr float kNear = 0.01f, kFar = 1000.0f;

    // The ray through continuous pixel coordinates (x right, y down; centres at +0.5). Inline:
    // the integrator's loops over a row of pixels vectorise with it.
    Ray generateRay(float px, float py) const {
        const float ndcX = 2.0f * px / float(width) - 1.0f;
        const float ndcY = 1.0f - 2.0f * py / float(height);
        const glm::vec3 dirCamera(ndcX * tanHalfFov * aspect, ndcY * tanHalfFov, -1.0f);
        return {eye(), glm::normalize(glm::mat3(cameraToWorld) * dirCamera), 0.0f, 1e30f};
    }
    // Camera-space depth (distance along the viewing axis) of a world point.
    float depth(const glm::vec3& world) const { return -(view * glm::vec4(world, 1.0f)).z; }
    glm::vec3 eye() const { return glm::vec3(cameraToWorld[3]); }
};

CameraFrame makeCameraFrame(const Camera& camera, int width, int height, float time);

}  // namespace mcnr
