#include "camera.h"

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

namespace mcnr {

CameraFrame makeCameraFrame(const Camera& camera, int width, int height, float time) {
    CameraFrame c;
    c.width = width;
    c.height = height;
    c.cameraToWorld = camera.cameraToWorld(time);
    c.view = glm::inverse(c.cameraToWorld);
    c.aspect = float(width) / float(height);
    const float fovy = glm::radians(camera.verticalFovDegrees);
    c.tanHalfFov = std::tan(0.5f * fovy);
    c.projection = glm::perspective(fovy, c.aspect, CameraFrame::kNear, CameraFrame::kFar);
    return c;
}

Ray CameraFrame::generateRay(float px, float py) const {
    const float ndcX = 2.0f * px / float(width) - 1.0f;
    const float ndcY = 1.0f - 2.0f * py / float(height);
    const glm::vec3 dirCamera(ndcX * tanHalfFov * aspect, ndcY * tanHalfFov, -1.0f);
    Ray r;
    r.origin = eye();
    r.direction = glm::normalize(glm::mat3(cameraToWorld) * dirCamera);
    r.tnear = 0.0f;
    r.tfar = 1e30f;
    return r;
}

}  // namespace mcnr
