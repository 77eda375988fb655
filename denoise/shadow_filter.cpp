#include "shadow_filter.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

namespace mcnr {
namespace {

// max(a/b, b/a) < ratio, written without dividing by zero; for a float or for vector lanes
// (& and | rather than && and ||, which vectors do not have; an out-parameter rather than a
// vector result, whose ABI differs with AVX).
template <typename V, typename Mask>
inline void similarIntensity(const V& a, const V& b, float ratio, Mask& similar) {
    similar =
        ((a == 0.0f) & (b == 0.0f)) | ((a > 0.0f) & (b > 0.0f) & (a < ratio * b) & (b < ratio * a));
}

// One pixel, any radius, any position: the filter as documented, neighbours in row order.
glm::vec3 filterPixel(const Frame& frame, const ShadowFilterOptions& o, int x, int y) {
    const Image3& shadow = frame.field(Field::Shadow);
    const int w = frame.width, h = frame.height;
    const size_t p = size_t(y) * w + x;
    const glm::vec3 centre = shadow[p];
    const float a = centre.x + centre.y + centre.z;
    if (!std::isfinite(a)) return centre;
    // The centre always counts, whatever its sign.
    glm::vec3 sum = centre;
    int count = 1;
    for (int dy = -o.radius; dy <= o.radius; ++dy) {
        const int yy = y + dy;
        if (yy < 0 || yy >= h) continue;
        for (int dx = -o.radius; dx <= o.radius; ++dx) {
            const int xx = x + dx;
            if (xx < 0 || xx >= w || (dx == 0 && dy == 0)) continue;
            const size_t q = size_t(yy) * w + xx;
            if (frame.id[q] != frame.id[p]) continue;
            const glm::vec3 n = shadow[q];
            bool similar;
            similarIntensity(a, n.x + n.y + n.z, o.ratio, similar);
            if (!similar) continue;
            sum += n;
            ++count;
        }
    }
    return sum / float(count);
}

using Float8 = float __attribute__((vector_size(32)));
using Int8 = int32_t __attribute__((vector_size(32)));
constexpr int kLanes = 8;

// The shadow field as planes: each channel and the intensity (x + y) + z, as filterPixel()
// sums it.
struct ShadowPlanes {
    std::vector<float> channel[3], intensity;
};

// Eight interior pixels of a row (x .. x + 7, all with a full 3x3 neighbourhood) at once, one
// per lane, with filterPixel()'s operations on each lane: a neighbour that is not averaged in
// adds -0, which leaves every float as it was, so the sums are the same in the same order.
__attribute__((target_clones("avx512f", "avx2", "default"))) void filterEight3x3(
    const Frame& frame, const ShadowPlanes& planes, float ratio, int x, int y, glm::vec3* out) {
    const int w = frame.width;
    const size_t p = size_t(y) * w + x;
    auto load = [](const auto* from, auto& v) { std::memcpy(&v, from, sizeof v); };
    Float8 a, sum[3];
    Int8 id;
    load(planes.intensity.data() + p, a);
    for (int c = 0; c < 3; ++c) load(planes.channel[c].data() + p, sum[c]);
    load(frame.id.data() + p, id);
    const Float8 absA = Float8(Int8(a) & 0x7fffffff);
    const Int8 finite = absA <= 3.40282347e38f;  // false for inf and NaN
    const Float8 kMinusZero = {-0.0f, -0.0f, -0.0f, -0.0f, -0.0f, -0.0f, -0.0f, -0.0f};
    Int8 count = Int8{} + 1;
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
            if (dx == 0 && dy == 0) continue;
            const size_t q = size_t(ptrdiff_t(p) + ptrdiff_t(dy) * w + dx);
            Float8 b;
            Int8 qid;
            load(planes.intensity.data() + q, b);
            load(frame.id.data() + q, qid);
            Int8 similar;
            similarIntensity(a, b, ratio, similar);
            similar &= qid == id;
            for (int c = 0; c < 3; ++c) {
                Float8 n;
                load(planes.channel[c].data() + q, n);
                sum[c] = sum[c] + (similar ? n : kMinusZero);
            }
            count -= similar;  // similar is -1 where true
        }
    const Float8 divisor = __builtin_convertvector(count, Float8);
    for (int c = 0; c < 3; ++c) sum[c] = sum[c] / divisor;
    // A pixel of non-finite intensity keeps its own value.
    const Image3& shadow = frame.field(Field::Shadow);
    for (int k = 0; k < kLanes; ++k)
        out[k] = finite[k] ? glm::vec3(sum[0][k], sum[1][k], sum[2][k]) : shadow[p + size_t(k)];
}

// Moves each pixel of `filtered` back towards the frame's own shadow where its squared
// change, averaged over the same-id 3x3, is more than `guard` times the noise variance (the
// frame's shadow variance averaged the same way).
void guardShadowFilter(const Frame& frame, float guard, Image3& filtered) {
    const Image3& shadow = frame.field(Field::Shadow);
    const std::vector<float>& variance = frame.fieldVariance[size_t(Field::Shadow)];
    const int w = frame.width, h = frame.height;
    std::vector<float> change(frame.pixelCount());
    for (size_t p = 0; p < change.size(); ++p) {
        const glm::vec3 d = filtered[p] - shadow[p];
        change[p] = glm::dot(d, d);
    }
    tbb::parallel_for(0, h, [&](int y) {
        for (int x = 0; x < w; ++x) {
            const size_t p = size_t(y) * w + x;
            // Both the squared change and the variance over the same-id 3x3: one pixel's
            // change is mostly its own noise (a shadow's channels move together, so it is
            // one degree of freedom, not three), and its variance comes from a few samples.
            // The blur of a penumbra is smooth across the 3x3; the noise is not.
            float v = 0.0f, d2 = 0.0f;
            int n = 0;
            for (int j = std::max(0, y - 1); j <= std::min(h - 1, y + 1); ++j)
                for (int i = std::max(0, x - 1); i <= std::min(w - 1, x + 1); ++i) {
                    const size_t q = size_t(j) * w + i;
                    if (frame.id[q] != frame.id[p]) continue;
                    v += variance[q];
                    d2 += change[q];
                    ++n;
                }
            const float excess = (d2 - guard * v) / float(n);
            // The filter's error is its bias (the excess) and its noise (at most v): the
            // least-error mix of it and the pixel's own value, written in place (the
            // neighbours read `change`, not `filtered`).
            if (excess > 0.0f) {
                v /= float(n);
                filtered[p] = shadow[p] + (v / (v + excess)) * (filtered[p] - shadow[p]);
            }
        }
    });
}

}  // namespace

