#include "motion.h"

#include <cmath>

namespace mcnr {
namespace {

// Two rigid motions are the same when their matrices agree to float rounding, relative to
// the size of the translation.
bool sameMotion(const glm::mat4& a, const glm::mat4& b) {
    const float scale = 1.0f + std::max(glm::length(glm::vec3(a[3])), glm::length(glm::vec3(b[3])));
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 3; ++r) {
            const float tol = c == 3 ? 1e-5f * scale : 1e-5f;
            if (std::fabs(a[c][r] - b[c][r]) > tol) return false;
        }
    return true;
}

// Assigns `motion` to an existing class with the same motion, or opens a new one.
int classify(std::vector<glm::mat4>& representatives, const glm::mat4& motion) {
    for (size_t c = 0; c < representatives.size(); ++c)
        if (sameMotion(representatives[c], motion)) return int(c);
    representatives.push_back(motion);
    return int(representatives.size() - 1);
}

}  // namespace

CameraUnprojection::CameraUnprojection(const FrameTransforms& t)
    : cameraToWorld(glm::inverse(t.view)),
      tanHalf(1.0f / t.projection[0][0], 1.0f / t.projection[1][1]),
      width(t.width),
      height(t.height) {
    for (int x = 0; x <= width; ++x) centreX.push_back(cameraX(float(x) + 0.5f));
    for (int y = 0; y <= height; ++y) centreY.push_back(cameraY(float(y) + 0.5f));
}

PairMotion::PairMotion(const FrameTransforms& i, const FrameTransforms& j) {
    const size_t objects = std::min(i.model.size(), j.model.size());
    const glm::mat4 screen = j.viewport() * j.projection * j.view;
    std::vector<glm::mat4> classes;
    worldToScreen.resize(objects);
    objectClass.resize(objects);
    for (size_t id = 0; id < objects; ++id) {
        const glm::mat4 motion = j.model[id] * glm::inverse(i.model[id]);
        worldToScreen[id] = screen * motion;
        objectClass[id] = classify(classes, motion);
    }
    eyeClass = classify(classes, glm::inverse(j.view) * i.view);
    // A deforming object gets a class of its own, shared with nothing (not the eye's either).
    deforming.assign(objects, 0);
    for (size_t id = 0; id < objects; ++id) {
        deforming[id] = (id < i.deforming.size() && i.deforming[id]) ||
                        (id < j.deforming.size() && j.deforming[id]);
        if (deforming[id]) {
            objectClass[id] = int(classes.size());
            classes.push_back(glm::mat4(0.0f));  // matches no motion: a real one is invertible
        }
    }
    const size_t lights = std::min(i.light.size(), j.light.size());
    for (size_t k = 0; k < lights; ++k)
        lightClass.push_back(classify(classes, j.light[k] * glm::inverse(i.light[k])));

    // Light bits: bit k for light k < 31; bit 31 stands for every light from 31 on, so it is
    // in a class only when all of those are.
    lightBitsInClass.assign(classes.size(), 0u);
    std::vector<int> highLightClasses;
    for (size_t k = 0; k < lights; ++k) {
        if (k < 31) lightBitsInClass[size_t(lightClass[k])] |= 1u << k;
        allLightBits |= 1u << std::min<size_t>(k, 31);
    }
    if (lights > 31) {
        const int c = lightClass[31];
        bool all = true;
        for (size_t k = 31; k < lights; ++k) all &= lightClass[k] == c;
        if (all) lightBitsInClass[size_t(c)] |= 1u << 31;
    }
}

}  // namespace mcnr
