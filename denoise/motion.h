// Motion prediction between two frames of a window (paper eq. 3) and the rigid-body classes
// the rbm-predictability tests need (docs/algorithm.md §2-3).
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "denoise/frame.h"

namespace mcnr {

// The camera of one frame, enough to turn a pixel and its depth back into a world point.
// Assumes the symmetric perspective projection the renderer writes.
struct CameraUnprojection {
    glm::mat4 cameraToWorld{1.0f};
    glm::vec2 tanHalf{1.0f};  // 1 / projection[0][0], 1 / projection[1][1]
    int width = 0, height = 0;

    explicit CameraUnprojection(const FrameTransforms& t);
    // World direction through continuous pixel (px, py), scaled so its camera-space z is -1:
    // the world point at camera depth Z is eye + Z * direction.
    glm::vec3 direction(float px, float py) const {
        return glm::mat3(cameraToWorld) * glm::vec3(cameraX(px), cameraY(py), -1.0f);
    }
    glm::vec3 eye() const { return glm::vec3(cameraToWorld[3]); }
    // direction(x + 0.5, y + 0.5) for pixel x, y (either may be one past the last pixel), from
    // the tables below: the same floats without direction()'s two divisions.
    glm::vec3 directionThroughCentre(int x, int y) const {
        return glm::mat3(cameraToWorld) * glm::vec3(centreX[size_t(x)], centreY[size_t(y)], -1.0f);
    }

  private:
    // The camera-space x and y at z = -1 of continuous pixel coordinates.
    float cameraX(float px) const { return (2.0f * px / float(width) - 1.0f) * tanHalf.x; }
    float cameraY(float py) const { return (1.0f - 2.0f * py / float(height)) * tanHalf.y; }
    // cameraX and cameraY at each pixel centre, one past the last included.
    std::vector<float> centreX, centreY;
};

// Everything about predicting frame j from the current frame i that does not depend on the
// pixel: per object id the map from frame i's world to frame j's screen, and which objects,
// lights and the eye move together between the two frames.
struct PairMotion {
    // world (frame i) -> homogeneous screen (frame j): viewport * P_j * V_j * model_o^j *
    // (model_o^i)^-1
    std::vector<glm::mat4> worldToScreen;  // by object id; id 0 (background) has no motion
    // Entities with the same world motion from i to j share a class number.
    std::vector<int> objectClass;  // by object id
    std::vector<int> lightClass;
    int eyeClass = 0;
    std::vector<uint32_t> lightBitsInClass;  // by class: bits of Frame::lightMask all in it

    PairMotion(const FrameTransforms& current, const FrameTransforms& predictor);

    // False for ids past the frames' objects and for deforming objects (nothing predicts them).
    bool hasId(uint32_t id) const { return id < objectClass.size() && !deforming[id]; }
    // Every light whose bit is set moves with object `id`.
    bool lightsMoveWith(uint32_t id, uint32_t lightMask) const {
        return (lightMask & ~lightBitsInClass[size_t(objectClass[id])]) == 0;
    }
    bool allLightsMoveWith(uint32_t id) const {
        return lightClass.empty() || lightsMoveWith(id, allLightBits);
    }
    bool eyeMovesWith(uint32_t id) const { return objectClass[id] == eyeClass; }
    // Every id of the set moves with object `id` (an overflowed set never does).
    bool setMovesWith(uint32_t id, const IdSet& set) const {
        const int c = objectClass[id];
        for (uint32_t other : set.ids) {
            if (other == kBackgroundId) break;
            if (other == IdSet::kOverflow || !hasId(other) || objectClass[other] != c) return false;
        }
        return true;
    }

    uint32_t allLightBits = 0;
    std::vector<uint8_t> deforming;  // by object id: in either frame's FrameTransforms::deforming
};

}  // namespace mcnr
