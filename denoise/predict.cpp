#include "predict.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstring>

#include "denoise/kernel.h"

namespace mcnr {
namespace {
// floor and ceil to int for values well inside int's range: std::floor is a library call on
// x86-64 without SSE4.1.
template <typename T>
int floorInt(T x) {
    const int i = int(x);
    return i - int(T(i) > x);
}
template <typename T>
int ceilInt(T x) {
    const int i = int(x);
    return i + int(T(i) < x);
}
// Eight floats (GCC vector extensions): AVX where predict() runs its AVX clone, else pairs of
// SSE operations.
using Float8 = float __attribute__((vector_size(32)));
using Int8 = int32_t __attribute__((vector_size(32)));
// Out-parameters rather than vector arguments and results, whose ABI differs with AVX.
inline void abs8(const Float8& x, Float8& out) {
    out = Float8(Int8(x) & 0x7fffffff);
}
// keysCubic() on eight lanes, the same operations per lane.
inline void keysCubic8(const Float8& in, float a, Float8& out) {
    Float8 x;
    abs8(in, x);
    const Float8 inner = ((a + 2.0f) * x - (a + 3.0f)) * x * x + 1.0f;
    const Float8 outer = ((a * x - 5.0f * a) * x + 8.0f * a) * x - 4.0f * a;
    const Float8 v = x < 1.0f ? inner : outer;
    out = x < 2.0f ? v : Float8{};
}
bool finite(const glm::vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
}  // namespace

PreparedFrame prepareFrame(Frame frame, const ShadowFilterOptions& shadow) {
    PreparedFrame held;
    filterShadow(frame, shadow, held.filteredShadow);
    const size_t n = frame.pixelCount();
    held.packed.resize(n);
    held.setFlags.resize(n);
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, n, 4096), [&](const tbb::blocked_range<size_t>& range) {
            for (size_t p = range.begin(); p != range.end(); ++p) {
                held.setFlags[p] = uint8_t((frame.occluders[p].empty() ? 0 : kHasOccluders) |
                                           (frame.mirrored[p].empty() ? 0 : kHasMirrored));
                bool usable = true;
                for (int k = 0; k < kFieldCount; ++k) {
                    const glm::vec3 v =
                        k == int(Field::Shadow) ? held.filteredShadow[p] : frame.fields[k][p];
                    usable &= finite(v);
                    for (int c = 0; c < 3; ++c) held.packed[p][3 * k + c] = v[c];
                }
                held.packed[p].tapId = usable ? frame.id[p] : kUnusableId;
                if (!usable)
                    held.packed[p].v.fill(0.0f);  // a zero-weight tap may still multiply them
            }
        });
    held.frame = std::move(frame);
    return held;
}

PixelPoint pixelPoint(const PreparedFrame& cur, const CameraUnprojection& camera, int x, int y) {
    const Frame& f = cur.frame;
    const size_t p = size_t(y) * f.width + x;
    const uint32_t id = f.id[p];
    const float depth = f.z[p];
    PixelPoint pt;
    if (id >= f.transforms.model.size() || cur.packed[p].tapId == kUnusableId) return pt;
    const glm::vec3 d = camera.direction(x + 0.5f, y + 0.5f);
    const glm::vec3 d1 = camera.direction(x + 1.5f, y + 0.5f);
    const glm::vec3 d2 = camera.direction(x + 0.5f, y + 1.5f);
    if (id == kBackgroundId) {
        pt = {true, glm::vec4(d, 0.0f), glm::vec4(d1, 0.0f), glm::vec4(d2, 0.0f)};
    } else if (std::isfinite(depth) && depth > 0.0f) {
        const glm::vec3 eye = camera.eye();
        const glm::vec3 P = eye + depth * d;
        const glm::vec3 N = f.normal[p];
        auto onPlane = [&](const glm::vec3& dir) {
            const float denom = glm::dot(N, dir);
            const float t = denom != 0.0f ? glm::dot(N, P - eye) / denom : -1.0f;
            // Near grazing the plane is a poor model: keep the centre's depth.
            return glm::vec4(eye + ((t > 0.0f && t < 4.0f * depth) ? t : depth) * dir, 1.0f);
        };
        pt = {true, glm::vec4(P, 1.0f), onPlane(d1), onPlane(d2)};
    }
    return pt;
}

