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

}  // namespace mcnr
