// Key-framed rigid-body animation: translation, rotation and uniform scale, linear in time
// (slerp for rotation). The first key holds before it starts and the last after it ends.
#pragma once

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <vector>

namespace mcnr {

struct RigidTransform {
    glm::vec3 translation{0.0f};
    glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
    float scale = 1.0f;

    glm::mat4 matrix() const;
};

struct AnimationKey {
    float time = 0.0f;  // seconds
    RigidTransform transform;
};

class Animation {
  public:
    Animation() = default;
    explicit Animation(std::vector<AnimationKey> keys);  // keys sorted by time on construction

    RigidTransform at(float time) const;
    glm::mat4 matrixAt(float time) const { return at(time).matrix(); }
    bool isStatic() const { return keys_.size() <= 1; }
    const std::vector<AnimationKey>& keys() const { return keys_; }

  private:
    std::vector<AnimationKey> keys_;
};

}  // namespace mcnr
