#include "scene.h"

#include <glm/gtc/matrix_transform.hpp>

namespace mcnr {

glm::mat4 Camera::cameraToWorld(float time) const {
    glm::mat4 lookAtFrame;
    if (nodes) {
        // The node's frame without its scale: a camera is placed rigidly.
        lookAtFrame = nodes->matrixAt(time);
        for (int c = 0; c < 3; ++c)
            lookAtFrame[c] = glm::vec4(glm::normalize(glm::vec3(lookAtFrame[c])), 0.0f);
    } else {
        lookAtFrame = glm::inverse(glm::lookAt(position, lookAt, up));
    }
    RigidTransform motion = animation.at(time);
    motion.scale = 1.0f;  // a camera moves rigidly; scaling it would only rescale depth
    return motion.matrix() * lookAtFrame;
}

WorldSphereLight placeLight(const SphereLight& light, float time) {
    const RigidTransform t = light.animation.at(time);
    return {glm::vec3(light.matrixAt(time) * glm::vec4(light.center, 1.0f)), light.radius * t.scale,
            light.radiance()};
}

}  // namespace mcnr
