#include "animation.h"

#include <algorithm>
#include <glm/gtc/matrix_transform.hpp>

namespace mcnr {

glm::mat4 RigidTransform::matrix() const {
    glm::mat4 m = glm::mat4_cast(glm::normalize(rotation)) * scale;
    m[3] = glm::vec4(translation, 1.0f);
    return m;
}

Animation::Animation(std::vector<AnimationKey> keys) : keys_(std::move(keys)) {
    std::stable_sort(keys_.begin(), keys_.end(),
                     [](const AnimationKey& a, const AnimationKey& b) { return a.time < b.time; });
}

RigidTransform Animation::at(float time) const {
    if (keys_.empty()) return {};
    if (time <= keys_.front().time) return keys_.front().transform;
    if (time >= keys_.back().time) return keys_.back().transform;
    const auto next = std::upper_bound(keys_.begin(), keys_.end(), time,
                                       [](float t, const AnimationKey& k) { return t < k.time; });
    const AnimationKey& b = *next;
    const AnimationKey& a = *(next - 1);
    const float u = (time - a.time) / (b.time - a.time);
    RigidTransform r;
    r.translation = glm::mix(a.transform.translation, b.transform.translation, u);
    // glm::slerp takes the short way round.
    r.rotation = glm::normalize(
        glm::slerp(glm::normalize(a.transform.rotation), glm::normalize(b.transform.rotation), u));
    r.scale = a.transform.scale + (b.transform.scale - a.transform.scale) * u;
    return r;
}

}  // namespace mcnr
