#include "predict.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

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
// Float vectors (GCC vector extensions): each clone of the functions below carries them in its
// own registers (AVX-512, AVX2/AVX, or several SSE ones), with the same operations per lane.
using Float8 = float __attribute__((vector_size(32)));
using Int8 = int32_t __attribute__((vector_size(32)));
using Double8 = double __attribute__((vector_size(64)));
using UInt8 = uint32_t __attribute__((vector_size(32)));
using Float4 = float __attribute__((vector_size(16)));
// The 16 packed floats of a tap: one AVX-512 register, two AVX or four SSE ones.
using Float16 = float __attribute__((vector_size(64)));
using Int16 = int32_t __attribute__((vector_size(64)));
using UInt4 = uint32_t __attribute__((vector_size(16)));
// A tap's 16 floats are summed as one 16-float vector where the processor has AVX-512, and as
// two 8-float halves elsewhere: without 512-bit registers GCC keeps a 16-float vector in
// memory, a load and a store per operation, while the halves stay in AVX2's registers (on Zen 4
// the halves cost more than the one vector). Each lane takes the same operations in the same
// order either way, so the bits are the same.
struct Halves {
    Float8 lo{}, hi{};
};
// Out-parameters rather than vector arguments and results, whose ABI differs with AVX.
// V is any of the float vectors above (its comparisons give the int vector of its size).
template <typename V>
inline void absV(const V& x, V& out) {
    using I = decltype(x < x);
    out = V(I(x) & 0x7fffffff);
}
// ceilInt() and floorInt() on every lane (the comparisons give -1 for true).
inline void ceilV(const Float8& x, Int8& out) {
    const Int8 i = __builtin_convertvector(x, Int8);
    out = i - (__builtin_convertvector(i, Float8) < x);
}
inline void floorV(const Float8& x, Int8& out) {
    const Int8 i = __builtin_convertvector(x, Int8);
    out = i + (__builtin_convertvector(i, Float8) > x);
}
// std::sqrt on every lane.
template <typename V>
inline void sqrtV(V& x) {
    for (int k = 0; k < int(sizeof x / sizeof x[0]); ++k) x[k] = std::sqrt(x[k]);
}
// The operations the kernels need on the 16 floats, for either form.
inline void load16(const void* from, Float16& v) {
    std::memcpy(&v, from, sizeof v);
}
inline void load16(const void* from, Halves& v) {
    std::memcpy(&v.lo, from, sizeof v.lo);
    std::memcpy(&v.hi, static_cast<const char*>(from) + sizeof v.lo, sizeof v.hi);
}
inline void store16(const Float16& v, void* to) {
    std::memcpy(to, &v, sizeof v);
}
inline void store16(const Halves& v, void* to) {
    std::memcpy(to, &v.lo, sizeof v.lo);
    std::memcpy(static_cast<char*>(to) + sizeof v.lo, &v.hi, sizeof v.hi);
}
// acc += w x
inline void addScaled(Float16& acc, float w, const Float16& x) {
    acc += w * x;
}
inline void addScaled(Halves& acc, float w, const Halves& x) {
    acc.lo += w * x.lo;
    acc.hi += w * x.hi;
}
// (w0 x0 + w1 x1) + (w2 x2 + w3 x3)
inline void rowSum(const Float4& w, const Float16 (&x)[4], Float16& out) {
    out = (w[0] * x[0] + w[1] * x[1]) + (w[2] * x[2] + w[3] * x[3]);
}
inline void rowSum(const Float4& w, const Halves (&x)[4], Halves& out) {
    out.lo = (w[0] * x[0].lo + w[1] * x[1].lo) + (w[2] * x[2].lo + w[3] * x[3].lo);
    out.hi = (w[0] * x[0].hi + w[1] * x[1].hi) + (w[2] * x[2].hi + w[3] * x[3].hi);
}
// (r0 + r1) + (r2 + r3)
inline void pairwiseSum(const Float16 (&r)[4], Float16& out) {
    out = (r[0] + r[1]) + (r[2] + r[3]);
}
inline void pairwiseSum(const Halves (&r)[4], Halves& out) {
    out.lo = (r[0].lo + r[1].lo) + (r[2].lo + r[3].lo);
    out.hi = (r[0].hi + r[1].hi) + (r[2].hi + r[3].hi);
}
inline void scaled(const Float16& v, float s, Float16& out) {
    out = v * s;
}
inline void scaled(const Halves& v, float s, Halves& out) {
    out.lo = v.lo * s;
    out.hi = v.hi * s;
}
// sum + v on the lanes where `mask` (16 int32s) is set, sum elsewhere.
inline void maskedAdd(Float16& sum, const Float16& v, const void* mask) {
    Int16 m;
    std::memcpy(&m, mask, sizeof m);
    sum = Float16((Int16(sum + v) & m) | (Int16(sum) & ~m));
}
inline void maskedAdd(Halves& sum, const Halves& v, const void* mask) {
    Int8 lo, hi;
    std::memcpy(&lo, mask, sizeof lo);
    std::memcpy(&hi, static_cast<const char*>(mask) + sizeof lo, sizeof hi);
    sum.lo = Float8((Int8(sum.lo + v.lo) & lo) | (Int8(sum.lo) & ~lo));
    sum.hi = Float8((Int8(sum.hi + v.hi) & hi) | (Int8(sum.hi) & ~hi));
}
// keysCubic() on every lane, the same operations per lane.
template <typename V>
inline void keysCubicV(const V& in, float a, V& out) {
    V x;
    absV(in, x);
    const V inner = ((a + 2.0f) * x - (a + 3.0f)) * x * x + 1.0f;
    const V outer = ((a * x - 5.0f * a) * x + 8.0f * a) * x - 4.0f * a;
    const V v = x < 1.0f ? inner : outer;
    out = x < 2.0f ? v : V{};
}
// S * X as glm computes it, (S0 x + S1 y) + (S2 z + S3 w), with the columns as vectors.
inline glm::vec4 toScreen(const glm::mat4& S, const glm::vec4& X) {
    Float4 c[4];
    std::memcpy(c, &S, sizeof c);
    const Float4 r = (c[0] * X.x + c[1] * X.y) + (c[2] * X.z + c[3] * X.w);
    glm::vec4 out;
    std::memcpy(&out, &r, sizeof out);
    return out;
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
    held.tapIds.resize(n);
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
                held.tapIds[p] = usable ? frame.id[p] : kUnusableId;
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
    if (id >= f.transforms.model.size() || cur.tapIds[p] == kUnusableId) return pt;
    const glm::vec3 d = camera.directionThroughCentre(x, y);
    const glm::vec3 d1 = camera.directionThroughCentre(x + 1, y);
    const glm::vec3 d2 = camera.directionThroughCentre(x, y + 1);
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
    tapKeys.assign(f.pixelCount() + kTapKeyPadding, tapKeyOf(kNoTapId));
    tbb::parallel_for(0, f.height, [&](int y) {
        for (size_t q = size_t(y) * f.width, end = q + size_t(f.width); q < end; ++q) {
            const uint32_t id = pred.tapIds[q];
            if (!m.hasId(id)) continue;  // no point has this id: the tap never passes the id test
            uint32_t bits = m.lightsMoveWith(id, f.lightMask[q]) ? kTapLightsMove : 0;
            const uint8_t flags = pred.setFlags[q];
            if (!(flags & kHasOccluders) || m.setMovesWith(id, f.occluders[q]))
                bits |= kTapOccludersMove;
            if (!(flags & kHasMirrored) || m.setMovesWith(id, f.mirrored[q]))
                bits |= kTapMirroredMove;
            tapKeys[q] = tapKeyOf(id) | bits;
        }
    });
}

