#include "node_animation.h"

#include <algorithm>
#include <glm/gtc/matrix_transform.hpp>

namespace mcnr {

glm::vec4 KeyTrack::at(float time, bool isRotation) const {
    const size_t n = times.size();
    const bool cubic = interpolation == Interpolation::CubicSpline;
    auto value = [&](size_t k) { return values[cubic ? 3 * k + 1 : k]; };
    auto finish = [&](glm::vec4 v) { return isRotation ? glm::normalize(v) : v; };
    if (n == 0) return isRotation ? glm::vec4(0, 0, 0, 1) : glm::vec4(0.0f);
    if (time <= times.front()) return finish(value(0));
    if (time >= times.back()) return finish(value(n - 1));
    const size_t b = size_t(std::upper_bound(times.begin(), times.end(), time) - times.begin());
    const size_t a = b - 1;
    const float dt = times[b] - times[a];
    const float s = (time - times[a]) / dt;
    switch (interpolation) {
        case Interpolation::Step:
            return finish(value(a));
        case Interpolation::CubicSpline: {
            // glTF 2.0 appendix C: Hermite spline with tangents scaled by the key interval.
            const float s2 = s * s, s3 = s2 * s;
            const glm::vec4 outA = values[3 * a + 2], inB = values[3 * b];
            return finish((2 * s3 - 3 * s2 + 1) * value(a) + dt * (s3 - 2 * s2 + s) * outA +
                          (-2 * s3 + 3 * s2) * value(b) + dt * (s3 - s2) * inB);
        }
        case Interpolation::Linear:
            break;
    }
    if (!isRotation) return glm::mix(value(a), value(b), s);
    const glm::vec4 qa = glm::normalize(value(a)), qb = glm::normalize(value(b));
    // glm::slerp takes the short way round, as the glTF sample viewers do.
    const glm::quat q =
        glm::slerp(glm::quat(qa.w, qa.x, qa.y, qa.z), glm::quat(qb.w, qb.x, qb.y, qb.z), s);
    return glm::normalize(glm::vec4(q.x, q.y, q.z, q.w));
}

glm::mat4 NodeTransform::localAt(float time) const {
    if (matrix) return *matrix;
    const glm::vec3 t = translationKeys ? glm::vec3(translationKeys->at(time, false)) : translation;
    const glm::vec3 s = scaleKeys ? glm::vec3(scaleKeys->at(time, false)) : scale;
    glm::quat r = rotation;
    if (rotationKeys) {
        const glm::vec4 q = rotationKeys->at(time, true);
        r = glm::quat(q.w, q.x, q.y, q.z);
    }
    glm::mat4 m = glm::mat4_cast(glm::normalize(r));
    m[0] *= s.x;
    m[1] *= s.y;
    m[2] *= s.z;
    m[3] = glm::vec4(t, 1.0f);
    return m;
}

glm::mat4 NodeChain::matrixAt(float time) const {
    glm::mat4 m(1.0f);
    for (const NodeTransform& n : nodes) m = m * n.localAt(time);
    return m;
}

bool NodeChain::isAnimated() const {
    return std::any_of(nodes.begin(), nodes.end(),
                       [](const NodeTransform& n) { return n.isAnimated(); });
}

}  // namespace mcnr
