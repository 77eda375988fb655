// glTF-style node animation: each node's local transform is a matrix, or translation, rotation
// and scale each either fixed or sampled from key frames (LINEAR with slerp for rotation, STEP,
// CUBICSPLINE); an object's model matrix is the product of the local transforms along its
// chain of nodes from the scene root. General matrices (non-uniform scale, shear) are kept
// exactly: nothing here assumes a rigid motion.
#pragma once

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <optional>
#include <vector>

namespace mcnr {

enum class Interpolation { Linear, Step, CubicSpline };

// The keys of one animated property (translation or scale: xyz; rotation: quaternion xyzw).
// The first key holds before it starts and the last after it ends.
struct KeyTrack {
    Interpolation interpolation = Interpolation::Linear;
    std::vector<float> times;       // increasing, seconds
    std::vector<glm::vec4> values;  // one per key; CUBICSPLINE: in-tangent, value, out-tangent

    // The property at a time; rotations are slerped (LINEAR) or normalised (CUBICSPLINE).
    glm::vec4 at(float time, bool isRotation) const;
    float endTime() const { return times.empty() ? 0.0f : times.back(); }
};

struct NodeTransform {
    std::optional<glm::mat4> matrix;  // the node's matrix; then it has no TRS and no animation
    glm::vec3 translation{0.0f};
    glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
    glm::vec3 scale{1.0f};
    std::optional<KeyTrack> translationKeys, rotationKeys, scaleKeys;

    // T * R * S at a time (animated properties sampled, the others fixed), or the matrix.
    glm::mat4 localAt(float time) const;
    bool isAnimated() const { return translationKeys || rotationKeys || scaleKeys; }
};

// The nodes from a scene root (first) down to one node (last).
struct NodeChain {
    std::vector<NodeTransform> nodes;

    glm::mat4 matrixAt(float time) const;  // the last node's global matrix
    bool isAnimated() const;
};

}  // namespace mcnr