void filterShadow(const Frame& frame, const ShadowFilterOptions& o, Image3& out) {
    const Image3& shadow = frame.field(Field::Shadow);
    const int w = frame.width, h = frame.height;
    out.resize(frame.pixelCount());
    // The default 3x3 takes the interior eight pixels at a time; the rest one at a time.
    const bool eightAtATime = o.radius == 1 && w >= kLanes + 2 && h >= 3;
    ShadowPlanes planes;
    if (eightAtATime) {
        for (auto& c : planes.channel) c.resize(frame.pixelCount());
        planes.intensity.resize(frame.pixelCount());
        tbb::parallel_for(0, h, [&](int y) {
            for (size_t p = size_t(y) * w, end = p + size_t(w); p < end; ++p) {
                const glm::vec3 v = shadow[p];
                for (int c = 0; c < 3; ++c) planes.channel[c][p] = v[c];
                planes.intensity[p] = v.x + v.y + v.z;
            }
        });
    }
    tbb::parallel_for(0, h, [&](int y) {
        int x = 0;
        if (eightAtATime && y >= 1 && y < h - 1) {
            out[size_t(y) * w] = filterPixel(frame, o, 0, y);
            for (x = 1; x + kLanes <= w - 1; x += kLanes)
                filterEight3x3(frame, planes, o.ratio, x, y, &out[size_t(y) * w + x]);
        }
        for (; x < w; ++x) out[size_t(y) * w + x] = filterPixel(frame, o, x, y);
    });
    if (o.guard > 0.0f && !frame.fieldVariance[size_t(Field::Shadow)].empty())
        guardShadowFilter(frame, o.guard, out);
}

}  // namespace mcnr