PairLanes::PairLanes(std::span<const PairPredictor> pairs) {
    for (const PairPredictor& pair : pairs) ids = std::max(ids, pair.motion.worldToScreen.size());
    const size_t groups = (pairs.size() + kPairLanes - 1) / kPairLanes;
    matrices.resize(groups * ids);
    for (size_t k = 0; k < pairs.size(); ++k) {
        const PairMotion& m = pairs[k].motion;
        for (uint32_t id = 0; id < ids; ++id) {
            if (!m.hasId(id)) continue;
            Matrices& lane = matrices[k / kPairLanes * ids + id];
            lane.lanes |= 1u << (k % kPairLanes);
            for (int c = 0; c < 4; ++c)
                for (int r = 0; r < 4; ++r)
                    lane.screen[4 * c + r][k % kPairLanes] = m.worldToScreen[id][c][r];
        }
    }
}

namespace {
// Where a pixel's point lands in a predictor frame, and the local map J there (eq. 3, 6, 7).
struct Placement {
    glm::vec2 pj{0.0f};
    bool unwarped = true;  // J is near enough the identity for the plain 4x4
    // Where warped: the kernel K (J with each axis clamped) and the predictor pixels it can
    // reach, worked out from J's decomposition.
    struct Footprint {
        glm::mat2 Kinv{1.0f};
        int x0 = 0, x1 = -1, y0 = 0, y1 = -1;  // the bounding box of the parallelogram
        // The columns of a row that can lie inside: |u| < 2 where u = c dx + b dy is
        // dx = (-b dy +- 2) / c, found with 0.5% to spare, far above float rounding (an axis
        // with c near 0 does not narrow the row). The exact test of each column decides.
        bool narrows[2] = {false, false};
        float centreScale[2] = {0.0f, 0.0f}, halfWidth[2] = {0.0f, 0.0f};
    } footprint;
};

// The warped kernel's footprint: J's decomposition with each singular value clamped to
// [1, maxFootprint], so the kernel never falls between pixel centres.
Placement::Footprint warpedFootprint(const Svd2& dec, const glm::vec2& pj,
                                     const DenoiseOptions& options, int w, int h) {
    Placement::Footprint fp;
    const glm::vec2 sig = glm::clamp(dec.sigma, glm::vec2(1.0f), glm::vec2(options.maxFootprint));
    const glm::mat2 K = dec.u * glm::mat2(sig.x, 0.0f, 0.0f, sig.y) * glm::transpose(dec.v);
    fp.Kinv = dec.v * glm::mat2(1.0f / sig.x, 0.0f, 0.0f, 1.0f / sig.y) * glm::transpose(dec.u);
    // Every predictor pixel centre inside the parallelogram pj + u k1 + v k2, |u|, |v| < 2.
    const float ex = 2.0f * (std::fabs(K[0].x) + std::fabs(K[1].x));
    const float ey = 2.0f * (std::fabs(K[0].y) + std::fabs(K[1].y));
    fp.x0 = std::max(0, ceilInt(pj.x - ex - 0.5f));
    fp.x1 = std::min(w - 1, floorInt(pj.x + ex - 0.5f));
    fp.y0 = std::max(0, ceilInt(pj.y - ey - 0.5f));
    fp.y1 = std::min(h - 1, floorInt(pj.y + ey - 0.5f));
    for (int axis = 0; axis < 2; ++axis) {
        const float c = fp.Kinv[0][axis];
        fp.narrows[axis] = std::fabs(c) > 1e-3f;
        const float inv = fp.narrows[axis] ? 1.0f / c : 0.0f;
        fp.centreScale[axis] = -inv;
        fp.halfWidth[axis] = 2.01f * std::fabs(inv) + 0.01f;
    }
    return fp;
}

// The warped kernel is J with each axis clamped to at least one pixel (and at most
// maxFootprint), so the kernel never falls between pixel centres. Where neither axis is
// magnified by more than 10% and J turns by less than 3 degrees, that is within a tenth
// of a pixel of the identity at the kernel's outer taps: the plain separable 4x4 of
// eq. 5 is used, the common case between nearby frames, without the general loop.
constexpr float kUnwarpedMagnification = 1.1f, kUnwarpedTurn = 0.05f;  // sin(3 degrees)
// |skew| > kUnwarpedTurn hypot(trace, skew) as written (hypotf is a library call), for the
// cases the double test below finds too close to call.
inline bool turnsTooMuchExactly(float trace, float skew) {
    return std::fabs(skew) > kUnwarpedTurn * std::hypot(trace, skew);
}
bool isUnwarped(const glm::mat2& J, const glm::vec2& sigma) {
    const float trace = J[0][0] + J[1][1],
                skew = J[0][1] - J[1][0];  // J's rotation: atan2(skew, trace)
    // Decided in double unless it is too close to call.
    const auto turnsTooMuch = [&] {
        const double bound =
            double(kUnwarpedTurn) * std::sqrt(double(trace) * trace + double(skew) * skew);
        const double sk = std::fabs(double(skew));
        if (sk > bound * (1.0 + 1e-5)) return true;
        if (sk < bound * (1.0 - 1e-5)) return false;
        return turnsTooMuchExactly(trace, skew);
    };
    const bool rotates = !(trace > 0.0f) || turnsTooMuch() || glm::determinant(J) <= 0.0f;
    return sigma.x <= kUnwarpedMagnification && !rotates;
}

// The placement in one frame, or false with r.status saying why there is none.
__attribute__((always_inline)) inline bool place(const PixelPoint& point, uint32_t id,
                                                 const PairPredictor& pair,
                                                 const DenoiseOptions& options, Placement& pl,
                                                 Prediction& r) {
    const PairMotion& m = pair.motion;
    const PreparedFrame& pred = *pair.predictor;
    r.status = PredictStatus::Offscreen;
    if (!point.valid || !m.hasId(id)) return false;  // Offscreen: nothing to place
    const int w = pred.frame.width, h = pred.frame.height;
    const glm::vec4 s = toScreen(m.worldToScreen[id], point.X),
                    s1 = toScreen(m.worldToScreen[id], point.X1),
                    s2 = toScreen(m.worldToScreen[id], point.X2);
    if (!(s.w > 0.0f) || !(s1.w > 0.0f) || !(s2.w > 0.0f)) return false;  // behind the eye
    const glm::vec2 pj = glm::vec2(s) / s.w;
    if (!(pj.x >= 0.0f && pj.x < float(w) && pj.y >= 0.0f && pj.y < float(h))) return false;

    // J maps the current frame's pixel vectors to the predictor's (eq. 6, 7).
    const glm::mat2 J(glm::vec2(s1) / s1.w - pj, glm::vec2(s2) / s2.w - pj);
    const glm::vec2 sigma = singularValues(J);
    // M = J^-1 has a singular value above the threshold: the predictor holds only low
    // frequencies here and would blur the result.
    if (!(sigma.y >= 1.0f / options.svThreshold)) {
        r.status = PredictStatus::Singular;
        return false;
    }
    pl.pj = pj;
    pl.unwarped = isUnwarped(J, sigma);
    if (!pl.unwarped) pl.footprint = warpedFootprint(svd(J), pj, options, w, h);
    return true;
}

// The rest of one prediction once placed: the kernel, its id test and the sums. Inlined into
// the callers below so that each of their AVX clones carries it.
template <typename V>
__attribute__((always_inline)) inline void predictPlaced(const Placement& placement, uint32_t id,
                                                         const PairPredictor& pair,
                                                         const DenoiseOptions& options,
                                                         Prediction& r) {
    const PreparedFrame& pred = *pair.predictor;
    const int w = pred.frame.width, h = pred.frame.height;
    const glm::vec2 pj = placement.pj;

    // The weighted sum of the taps' 15 floats (and a zero) as one 16-float vector, or two halves
    // (V; GCC vector extensions: the auto-vectoriser does not see through the tap loop). Each
    // float is summed
    // on its own lane in an order fixed by the code, whichever instructions carry the lanes.
    static_assert(sizeof(PackedFields) == sizeof(Float16) && sizeof(Halves) == sizeof(Float16));
    V acc{};
    float weightSum = 0.0f;
    bool mismatch = false;
    const uint32_t* keys = pair.tapKeys.data();
    const uint32_t idKey = tapKeyOf(id);
    uint32_t moves = kTapMoveBits;
    auto accumulate = [&](const PackedFields& v, float weight) __attribute__((always_inline)) {
        V x;
        load16(&v, x);
        addScaled(acc, weight, x);
        weightSum += weight;
    };
    auto tap = [&](int cx, int cy, float weight) __attribute__((always_inline)) {
        // A tap of (nearly) zero weight contributes nothing to eq. 5, so its id does not matter
        // either: at a pixel centre only the centre tap of the 4x4 counts. 1e-4 allows for
        // float rounding of the predicted position; such a tap would add at most 0.01%.
        if (std::fabs(weight) < 1e-4f) return;
        const size_t q = size_t(cy) * w + cx;
        if ((keys[q] & ~kTapMoveBits) != idKey) {  // the transformation-number test (eq. 5)
            mismatch = true;
            return;
        }
        accumulate(pred.packed[q], weight);
        moves &= keys[q];
    };

    const float a = options.kernelA;
    if (placement.unwarped) {
        const int bx = floorInt(pj.x - 0.5f) - 1, by = floorInt(pj.y - 0.5f) - 1;
        // H at the four column and the four row offsets, as keysCubic() computes them.
        const Float8 offsets =
            Float8{pj.x, pj.x, pj.x, pj.x, pj.y, pj.y, pj.y, pj.y} -
            ((Float8{0, 1, 2, 3, 0, 1, 2, 3} + Float8{float(bx), float(bx), float(bx), float(bx),
                                                      float(by), float(by), float(by), float(by)}) +
             0.5f);
        Float8 h8;
        keysCubicV(offsets, a, h8);
        const Float4 wx = {h8[0], h8[1], h8[2], h8[3]};
        const float wy[4] = {h8[4], h8[5], h8[6], h8[7]};
        if (bx >= 0 && by >= 0 && bx + 3 < w && by + 3 < h) {
            // Inside the image, without a branch per tap: a tap of (nearly) zero weight adds
            // exactly zero (unusable pixels hold zeros) and takes no part in the id test, as in
            // tap(). The id test and the move bits of a row of four taps at once. The sums go
            // pairwise, within each row and then over the rows: a sum in tap order would be a
            // chain of 16 dependent additions, twice (values and weights), the longest wait of
            // the prediction.
            UInt4 bad{}, rowMoves = ~UInt4{};
            V rowSums[4];
            Float4 weightSums{};
            for (int j = 0; j < 4; ++j) {
                const size_t row = size_t(by + j) * w + size_t(bx);
                const Float4 product = wx * wy[j];
                const Float4 magnitude = Float4(UInt4(product) & 0x7fffffffu);
                const Float4 rowWeights = Float4(UInt4(product) & ~UInt4(magnitude < 1e-4f));
                const UInt4 used = UInt4(rowWeights != 0.0f);
                UInt4 rowKeys;
                std::memcpy(&rowKeys, keys + row, sizeof rowKeys);
                bad |= used & UInt4((rowKeys & ~kTapMoveBits) != idKey);
                rowMoves &= rowKeys | ~used;
                V x[4];
                for (int i = 0; i < 4; ++i) load16(&pred.packed[row + size_t(i)], x[i]);
                rowSum(rowWeights, x, rowSums[j]);
                weightSums += rowWeights;  // by column
            }
            pairwiseSum(rowSums, acc);
            weightSum = (weightSums[0] + weightSums[1]) + (weightSums[2] + weightSums[3]);
            mismatch = (bad[0] | bad[1] | bad[2] | bad[3]) != 0;
            moves &= rowMoves[0] & rowMoves[1] & rowMoves[2] & rowMoves[3];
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
        const Placement::Footprint& fp = placement.footprint;
        const glm::mat2& Kinv = fp.Kinv;
        const int x0 = fp.x0, x1 = fp.x1, y0 = fp.y0, y1 = fp.y1;
        // Branch-free over the candidates, as in the interior 4x4 above: a tap outside the
        // parallelogram or of (nearly) zero weight adds exactly zero and takes no part in the
        // id test, so the sums are those of tap() in the same order.
        UInt8 bad{}, laneMoves = ~UInt8{};
        const float k00 = Kinv[0][0], k01 = Kinv[0][1];
        // Each row's columns, eight rows at a time, with the scalar operations on every lane:
        // dy = (cy + 0.5) - pj.y, lo = max(lo, centre - half width), hi = min(hi, centre + half
        // width) per narrowing axis, then ceil(lo) and floor(hi).
        alignas(32) float rowDy[8];
        alignas(32) int32_t rowFirst[8], rowLast[8];
        for (int cy = y0; cy <= y1; ++cy) {
            const int rowLane = (cy - y0) % 8;
            if (rowLane == 0) {
                const Float8 dyV = (Float8{0, 1, 2, 3, 4, 5, 6, 7} + float(cy)) + 0.5f - pj.y;
                Float8 lo = Float8{} + float(x0), hi = Float8{} + float(x1);
                for (int axis = 0; axis < 2; ++axis) {
                    if (!fp.narrows[axis]) continue;
                    const Float8 centre = Kinv[1][axis] * dyV * fp.centreScale[axis] + pj.x - 0.5f;
                    const Float8 low = centre - fp.halfWidth[axis],
                                 high = centre + fp.halfWidth[axis];
                    lo = lo < low ? low : lo;    // std::max(lo, low)
                    hi = high < hi ? high : hi;  // std::min(hi, high)
                }
                Int8 first, last;
                ceilV(lo, first);
                floorV(hi, last);
                last = lo <= hi ? last : first - 1;  // an empty row gets first > last
                std::memcpy(rowDy, &dyV, sizeof rowDy);
                std::memcpy(rowFirst, &first, sizeof rowFirst);
                std::memcpy(rowLast, &last, sizeof rowLast);
            }
            const float dy = rowDy[rowLane];
            const int cx0 = rowFirst[rowLane], cx1 = rowLast[rowLane];
            // Eight columns at a time: uv = Kinv (centre - pj) and H(u) H(v), each lane with the
            // scalar code's operations in its order, so the same floats.
            const float rowU = Kinv[1][0] * dy, rowV = Kinv[1][1] * dy;
            const size_t row = size_t(cy) * w;
            for (int c0 = cx0; c0 <= cx1; c0 += 8) {
                const Float8 dx = (Float8{0, 1, 2, 3, 4, 5, 6, 7} + float(c0)) + 0.5f - pj.x;
                Float8 weights;
                Int8 inside;  // |u| < 2 and |v| < 2
                if constexpr (std::is_same_v<V, Float16>) {
                    // u in the low eight lanes, v in the high eight: one AVX-512 pass for both.
                    const Float16 kinvRow0 = {k00, k00, k00, k00, k00, k00, k00, k00,
                                              k01, k01, k01, k01, k01, k01, k01, k01},
                                  rowUV = {rowU, rowU, rowU, rowU, rowU, rowU, rowU, rowU,
                                           rowV, rowV, rowV, rowV, rowV, rowV, rowV, rowV};
                    const Float16 uv =
                        kinvRow0 * __builtin_shufflevector(dx, dx, 0, 1, 2, 3, 4, 5, 6, 7, 0, 1, 2,
                                                           3, 4, 5, 6, 7) +
                        rowUV;
                    Float16 huv, auv;
                    keysCubicV(uv, a, huv);
                    absV(uv, auv);
                    const Int16 inUV = auv < 2.0f;
                    weights = __builtin_shufflevector(huv, huv, 0, 1, 2, 3, 4, 5, 6, 7) *
                              __builtin_shufflevector(huv, huv, 8, 9, 10, 11, 12, 13, 14, 15);
                    inside = __builtin_shufflevector(inUV, inUV, 0, 1, 2, 3, 4, 5, 6, 7) &
                             __builtin_shufflevector(inUV, inUV, 8, 9, 10, 11, 12, 13, 14, 15);
                } else {
                    const Float8 u = k00 * dx + rowU, v = k01 * dx + rowV;
                    Float8 hu, hv, au, av;
                    keysCubicV(u, a, hu);
                    keysCubicV(v, a, hv);
                    absV(u, au);
                    absV(v, av);
                    weights = hu * hv;
                    inside = (au < 2.0f) & (av < 2.0f);
                }
                Float8 absWeights;
                absV(weights, absWeights);
                const Int8 used =
                    inside & !(absWeights < 1e-4f) & (Int8{0, 1, 2, 3, 4, 5, 6, 7} <= cx1 - c0);
                alignas(32) float laneWeights[8];
                const Float8 usedWeights = Float8(Int8(weights) & used);
                std::memcpy(laneWeights, &usedWeights, sizeof laneWeights);
                UInt8 laneKeys;  // may read into the padding past the last pixel
                static_assert(sizeof laneKeys / sizeof(uint32_t) <= PairPredictor::kTapKeyPadding);
                std::memcpy(&laneKeys, keys + row + size_t(c0), sizeof laneKeys);
                bad |= UInt8(used) & UInt8((laneKeys & ~kTapMoveBits) != idKey);
                laneMoves &= laneKeys | ~UInt8(used);
                const int lanes = std::min(8, cx1 - c0 + 1);
                for (int i = 0; i < lanes; ++i)
                    accumulate(pred.packed[row + size_t(c0 + i)], laneWeights[i]);
            }
        }
        uint32_t anyBad = 0;
        for (int i = 0; i < 8; ++i) {
            anyBad |= bad[i];
            moves &= laneMoves[i];
        }
        mismatch = anyBad != 0;
    }
    if (mismatch) {
        r.status = PredictStatus::IdMismatch;
        return;
    }
    if (!(weightSum > 1e-3f)) {
        r.status = PredictStatus::Singular;
        return;
    }
    const float inv = 1.0f / weightSum;
    V values;
    scaled(acc, inv, values);
    store16(values, r.values.v.data());
    r.lightsMove = moves & kTapLightsMove;
    r.occludersMove = moves & kTapOccludersMove;
    r.mirroredMove = moves & kTapMirroredMove;
    r.status = PredictStatus::Accepted;
}

// What placeLanes() finds, by lane.
struct LanePlacements {
    alignas(32) float pjx[kPairLanes], pjy[kPairLanes];
    alignas(32) int32_t status[kPairLanes];  // kPlaced, or the PredictStatus of no placement
    alignas(32) int32_t unwarped[kPairLanes];
    // warpedFootprint(svd(J)): Kinv's columns, the box and the row narrowing per axis.
    alignas(32) float k00[kPairLanes], k01[kPairLanes], k10[kPairLanes], k11[kPairLanes];
    alignas(32) int32_t x0[kPairLanes], x1[kPairLanes], y0[kPairLanes], y1[kPairLanes];
    alignas(32) int32_t narrows0[kPairLanes], narrows1[kPairLanes];
    alignas(32) float centreScale0[kPairLanes], centreScale1[kPairLanes];
    alignas(32) float halfWidth0[kPairLanes], halfWidth1[kPairLanes];

    Placement placement(size_t k) const {
        Placement p;
        p.pj = {pjx[k], pjy[k]};
        p.unwarped = unwarped[k] != 0;
        if (!p.unwarped) {
            Placement::Footprint& fp = p.footprint;
            fp.Kinv = glm::mat2(k00[k], k01[k], k10[k], k11[k]);
            fp.x0 = x0[k];
            fp.x1 = x1[k];
            fp.y0 = y0[k];
            fp.y1 = y1[k];
            fp.narrows[0] = narrows0[k] != 0;
            fp.narrows[1] = narrows1[k] != 0;
            fp.centreScale[0] = centreScale0[k];
            fp.centreScale[1] = centreScale1[k];
            fp.halfWidth[0] = halfWidth0[k];
            fp.halfWidth[1] = halfWidth1[k];
        }
        return p;
    }
};
constexpr int32_t kPlaced = -1;

// place() for a group of pairs, one per lane, with place()'s operations on each lane (so the
// same floats): the long chain of divisions and square roots runs once for eight frames.
__attribute__((always_inline)) inline void placeLanes(const PixelPoint& point,
                                                      const PairLanes::Matrices* matrices, int w,
                                                      int h, const DenoiseOptions& options,
                                                      LanePlacements& out) {
    const uint32_t known = point.valid && matrices ? matrices->lanes : 0;
    if (known == 0) {
        std::fill(std::begin(out.status), std::end(out.status), int32_t(PredictStatus::Offscreen));
        return;
    }
    Float8 c[16];
    std::memcpy(c, matrices->screen, sizeof c);
    // toScreen() on every lane: row r of S X is (S0r x + S1r y) + (S2r z + S3r w).
    auto screen = [&](const glm::vec4& X, Float8(&s)[4]) __attribute__((always_inline)) {
        for (int r = 0; r < 4; ++r)
            s[r] = (c[r] * X.x + c[4 + r] * X.y) + (c[8 + r] * X.z + c[12 + r] * X.w);
    };
    Float8 s[4], s1[4], s2[4];
    screen(point.X, s);
    screen(point.X1, s1);
    screen(point.X2, s2);
    const Int8 front = (s[3] > 0.0f) & (s1[3] > 0.0f) & (s2[3] > 0.0f);
    const Float8 pjx = s[0] / s[3], pjy = s[1] / s[3];
    const Int8 onScreen = (pjx >= 0.0f) & (pjx < float(w)) & (pjy >= 0.0f) & (pjy < float(h));
    const Float8 j00 = s1[0] / s1[3] - pjx, j01 = s1[1] / s1[3] - pjy;
    const Float8 j10 = s2[0] / s2[3] - pjx, j11 = s2[1] / s2[3] - pjy;
    // singularValues(J), with B = J^T J.
    const Float8 b11 = j00 * j00 + j01 * j01, b22 = j10 * j10 + j11 * j11,
                 b12 = j00 * j10 + j01 * j11;
    Float8 root = (b11 - b22) * (b11 - b22) + 4.0f * b12 * b12;
    sqrtV(root);
    Float8 l1 = 0.5f * (b11 + b22 + root), l2 = 0.5f * (b11 + b22 - root);
    l2 = 0.0f < l2 ? l2 : Float8{};  // std::max(0.0f, l2)
    sqrtV(l1);
    sqrtV(l2);
    const Int8 sharp = l2 >= 1.0f / options.svThreshold;
    const Int8 knownLanes = (Int8{1, 2, 4, 8, 16, 32, 64, 128} & int32_t(known)) != 0;
    const Int8 status =
        !(knownLanes & front & onScreen)
            ? Int8{} + int32_t(PredictStatus::Offscreen)
            : (!sharp ? Int8{} + int32_t(PredictStatus::Singular) : Int8{} + kPlaced);
    std::memcpy(out.status, &status, sizeof status);
    std::memcpy(out.pjx, &pjx, sizeof pjx);
    std::memcpy(out.pjy, &pjy, sizeof pjy);

    // isUnwarped() on every lane.
    const Float8 trace = j00 + j11, skew = j01 - j10;
    const Double8 traceD = __builtin_convertvector(trace, Double8),
                  skewD = __builtin_convertvector(skew, Double8);
    Double8 bound = traceD * traceD + skewD * skewD;
    sqrtV(bound);
    bound = double(kUnwarpedTurn) * bound;
    const Double8 sk = skewD < 0.0 ? -skewD : skewD;
    Int8 turns = __builtin_convertvector(sk > bound * (1.0 + 1e-5), Int8);
    const Int8 straight = __builtin_convertvector(sk < bound * (1.0 - 1e-5), Int8);
    for (int k = 0; k < 8; ++k)  // a lane with no placement has no use for the answer
        if (!turns[k] && !straight[k] && status[k] == kPlaced)
            turns[k] = turnsTooMuchExactly(trace[k], skew[k]) ? -1 : 0;
    const Float8 det = j00 * j11 - j10 * j01;
    const Int8 rotates = (trace > 0.0f ? Int8{} : Int8{} - 1) | turns | (det <= 0.0f);
    const Int8 unwarped = (l1 <= kUnwarpedMagnification) & !rotates;
    std::memcpy(out.unwarped, &unwarped, sizeof unwarped);
    const Int8 warped = (status == kPlaced) & !unwarped;
    bool anyWarped = false;
    for (int k = 0; k < 8; ++k) anyWarped |= warped[k] != 0;
    if (!anyWarped) return;

    // svd(J) on every lane (kernel.h): V from B's eigenvectors by the half-angle formulas.
    const Float8 X = b11 - b22, Y = 2.0f * b12;
    Float8 r2 = X * X + Y * Y;
    sqrtV(r2);
    const Float8 cos2 = r2 > 0.0f ? X / r2 : Float8{} + 1.0f;
    Float8 cs = 0.5f * (1.0f + cos2), sn = 0.5f * (1.0f - cos2);
    cs = 0.0f < cs ? cs : Float8{};
    sn = 0.0f < sn ? sn : Float8{};
    sqrtV(cs);
    sqrtV(sn);
    sn = Float8((Int8(sn) & 0x7fffffff) | (Int8(Y) & int32_t(0x80000000u)));  // copysign
    const Float8 av00 = j00 * cs + j10 * sn, av01 = j01 * cs + j11 * sn;
    const Float8 av10 = j00 * -sn + j10 * cs, av11 = j01 * -sn + j11 * cs;
    Float8 sx = av00 * av00 + av01 * av01, sy = av10 * av10 + av11 * av11;
    sqrtV(sx);
    sqrtV(sy);
    const Int8 hasX = sx > 1e-20f, hasY = sy > 1e-20f;
    const Float8 u0x = hasX ? av00 / sx : Float8{} + 1.0f, u0y = hasX ? av01 / sx : Float8{};
    const Float8 u1x = hasY ? av10 / sy : -u0y, u1y = hasY ? av11 / sy : u0x;
    const Int8 swap = sy > sx;  // order the values, swapping V's columns with them
    const Float8 u00 = swap ? u1x : u0x, u01 = swap ? u1y : u0y;
    const Float8 u10 = swap ? u0x : u1x, u11 = swap ? u0y : u1y;
    const Float8 v00 = swap ? -sn : cs, v01 = swap ? cs : sn;
    const Float8 v10 = swap ? cs : -sn, v11 = swap ? sn : cs;
    const Float8 sigmaX = swap ? sy : sx, sigmaY = swap ? sx : sy;

    // warpedFootprint() on every lane, glm's matrix products written out in its order:
    // (A B)[c][r] = A[0][r] B[c][0] + A[1][r] B[c][1], with the diagonal's zeros multiplied.
    auto clampV = [&](const Float8& x, Float8& out) {  // glm::clamp: min(max(x, 1), maxFootprint)
        const Float8 lower = x < 1.0f ? Float8{} + 1.0f : x;
        out = options.maxFootprint < lower ? Float8{} + options.maxFootprint : lower;
    };
    Float8 sigX, sigY;
    clampV(sigmaX, sigX);
    clampV(sigmaY, sigY);
    const Float8 ud00 = u00 * sigX + u10 * 0.0f, ud01 = u01 * sigX + u11 * 0.0f;
    const Float8 ud10 = u00 * 0.0f + u10 * sigY, ud11 = u01 * 0.0f + u11 * sigY;
    const Float8 K00 = ud00 * v00 + ud10 * v10, K01 = ud01 * v00 + ud11 * v10;
    const Float8 K10 = ud00 * v01 + ud10 * v11, K11 = ud01 * v01 + ud11 * v11;
    const Float8 invX = 1.0f / sigX, invY = 1.0f / sigY;
    const Float8 vd00 = v00 * invX + v10 * 0.0f, vd01 = v01 * invX + v11 * 0.0f;
    const Float8 vd10 = v00 * 0.0f + v10 * invY, vd11 = v01 * 0.0f + v11 * invY;
    const Float8 ki00 = vd00 * u00 + vd10 * u10, ki01 = vd01 * u00 + vd11 * u10;
    const Float8 ki10 = vd00 * u01 + vd10 * u11, ki11 = vd01 * u01 + vd11 * u11;
    Float8 aK00, aK01, aK10, aK11;
    absV(K00, aK00);
    absV(K01, aK01);
    absV(K10, aK10);
    absV(K11, aK11);
    const Float8 ex = 2.0f * (aK00 + aK10), ey = 2.0f * (aK01 + aK11);
    Int8 bx0, bx1, by0, by1;
    ceilV(pjx - ex - 0.5f, bx0);
    floorV(pjx + ex - 0.5f, bx1);
    ceilV(pjy - ey - 0.5f, by0);
    floorV(pjy + ey - 0.5f, by1);
    const Int8 fx0 = 0 < bx0 ? bx0 : Int8{}, fy0 = 0 < by0 ? by0 : Int8{};
    const Int8 fx1 = bx1 < w - 1 ? bx1 : Int8{} + (w - 1),
               fy1 = by1 < h - 1 ? by1 : Int8{} + (h - 1);
    auto narrowing = [](const Float8& c, Int8& narrows, Float8& centreScale, Float8& halfWidth) {
        Float8 ac;
        absV(c, ac);
        narrows = ac > 1e-3f;
        const Float8 inv = narrows ? 1.0f / c : Float8{};
        centreScale = -inv;
        Float8 aInv;
        absV(inv, aInv);
        halfWidth = 2.01f * aInv + 0.01f;
    };
    Int8 n0, n1;
    Float8 cs0, cs1, hw0, hw1;
    narrowing(ki00, n0, cs0, hw0);
    narrowing(ki01, n1, cs1, hw1);
    const Float8 floats[8] = {ki00, ki01, ki10, ki11, cs0, cs1, hw0, hw1};
    float* floatTargets[8] = {out.k00,          out.k01,          out.k10,        out.k11,
                              out.centreScale0, out.centreScale1, out.halfWidth0, out.halfWidth1};
    for (int i = 0; i < 8; ++i) std::memcpy(floatTargets[i], &floats[i], sizeof floats[i]);
    const Int8 ints[6] = {fx0, fx1, fy0, fy1, n0, n1};
    int32_t* intTargets[6] = {out.x0, out.x1, out.y0, out.y1, out.narrows0, out.narrows1};
    for (int i = 0; i < 6; ++i) std::memcpy(intTargets[i], &ints[i], sizeof ints[i]);
}

// Pair k's prediction, placing the pixel in pairs k to k + 7 on the lanes when k starts a group.
template <typename V>
__attribute__((always_inline)) inline void predictFromLanes(const PixelPoint& point, uint32_t id,
                                                            std::span<const PairPredictor> pairs,
                                                            size_t k, const PairLanes& lanes, int w,
                                                            int h, const DenoiseOptions& options,
                                                            LanePlacements& placed,
                                                            Prediction& pr) {
    const size_t lane = k % kPairLanes;
    if (lane == 0) placeLanes(point, lanes.find(k / kPairLanes, id), w, h, options, placed);
    if (placed.status[lane] == kPlaced)
        predictPlaced<V>(placed.placement(lane), id, pairs[k], options, pr);
    else
        pr.status = PredictStatus(placed.status[lane]);
}
}  // namespace

__attribute__((target_clones("avx512f", "avx2", "avx", "default"))) void predictPixel(
    const PreparedFrame& current, const PixelPoint& point, size_t pixel,
    std::span<const PairPredictor> pairs, const PairLanes& lanes, const DenoiseOptions& options,
    std::span<Prediction> out) {
    LanePlacements placed;
    for (size_t k = 0; k < pairs.size(); ++k)
        predictFromLanes<Float16>(point, current.frame.id[pixel], pairs, k, lanes,
                                  current.frame.width, current.frame.height, options, placed,
                                  out[k]);
}

// With AVX where the processor has it: the same operations on 8 lanes at once, so the same
// result (no FMA: multiply and add stay separately rounded).
__attribute__((target_clones("avx512f", "avx2", "avx", "default"))) Prediction predict(
    const PixelPoint& point, uint32_t id, const PairPredictor& pair,
    const DenoiseOptions& options) {
    Prediction r;
    Placement placement;
    if (place(point, id, pair, options, placement, r))
        predictPlaced<Float16>(placement, id, pair, options, r);
    return r;
}

namespace {
// Lane masks of the packed floats by the set of fields they belong to (bit k: field k).
struct FieldLaneMasks {
    Int16 lanes[1 << kFieldCount];
    FieldLaneMasks() {
        for (int set = 0; set < (1 << kFieldCount); ++set)
            for (int lane = 0; lane < 16; ++lane)
                lanes[set][lane] = lane < kPackedFloats && (set >> (lane / 3) & 1) ? -1 : 0;
    }
};
const FieldLaneMasks kFieldLanes;
// A set of fields as one byte per field (byte k: 1 if field k is in the set), so per-field
// counts add up as the bytes of one integer (a window holds at most 255 frames).
struct FieldBytes {
    uint64_t bytes[1 << kFieldCount];
    FieldBytes() {
        for (int set = 0; set < (1 << kFieldCount); ++set) {
            bytes[set] = 0;
            for (int k = 0; k < kFieldCount; ++k)
                if (set >> k & 1) bytes[set] |= uint64_t(1) << (8 * k);
        }
    }
};
const FieldBytes kFieldBytes;

template <typename V>
__attribute__((always_inline)) inline void sumPredictionsWith(const PreparedFrame& current,
                                                              const PixelPoint& point, size_t pixel,
                                                              std::span<const PairPredictor> pairs,
                                                              const PairLanes& lanes,
                                                              const DenoiseOptions& options,
                                                              PixelSums& out) {
    const Frame& f = current.frame;
    const uint32_t id = f.id[pixel];
    // The pixel's own values: as rendered for the "absent" test, with the spatially filtered
    // shadow as the first term of the sums.
    alignas(64) float own[16] = {};
    for (int k = 0; k < kFieldCount; ++k)
        for (int c = 0; c < 3; ++c) own[3 * k + c] = f.fields[k][pixel][c];
    unsigned ownZero = 0;  // bit k: field k is zero here
    for (int k = 0; k < kFieldCount; ++k)
        if (f.fields[k][pixel] == glm::vec3(0.0f)) ownZero |= 1u << k;
    for (int c = 0; c < 3; ++c) own[3 * int(Field::Shadow) + c] = current.filteredShadow[pixel][c];
    V sum;
    load16(own, sum);

    uint64_t counts = kFieldBytes.bytes[(1u << kFieldCount) - 1], unpredictable = 0;
    out = PixelSums{};
    Prediction pr;
    LanePlacements placed;
    for (size_t k = 0; k < pairs.size(); ++k) {
        const PairPredictor& pair = pairs[k];
        predictFromLanes<V>(point, id, pairs, k, lanes, f.width, f.height, options, placed, pr);
        if (pr.status != PredictStatus::Accepted) {
            out.offscreen += pr.status == PredictStatus::Offscreen;
            out.idMismatch += pr.status == PredictStatus::IdMismatch;
            out.singular += pr.status == PredictStatus::Singular;
            continue;
        }
        const PairMotion& m = pair.motion;
        // rbm-predictability of each field between frames i and j (docs/algorithm.md §2). The
        // lights that lit the point in either frame must move with it.
        const bool lightsMove = pr.lightsMove && m.lightsMoveWith(id, f.lightMask[pixel]);
        const bool eyeMoves = m.eyeMovesWith(id);
        unsigned take = 1u << int(Field::Albedo) | 1u << int(Field::Emission);
        if (lightsMove && pr.occludersMove && m.setMovesWith(id, f.occluders[pixel]))
            take |= 1u << int(Field::Shadow);
        if (lightsMove && eyeMoves) take |= 1u << int(Field::Spot);
        if (eyeMoves && m.allLightsMoveWith(id) && pr.mirroredMove &&
            m.setMovesWith(id, f.mirrored[pixel]))
            take |= 1u << int(Field::Reflection);
        // A field absent here and in the prediction averages to zero either way.
        for (unsigned absent = ownZero & ~take; absent; absent &= absent - 1) {
            const int k = __builtin_ctz(absent), l = 3 * k;
            if (pr.values[l] == 0.0f && pr.values[l + 1] == 0.0f && pr.values[l + 2] == 0.0f)
                take |= 1u << k;
        }
        V v;
        load16(pr.values.v.data(), v);
        maskedAdd(sum, v, &kFieldLanes.lanes[take]);
        counts += kFieldBytes.bytes[take];
        unpredictable += kFieldBytes.bytes[~take & ((1u << kFieldCount) - 1)];
    }
    for (int k = 0; k < kFieldCount; ++k) {
        out.count[size_t(k)] = int(counts >> (8 * k) & 0xff);
        out.unpredictable[size_t(k)] = int(unpredictable >> (8 * k) & 0xff);
    }
    alignas(64) float sums[16];
    store16(sum, sums);
    for (int k = 0; k < kFieldCount; ++k)
        out.sum[size_t(k)] = glm::vec3(sums[3 * k], sums[3 * k + 1], sums[3 * k + 2]);
}

__attribute__((target("avx512f"))) void sumPredictionsAvx512(const PreparedFrame& current,
                                                             const PixelPoint& point, size_t pixel,
                                                             std::span<const PairPredictor> pairs,
                                                             const PairLanes& lanes,
                                                             const DenoiseOptions& options,
                                                             PixelSums& out) {
    sumPredictionsWith<Float16>(current, point, pixel, pairs, lanes, options, out);
}
}  // namespace

__attribute__((target_clones("avx2", "avx", "default"))) void sumPredictionsWithoutAvx512(
    const PreparedFrame& current, const PixelPoint& point, size_t pixel,
    std::span<const PairPredictor> pairs, const PairLanes& lanes, const DenoiseOptions& options,
    PixelSums& out) {
    sumPredictionsWith<Halves>(current, point, pixel, pairs, lanes, options, out);
}

void sumPredictions(const PreparedFrame& current, const PixelPoint& point, size_t pixel,
                    std::span<const PairPredictor> pairs, const PairLanes& lanes,
                    const DenoiseOptions& options, PixelSums& out) {
    static const bool avx512 = __builtin_cpu_supports("avx512f");
    if (avx512)
        sumPredictionsAvx512(current, point, pixel, pairs, lanes, options, out);
    else
        sumPredictionsWithoutAvx512(current, point, pixel, pairs, lanes, options, out);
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
