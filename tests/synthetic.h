// Synthetic frames for denoiser tests, built without the renderer: planes and discs (z = 0
// in model space, normal +z) seen by a pinhole camera, with analytic fields and optional
// independent Gaussian noise per frame.
#pragma once

#include <functional>
#include <glm/gtc/matrix_transform.hpp>
#include <random>
#include <vector>

#include "denoise/denoiser.h"
#include "denoise/frame.h"
#include "denoise/motion.h"
#include "denoise/predict.h"

namespace mcnr::test {

struct SyntheticObject {
    glm::mat4 model{1.0f};
    float radius = 0.0f;  // 0: an infinite plane; otherwise a disc
    std::function<glm::vec3(glm::vec2)> albedo = [](glm::vec2) { return glm::vec3(0.5f); };
    glm::vec3 shadow{0.0f}, spot{0.0f};
};

struct SyntheticCamera {
    glm::vec3 eye{0, 0, 5}, target{0, 0, 0};
    float fovDegrees = 40.0f;
};

struct Noise {
    float sigma = 0.0f;
    uint32_t seed = 1;
};

// Object ids are index + 1; pixels that see nothing are background (id 0, all fields 0).
inline Frame syntheticFrame(int index, int width, int height, const SyntheticCamera& cam,
                            const std::vector<SyntheticObject>& objects, const Noise& noise = {}) {
    Frame f(index, width, height);
    FrameTransforms& t = f.transforms;
    t.width = width;
    t.height = height;
    t.view = glm::lookAt(cam.eye, cam.target, glm::vec3(0, 1, 0));
    t.projection =
        glm::perspective(glm::radians(cam.fovDegrees), float(width) / height, 0.01f, 1000.0f);
    t.model.push_back(glm::mat4(1.0f));
    for (const SyntheticObject& o : objects) t.model.push_back(o.model);
    const CameraUnprojection unproject(t);
    std::mt19937 rng(noise.seed * 7919u + uint32_t(index));
    std::normal_distribution<float> gauss(0.0f, 1.0f);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const size_t p = size_t(y) * width + x;
            const glm::vec3 d = unproject.direction(x + 0.5f, y + 0.5f);
            float best = 1e30f;
            for (size_t i = 0; i < objects.size(); ++i) {
                const glm::mat4 inv = glm::inverse(objects[i].model);
                const glm::vec3 o(inv * glm::vec4(cam.eye, 1.0f)), dir(inv * glm::vec4(d, 0.0f));
                if (dir.z == 0.0f) continue;
                const float s = -o.z / dir.z;  // d has camera-space z = -1: s is the camera depth
                const glm::vec2 q = glm::vec2(o + s * dir);
                if (s <= 0.0f || s >= best ||
                    (objects[i].radius > 0.0f && glm::length(q) >= objects[i].radius))
                    continue;
                best = s;
                f.id[p] = uint32_t(i + 1);
                f.z[p] = s;
                glm::vec3 n = glm::normalize(glm::vec3(objects[i].model[2]));
                f.normal[p] = glm::dot(n, d) > 0.0f ? -n : n;
                f.field(Field::Albedo)[p] = objects[i].albedo(q);
                f.field(Field::Shadow)[p] = objects[i].shadow;
                f.field(Field::Spot)[p] = objects[i].spot;
            }
            if (f.id[p] == kBackgroundId) f.z[p] = std::numeric_limits<float>::infinity();
            if (noise.sigma > 0.0f)
                for (Field k : {Field::Albedo, Field::Shadow, Field::Spot})
                    if (f.id[p] != kBackgroundId)
                        f.field(k)[p] +=
                            noise.sigma * glm::vec3(gauss(rng), gauss(rng), gauss(rng));
            f.beauty[p] =
                f.field(Field::Albedo)[p] * f.field(Field::Shadow)[p] + f.field(Field::Spot)[p];
        }
    return f;
}

// Every frame through one window, in order; the denoised frames as they come out.
inline std::vector<DenoisedFrame> denoiseAll(std::vector<Frame> frames,
                                             const DenoiseOptions& options) {
    Denoiser d(options);
    std::vector<DenoisedFrame> out;
    for (Frame& f : frames)
        for (DenoisedFrame& r : d.push(std::move(f))) out.push_back(std::move(r));
    for (DenoisedFrame& r : d.finish()) out.push_back(std::move(r));
    return out;
}

// The frame as the denoiser reads it (prepareFrame): its fields but the shadow at half
// precision. A field the denoiser does not average comes out so.
inline Frame asDenoiserReads(Frame f) {
    return prepareFrame(std::move(f), DenoiseOptions{}.shadow).frame;
}

inline double variance(const std::vector<double>& v) {
    double m = 0, m2 = 0;
    for (double x : v) m += x;
    m /= double(v.size());
    for (double x : v) m2 += (x - m) * (x - m);
    return m2 / double(v.size() - 1);
}

}  // namespace mcnr::test
