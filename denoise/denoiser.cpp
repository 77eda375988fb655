#include "denoiser.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <tbb/parallel_for.h>

#include "denoise/kernel.h"
#include "denoise/motion.h"

namespace mcnr {
namespace {

// The filtered fields of one pixel, packed so a kernel tap reads one cache line:
// albedo, emission, shadow (spatially filtered), reflection, spot.
constexpr int kPackedFloats = 3 * kFieldCount;
using Packed = std::array<float, kPackedFloats>;

// Pixels with a non-finite field take this id, so no kernel ever uses them.
constexpr uint32_t kUnusableId = 0xfffffffeu;

glm::vec3 compose(const std::array<glm::vec3, kFieldCount>& f, const glm::vec3& ambient) {
    return f[int(Field::Albedo)] * (ambient + f[int(Field::Shadow)]) + f[int(Field::Emission)] +
           f[int(Field::Reflection)] + f[int(Field::Spot)];
}

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

}  // namespace

void DenoiseOptions::validate() const {
    if (window < 1 || window % 2 == 0 || window > 255)
        throw std::invalid_argument("--window: expected an odd number from 1 to 255, found " + std::to_string(window));
    if (!(kernelA < 0.0f) || kernelA < -3.0f)
        throw std::invalid_argument("--kernel-a: expected a in [-3, 0), found " + std::to_string(kernelA));
    if (!(svThreshold >= 1.0f))
        throw std::invalid_argument("--sv-threshold: expected a threshold >= 1, found " + std::to_string(svThreshold));
    if (!(shadow.ratio > 1.0f))
        throw std::invalid_argument("--shadow-ratio: expected a ratio > 1, found " + std::to_string(shadow.ratio));
    if (shadow.radius < 0 || shadow.radius > 16)
        throw std::invalid_argument("shadow filter radius: expected 0 to 16, found " + std::to_string(shadow.radius));
    if (!(maxFootprint >= 1.0f)) throw std::invalid_argument("max footprint: expected >= 1");
}

Denoiser::Denoiser(const DenoiseOptions& options) : options_(options) { options_.validate(); }

void Denoiser::reset() {
    window_.clear();
    nextToEmit_ = 0;
}

std::vector<DenoisedFrame> Denoiser::push(Frame frame) {
    if (!window_.empty()) {
        const Frame& last = window_.back().frame;
        if (frame.index != last.index + 1)
            throw std::invalid_argument("denoiser: expected frame " + std::to_string(last.index + 1) + ", found frame " +
                                        std::to_string(frame.index));
        if (frame.width != last.width || frame.height != last.height)
            throw std::invalid_argument("denoiser: frame " + std::to_string(frame.index) + " is " +
                                        std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                                        ", the sequence is " + std::to_string(last.width) + "x" +
                                        std::to_string(last.height));
    } else {
        nextToEmit_ = frame.index;
    }
    if (frame.transforms.width != frame.width || frame.transforms.height != frame.height)
        throw std::invalid_argument("denoiser: frame " + std::to_string(frame.index) +
                                    " has no transforms for its size");

    Held held;
    filterShadow(frame, options_.shadow, held.filteredShadow);
    const size_t n = frame.pixelCount();
    held.packed.resize(n);
    held.tapId.resize(n);
    for (size_t p = 0; p < n; ++p) {
        bool usable = true;
        for (int k = 0; k < kFieldCount; ++k) {
            const glm::vec3 v = k == int(Field::Shadow) ? held.filteredShadow[p] : frame.fields[k][p];
            usable &= finite(v);
            for (int c = 0; c < 3; ++c) held.packed[p][3 * k + c] = v[c];
        }
        held.tapId[p] = usable ? frame.id[p] : kUnusableId;
    }
    held.frame = std::move(frame);
    window_.push_back(std::move(held));

    std::vector<DenoisedFrame> out;
    emitReady(out, false);
    return out;
}

std::vector<DenoisedFrame> Denoiser::finish() {
    std::vector<DenoisedFrame> out;
    emitReady(out, true);
    window_.clear();
    return out;
}

void Denoiser::emitReady(std::vector<DenoisedFrame>& out, bool ending) {
    const int half = options_.window / 2;
    while (!window_.empty() && nextToEmit_ <= window_.back().frame.index &&
           (ending || window_.back().frame.index >= nextToEmit_ + half)) {
        out.push_back(denoise(size_t(nextToEmit_ - window_.front().frame.index)));
        ++nextToEmit_;
        // Keep only what the next frame's window needs: O(n) frames however long the sequence.
        while (!window_.empty() && window_.front().frame.index < nextToEmit_ - half) window_.pop_front();
    }
}

DenoisedFrame Denoiser::denoise(size_t current) const {
    const Held& cur = window_[current];
    const Frame& f = cur.frame;
    const int w = f.width, h = f.height;
    const size_t n = f.pixelCount();
    const int half = options_.window / 2;

    // The predictor frames of the window, cut short at the ends of what is held.
    std::vector<const Held*> predictors;
    std::vector<PairMotion> motions;
    const size_t first = current >= size_t(half) ? current - size_t(half) : 0;
    const size_t last = std::min(window_.size() - 1, current + size_t(half));
    for (size_t j = first; j <= last; ++j) {
        if (j == current) continue;
        predictors.push_back(&window_[j]);
        motions.emplace_back(f.transforms, window_[j].frame.transforms);
    }
    const CameraUnprojection camera(f.transforms);
    const glm::vec3 eye = camera.eye();
    const float minSigma = 1.0f / options_.svThreshold;
    const float a = options_.kernelA;

    DenoisedFrame out;
    out.frame = f;
    for (FieldAcceptance& acc : out.acceptance) {
        acc.accepted.assign(n, 1);
        acc.idMismatch.assign(n, 0);
        acc.offscreen.assign(n, 0);
        acc.singular.assign(n, 0);
        acc.unpredictable.assign(n, 0);
    }

    tbb::parallel_for(0, h, [&](int y) {
        for (int x = 0; x < w; ++x) {
            const size_t p = size_t(y) * w + x;
            const uint32_t id = f.id[p];
            const float depth = f.z[p];

            // The surface point at the pixel centre and at its two pixel-length neighbours
            // (s1, s2 of eq. 6) on the surface's tangent plane, in frame i's world. The
            // background is a direction (w = 0): only the camera's rotation moves it.
            const glm::vec3 d = camera.direction(x + 0.5f, y + 0.5f);
            const glm::vec3 d1 = camera.direction(x + 1.5f, y + 0.5f);
            const glm::vec3 d2 = camera.direction(x + 0.5f, y + 1.5f);
            glm::vec4 X(0.0f), X1(0.0f), X2(0.0f);
            bool predictable = id < f.transforms.model.size() && cur.tapId[p] != kUnusableId;
            if (id == kBackgroundId) {
                X = glm::vec4(d, 0.0f);
                X1 = glm::vec4(d1, 0.0f);
                X2 = glm::vec4(d2, 0.0f);
            } else if (std::isfinite(depth) && depth > 0.0f) {
                const glm::vec3 P = eye + depth * d;
                const glm::vec3 N = f.normal[p];
                auto onPlane = [&](const glm::vec3& dir) {
                    const float denom = glm::dot(N, dir);
                    const float t = denom != 0.0f ? glm::dot(N, P - eye) / denom : -1.0f;
                    // Near grazing the plane is a poor model: keep the centre's depth.
                    return glm::vec4(eye + ((t > 0.0f && t < 4.0f * depth) ? t : depth) * dir, 1.0f);
                };
                X = glm::vec4(P, 1.0f);
                X1 = onPlane(d1);
                X2 = onPlane(d2);
            } else {
                predictable = false;
            }

            std::array<glm::vec3, kFieldCount> current;
            for (int k = 0; k < kFieldCount; ++k) current[k] = f.fields[k][p];
            std::array<glm::vec3, kFieldCount> sum;
            for (int k = 0; k < kFieldCount; ++k) sum[k] = current[k];
            sum[int(Field::Shadow)] = cur.filteredShadow[p];
            std::array<int, kFieldCount> count;
            count.fill(1);
            std::array<int, kFieldCount> unpredictable{};
            int offscreen = 0, idMismatch = 0, singular = 0;

            for (size_t j = 0; j < predictors.size(); ++j) {
                if (!predictable) {
                    ++offscreen;
                    continue;
                }
                const PairMotion& m = motions[j];
                const Held& pred = *predictors[j];
                const glm::mat4& S = m.worldToScreen[id];
                const glm::vec4 s = S * X, s1 = S * X1, s2 = S * X2;
                if (!(s.w > 0.0f) || !(s1.w > 0.0f) || !(s2.w > 0.0f)) {
                    ++offscreen;
                    continue;
                }
                const glm::vec2 pj = glm::vec2(s) / s.w;
                if (!(pj.x >= 0.0f && pj.x < float(w) && pj.y >= 0.0f && pj.y < float(h))) {
                    ++offscreen;
                    continue;
                }
                // J maps the current frame's pixel vectors to the predictor's (eq. 6, 7).
                const glm::mat2 J(glm::vec2(s1) / s1.w - pj, glm::vec2(s2) / s2.w - pj);
                const Svd2 dec = svd(J);
                if (!(dec.sigma.y >= minSigma)) {  // M = J^-1 has a singular value above the threshold
                    ++singular;
                    continue;
                }
                // The warped kernel: J with each axis clamped to at least one pixel (and at most
                // maxFootprint), so the kernel never falls between pixel centres.
                const glm::vec2 sig = glm::clamp(dec.sigma, glm::vec2(1.0f), glm::vec2(options_.maxFootprint));
                const glm::mat2 K = dec.u * glm::mat2(sig.x, 0.0f, 0.0f, sig.y) * glm::transpose(dec.v);
                const glm::mat2 Kinv = dec.v * glm::mat2(1.0f / sig.x, 0.0f, 0.0f, 1.0f / sig.y) * glm::transpose(dec.u);
                const float ex = 2.0f * (std::fabs(K[0].x) + std::fabs(K[1].x));
                const float ey = 2.0f * (std::fabs(K[0].y) + std::fabs(K[1].y));
                const int x0 = int(std::ceil(pj.x - ex - 0.5f)), x1 = int(std::floor(pj.x + ex - 0.5f));
                const int y0 = int(std::ceil(pj.y - ey - 0.5f)), y1 = int(std::floor(pj.y + ey - 0.5f));

                Packed acc{};
                float weightSum = 0.0f;
                bool outside = false, mismatch = false, occludersMove = true, mirroredMove = true;
                for (int cy = y0; cy <= y1 && !outside && !mismatch; ++cy) {
                    for (int cx = x0; cx <= x1; ++cx) {
                        const glm::vec2 uv = Kinv * (glm::vec2(cx + 0.5f, cy + 0.5f) - pj);
                        if (std::fabs(uv.x) >= 2.0f || std::fabs(uv.y) >= 2.0f) continue;
                        if (cx < 0 || cx >= w || cy < 0 || cy >= h) {
                            outside = true;
                            break;
                        }
                        const size_t q = size_t(cy) * w + cx;
                        if (pred.tapId[q] != id) {  // the transformation-number test (delta of eq. 5)
                            mismatch = true;
                            break;
                        }
                        const float weight = keysCubic(uv.x, a) * keysCubic(uv.y, a);
                        const Packed& v = pred.packed[q];
                        for (int c = 0; c < kPackedFloats; ++c) acc[c] += weight * v[c];
                        weightSum += weight;
                        occludersMove = occludersMove && m.setMovesWith(id, pred.frame.occluders[q]);
                        mirroredMove = mirroredMove && m.setMovesWith(id, pred.frame.mirrored[q]);
                    }
                }
                if (outside) {
                    ++offscreen;
                    continue;
                }
                if (mismatch) {
                    ++idMismatch;
                    continue;
                }
                if (!(weightSum > 1e-3f)) {
                    ++singular;
                    continue;
                }

                // rbm-predictability of each field between frames i and j (ALGORITHM.md §2).
                const uint32_t lights = f.lightMask[p];
                const bool lightsMove = m.lightsMoveWith(id, lights);
                const bool eyeMoves = m.eyeMovesWith(id);
                std::array<bool, kFieldCount> ok;
                ok[int(Field::Albedo)] = true;  // reflectance is evaluated in object space
                ok[int(Field::Emission)] = true;
                ok[int(Field::Shadow)] = lightsMove && occludersMove && m.setMovesWith(id, f.occluders[p]);
                ok[int(Field::Spot)] = lightsMove && eyeMoves;
                ok[int(Field::Reflection)] =
                    eyeMoves && m.allLightsMoveWith(id) && mirroredMove && m.setMovesWith(id, f.mirrored[p]);
                const float inv = 1.0f / weightSum;
                for (int k = 0; k < kFieldCount; ++k) {
                    const glm::vec3 v(acc[3 * k] * inv, acc[3 * k + 1] * inv, acc[3 * k + 2] * inv);
                    // A field absent here and in the prediction averages to zero either way.
                    const bool absent = current[k] == glm::vec3(0.0f) && v == glm::vec3(0.0f);
                    if (ok[k] || absent) {
                        sum[k] += v;
                        ++count[k];
                    } else {
                        ++unpredictable[k];
                    }
                }
            }

            std::array<glm::vec3, kFieldCount> result;
            for (int k = 0; k < kFieldCount; ++k) result[k] = sum[k] / float(count[k]);
            // The shadow field's spatial filter belongs to its filtering: where no other frame
            // could be averaged the field passes through as rendered.
            if (count[int(Field::Shadow)] == 1) result[int(Field::Shadow)] = current[int(Field::Shadow)];
            for (int k = 0; k < kFieldCount; ++k) {
                out.frame.fields[k][p] = result[k];
                FieldAcceptance& acc = out.acceptance[size_t(k)];
                acc.accepted[p] = uint8_t(count[k]);
                acc.idMismatch[p] = uint8_t(idMismatch);
                acc.offscreen[p] = uint8_t(offscreen);
                acc.singular[p] = uint8_t(singular);
                acc.unpredictable[p] = uint8_t(unpredictable[k]);
            }
            // Recompose: exact at one sample per pixel; with more it keeps the rendered
            // beauty's correlation between albedo and shadow.
            out.frame.beauty[p] = f.beauty[p] + compose(result, f.ambient) - compose(current, f.ambient);
        }
    });
    return out;
}

}  // namespace mcnr