PairPredictor::PairPredictor(const PreparedFrame& current, const PreparedFrame& pred)
    : predictor(&pred), motion(current.frame.transforms, pred.frame.transforms) {
    const Frame& f = pred.frame;
    const PairMotion& m = motion;
    tapMoves.resize(f.pixelCount());
    tbb::parallel_for(0, f.height, [&](int y) {
        for (size_t q = size_t(y) * f.width, end = q + size_t(f.width); q < end; ++q) {
            const uint32_t id = pred.packed[q].tapId;
            if (!m.hasId(id)) {  // no point has this id: the tap never passes the id test
                tapMoves[q] = 0;
                continue;
            }
            uint8_t bits = m.lightsMoveWith(id, f.lightMask[q]) ? kTapLightsMove : 0;
            const uint8_t flags = pred.setFlags[q];
            if (!(flags & kHasOccluders) || m.setMovesWith(id, f.occluders[q]))
                bits |= kTapOccludersMove;
            if (!(flags & kHasMirrored) || m.setMovesWith(id, f.mirrored[q]))
                bits |= kTapMirroredMove;
            tapMoves[q] = bits;
        }
    });
}

// With AVX where the processor has it: the same operations on 8 lanes at once, so the same
// result (no FMA: multiply and add stay separately rounded).
__attribute__((target_clones("avx", "default"))) Prediction predict(const PixelPoint& point,
                                                                    uint32_t id,
                                                                    const PairPredictor& pair,
                                                                    const DenoiseOptions& options) {
    const PairMotion& m = pair.motion;
    const PreparedFrame& pred = *pair.predictor;
    Prediction r;
    if (!point.valid || !m.hasId(id)) return r;  // Offscreen: nothing to place
    const int w = pred.frame.width, h = pred.frame.height;
    const glm::mat4& S = m.worldToScreen[id];
    const glm::vec4 s = S * point.X, s1 = S * point.X1, s2 = S * point.X2;
    if (!(s.w > 0.0f) || !(s1.w > 0.0f) || !(s2.w > 0.0f)) return r;  // behind the eye
    const glm::vec2 pj = glm::vec2(s) / s.w;
    if (!(pj.x >= 0.0f && pj.x < float(w) && pj.y >= 0.0f && pj.y < float(h))) return r;

    // J maps the current frame's pixel vectors to the predictor's (eq. 6, 7).
    const glm::mat2 J(glm::vec2(s1) / s1.w - pj, glm::vec2(s2) / s2.w - pj);
    const glm::vec2 sigma = singularValues(J);
    // M = J^-1 has a singular value above the threshold: the predictor holds only low
    // frequencies here and would blur the result.
    if (!(sigma.y >= 1.0f / options.svThreshold)) {
        r.status = PredictStatus::Singular;
        return r;
    }

    // The weighted sum of the taps' 15 floats as two 8-wide vectors, the id's lane masked off
    // (GCC vector extensions; the auto-vectoriser does not see through the tap loop). Each
    // float is summed on its own lane in tap order, whichever instructions carry the lanes.
    constexpr Int8 kValueLanes = {-1, -1, -1, -1, -1, -1, -1, 0};
    static_assert(sizeof(PackedFields) == 2 * sizeof(Float8));
    Float8 acc0{}, acc1{};
    float weightSum = 0.0f;
    bool mismatch = false;
    uint8_t moves = kTapLightsMove | kTapOccludersMove | kTapMirroredMove;
    auto accumulate = [&](const PackedFields& v, float weight) __attribute__((always_inline)) {
        Float8 x0, x1;
        std::memcpy(&x0, &v, sizeof x0);
        std::memcpy(&x1, reinterpret_cast<const char*>(&v) + sizeof x0, sizeof x1);
        x1 = Float8(Int8(x1) & kValueLanes);  // the id's bits would be a denormal float
        acc0 += weight * x0;
        acc1 += weight * x1;
        weightSum += weight;
    };
    auto tap = [&](int cx, int cy, float weight) __attribute__((always_inline)) {
        // A tap of (nearly) zero weight contributes nothing to eq. 5, so its id does not matter
        // either: at a pixel centre only the centre tap of the 4x4 counts. 1e-4 allows for
        // float rounding of the predicted position; such a tap would add at most 0.01%.
        if (std::fabs(weight) < 1e-4f) return;
        const size_t q = size_t(cy) * w + cx;
        const PackedFields& v = pred.packed[q];
        if (v.tapId != id) {  // the transformation-number test (delta of eq. 5)
            mismatch = true;
            return;
        }
        accumulate(v, weight);
        moves &= pair.tapMoves[q];
    };

    // The warped kernel is J with each axis clamped to at least one pixel (and at most
    // maxFootprint), so the kernel never falls between pixel centres. Where neither axis is
    // magnified by more than 10% and J turns by less than 3 degrees, that is within a tenth
    // of a pixel of the identity at the kernel's outer taps: the plain separable 4x4 of
    // eq. 5 is used, the common case between nearby frames, without the general loop.
    constexpr float kUnwarpedMagnification = 1.1f, kUnwarpedTurn = 0.05f;  // sin(3 degrees)
    const float a = options.kernelA;
    const float trace = J[0][0] + J[1][1],
                skew = J[0][1] - J[1][0];  // J's rotation: atan2(skew, trace)
    // |skew| > kUnwarpedTurn hypot(trace, skew), decided in double unless it is too close to
    // call, then as written (hypotf is a library call).
    const auto turnsTooMuch = [&] {
        const double bound =
            double(kUnwarpedTurn) * std::sqrt(double(trace) * trace + double(skew) * skew);
        const double sk = std::fabs(double(skew));
        if (sk > bound * (1.0 + 1e-5)) return true;
        if (sk < bound * (1.0 - 1e-5)) return false;
        return std::fabs(skew) > kUnwarpedTurn * std::hypot(trace, skew);
    };
    const bool rotates = !(trace > 0.0f) || turnsTooMuch() || glm::determinant(J) <= 0.0f;
    if (sigma.x <= kUnwarpedMagnification && !rotates) {
        const int bx = floorInt(pj.x - 0.5f) - 1, by = floorInt(pj.y - 0.5f) - 1;
        float wx[4], wy[4];
        for (int i = 0; i < 4; ++i) {
            wx[i] = keysCubic(pj.x - (float(bx + i) + 0.5f), a);
            wy[i] = keysCubic(pj.y - (float(by + i) + 0.5f), a);
        }
        if (bx >= 0 && by >= 0 && bx + 3 < w && by + 3 < h) {
            // Inside the image, without a branch per tap: a tap of (nearly) zero weight adds
            // exactly zero (the sums never hold -0, and unusable pixels hold zeros) and takes
            // no part in the id test, as in tap().
            float weights[16];
            for (int j = 0; j < 4; ++j)
                for (int i = 0; i < 4; ++i) {
                    const float weight = wx[i] * wy[j];
                    weights[4 * j + i] = std::fabs(weight) < 1e-4f ? 0.0f : weight;
                }
            uint32_t bad = 0;
            for (int j = 0; j < 4; ++j) {
                const size_t row = size_t(by + j) * w + size_t(bx);
                for (int i = 0; i < 4; ++i) {
                    const float weight = weights[4 * j + i];
                    const PackedFields& v = pred.packed[row + size_t(i)];
                    const uint32_t used = weight != 0.0f;
                    bad |= used & uint32_t(v.tapId != id);
                    moves &= used ? pair.tapMoves[row + size_t(i)] : uint8_t(0xff);
                    accumulate(v, weight);
                }
            }
            mismatch = bad != 0;
        } else {
            for (int j = 0; j < 4 && !mismatch; ++j) {
                const int cy = by + j;
                // At the image border the kernel is cut off and renormalised by its remaining
                // weight.
                if (cy < 0 || cy >= h) continue;
                for (int i = 0; i < 4 && !mismatch; ++i) {
                    const int cx = bx + i;
                    if (cx >= 0 && cx < w) tap(cx, cy, wx[i] * wy[j]);
                }
            }
        }
    } else {
        const Svd2 dec = svd(J);
        const glm::vec2 sig =
            glm::clamp(dec.sigma, glm::vec2(1.0f), glm::vec2(options.maxFootprint));
        const glm::mat2 K = dec.u * glm::mat2(sig.x, 0.0f, 0.0f, sig.y) * glm::transpose(dec.v);
        const glm::mat2 Kinv =
            dec.v * glm::mat2(1.0f / sig.x, 0.0f, 0.0f, 1.0f / sig.y) * glm::transpose(dec.u);
        // Every predictor pixel centre inside the parallelogram pj + u k1 + v k2, |u|, |v| < 2,
        // mapped back and weighted by H(u) H(v).
        const float ex = 2.0f * (std::fabs(K[0].x) + std::fabs(K[1].x));
        const float ey = 2.0f * (std::fabs(K[0].y) + std::fabs(K[1].y));
        const int x0 = std::max(0, ceilInt(pj.x - ex - 0.5f)),
                  x1 = std::min(w - 1, floorInt(pj.x + ex - 0.5f));
        const int y0 = std::max(0, ceilInt(pj.y - ey - 0.5f)),
                  y1 = std::min(h - 1, floorInt(pj.y + ey - 0.5f));
        // The columns of a row that can lie inside: |u| < 2 where u = c dx + b dy is
        // dx = (-b dy +- 2) / c, found with 0.5% to spare, far above float rounding (an axis
        // with c near 0 does not narrow the row). The exact test below decides each column.
        float bySlope[2], centreScale[2], halfWidth[2];
        bool narrows[2];
        for (int axis = 0; axis < 2; ++axis) {
            const float c = Kinv[0][axis];
            narrows[axis] = std::fabs(c) > 1e-3f;
            const float inv = narrows[axis] ? 1.0f / c : 0.0f;
            bySlope[axis] = Kinv[1][axis];
            centreScale[axis] = -inv;
            halfWidth[axis] = 2.01f * std::fabs(inv) + 0.01f;
        }
        for (int cy = y0; cy <= y1 && !mismatch; ++cy) {
            const float dy = float(cy) + 0.5f - pj.y;
            float lo = float(x0), hi = float(x1);
            for (int axis = 0; axis < 2; ++axis) {
                if (!narrows[axis]) continue;
                const float centre = bySlope[axis] * dy * centreScale[axis] + pj.x - 0.5f;
                lo = std::max(lo, centre - halfWidth[axis]);
                hi = std::min(hi, centre + halfWidth[axis]);
            }
            if (!(lo <= hi)) continue;
            const int cx0 = ceilInt(lo), cx1 = floorInt(hi);
            // Eight columns at a time: uv = Kinv (centre - pj) and H(u) H(v), each lane with the
            // scalar code's operations in its order, so the same floats.
            const float rowU = Kinv[1][0] * dy, rowV = Kinv[1][1] * dy;
            for (int c0 = cx0; c0 <= cx1 && !mismatch; c0 += 8) {
                const Float8 dx = (Float8{0, 1, 2, 3, 4, 5, 6, 7} + float(c0)) + 0.5f - pj.x;
                const Float8 u = Kinv[0][0] * dx + rowU, v = Kinv[0][1] * dx + rowV;
                Float8 hu, hv, au, av;
                keysCubic8(u, a, hu);
                keysCubic8(v, a, hv);
                abs8(u, au);
                abs8(v, av);
                const Float8 weights = hu * hv;
                const Int8 inside =
                    (au < 2.0f) & (av < 2.0f) & (Int8{0, 1, 2, 3, 4, 5, 6, 7} <= cx1 - c0);
                for (int i = 0; i < 8 && !mismatch; ++i)
                    if (inside[i]) tap(c0 + i, cy, weights[i]);
            }
        }
    }
    if (mismatch) {
        r.status = PredictStatus::IdMismatch;
        return r;
    }
    if (!(weightSum > 1e-3f)) {
        r.status = PredictStatus::Singular;
        return r;
    }
    const float inv = 1.0f / weightSum;
    for (int c = 0; c < 8; ++c) r.values[c] = acc0[c] * inv;
    for (int c = 0; c < kPackedFloats - 8; ++c) r.values[8 + c] = acc1[c] * inv;
    r.lightsMove = moves & kTapLightsMove;
    r.occludersMove = moves & kTapOccludersMove;
    r.mirroredMove = moves & kTapMirroredMove;
    r.status = PredictStatus::Accepted;
    return r;
}

PredictedFrame predictFrame(const PreparedFrame& current, const PreparedFrame& predictor,
                            const DenoiseOptions& options) {
    const Frame& f = current.frame;
    const PairPredictor pair(current, predictor);
    const CameraUnprojection camera(f.transforms);
    PredictedFrame out;
    out.status.resize(f.pixelCount());
    for (Image3& field : out.fields) field.assign(f.pixelCount(), glm::vec3(0.0f));
    for (int y = 0; y < f.height; ++y)
        for (int x = 0; x < f.width; ++x) {
            const size_t p = size_t(y) * f.width + x;
            const Prediction pr =
                predict(pixelPoint(current, camera, x, y), f.id[p], pair, options);
            out.status[p] = pr.status;
            for (int k = 0; k < kFieldCount; ++k)
                out.fields[k][p] =
                    glm::vec3(pr.values[3 * k], pr.values[3 * k + 1], pr.values[3 * k + 2]);
        }
    return out;
}

}  // namespace mcnr
