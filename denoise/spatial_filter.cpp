#include "spatial_filter.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>

#include "denoise/block_mask.h"
#include "denoise/denoiser.h"
#include "denoise/isa.h"
#include "denoise/noise_estimate.h"
#include "denoise/simd.h"
#include "denoise/uninitialised.h"

// The passes work on 16 neighbouring pixels of a row at once (one AVX-512 register of floats,
// two AVX2 ones), every field of a pass together: the weights that do not depend on the field
// (id, normals, depth) are worked out once per tap for the block and kept on the stack. Each
// plane covers the frame padded by an apron as wide as the largest step's taps, so a tap is a
// plain load whatever the pixel; apron and mixed pixels carry an id that nothing matches. The
// code is written as loops over the block's lanes, which GCC vectorises for each build. It
// follows tests/reference_spatial_filter.cpp (one pixel and one field at a time) to within
// rounding.
namespace mcnr {
namespace {

constexpr float kB3[5] = {1.0f / 16, 1.0f / 4, 3.0f / 8, 1.0f / 4, 1.0f / 16};
using simd::Floats;
using simd::Ints;
using simd::kLanes;
constexpr int kTaps = 25;
constexpr uint32_t kNoTap = 0xffffffffu;  // the apron, a mixed pixel, no finite depth or normal

// A padded plane's shape: the frame, `apron` pixels on every side, and each row rounded up to
// whole blocks of kLanes pixels.
struct Grid {
    int width = 0, height = 0, apron = 0, stride = 0, rows = 0;
    Grid(int w, int h, int a)
        : width(w),
          height(h),
          apron(a),
          stride((w + kLanes - 1) / kLanes * kLanes + 2 * a),
          rows(h + 2 * a) {}
    size_t size() const { return size_t(stride) * size_t(rows); }
    size_t at(int x, int y) const { return size_t(y + apron) * size_t(stride) + size_t(x + apron); }
};

// Rows [first, last) of a frame, as the stage reads them: views of the frame's planes,
// indexed from row `first` (a band of rows reads the frame, not a copy of its rows).
struct FrameRows {
    int width = 0, height = 0;
    std::span<const uint32_t> id;
    std::span<const float> z, coverage;  // coverage: empty when the frame has none
    std::span<const glm::vec3> normal;
    size_t pixelCount() const { return size_t(width) * size_t(height); }
};

FrameRows rowsOf(const Frame& f, int first, int last) {
    const size_t from = size_t(first) * size_t(f.width),
                 count = size_t(last - first) * size_t(f.width);
    auto rows = [&](const auto& plane) {
        return plane.empty() ? std::span(plane.data(), 0) : std::span(plane).subspan(from, count);
    };
    return {f.width, last - first, rows(f.id), rows(f.z), rows(f.coverage), rows(f.normal)};
}

// |dz| per pixel step along x (dx = 1) or y, from the neighbours with the same id.
float depthSlope(const FrameRows& f, int x, int y, int dx, int dy) {
    const size_t p = size_t(y) * size_t(f.width) + size_t(x);
    auto sameSurface = [&](int i, int j, float& z) {
        if (i < 0 || j < 0 || i >= f.width || j >= f.height) return false;
        const size_t q = size_t(j) * size_t(f.width) + size_t(i);
        z = f.z[q];
        return f.id[q] == f.id[p] && std::isfinite(z);
    };
    float before = 0.0f, after = 0.0f;
    const bool hasBefore = sameSurface(x - dx, y - dy, before),
               hasAfter = sameSurface(x + dx, y + dy, after);
    if (!std::isfinite(f.z[p])) return 0.0f;
    if (hasBefore && hasAfter) return 0.5f * std::abs(after - before);
    if (hasBefore) return std::abs(f.z[p] - before);
    if (hasAfter) return std::abs(after - f.z[p]);
    return 0.0f;
}

bool finite(const glm::vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// A plane's values as resize() leaves them: not initialised. Each stage writes the blocks the
// passes will read (denoise/uninitialised.h, denoise/block_mask.h).
using Plane = UninitialisedVector<float>;

// Where a stage works: blocks of kLanes pixels of the padded grid's rows (row and column 0
// the frame's first).
BlockMask gridMask(const Grid& g) {
    return BlockMask(kLanes, -g.apron, g.height + g.apron, -g.apron, g.stride - g.apron);
}

// The pixels whose samples saw more than one object (coverage < 1): neither filtered nor taps.
std::vector<uint8_t> mixedPixels(const FrameRows& f) {
    std::vector<uint8_t> mixed(f.pixelCount());
    const bool recorded = f.coverage.size() == f.pixelCount();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, f.pixelCount(), size_t(1) << 14),
                      [&](const tbb::blocked_range<size_t>& r) {
                          for (size_t p = r.begin(); p != r.end(); ++p)
                              mixed[p] = recorded && !(f.coverage[p] >= 1.0f);
                      });
    return mixed;
}

// What the edge-stopping functions read, shared by every field, padded, and written where
// some field's passes read it. Every float is finite (a pixel without a finite depth or
// normal is no tap), so no lane computes a NaN.
struct Guide {
    Grid grid;
    UninitialisedVector<uint32_t> id;
    Plane nx, ny, nz, z, gradX, gradY;
};

Guide allocateGuide(const Grid& grid) {
    Guide g{grid, {}, {}, {}, {}, {}, {}, {}};
    g.id.resize(grid.size());
    for (auto* plane : {&g.nx, &g.ny, &g.nz, &g.z, &g.gradX, &g.gradY}) plane->resize(grid.size());
    return g;
}

// The guide's values in the blocks `where` has on.
void fillGuide(const FrameRows& f, std::span<const uint8_t> mixed, const BlockMask& where,
               Guide& g) {
    const Grid& grid = g.grid;
    tbb::parallel_for(-grid.apron, grid.height + grid.apron, [&](int y) {
        where.forRuns(y, -grid.apron, grid.stride - grid.apron, [&](int x0, int x1) {
            for (int x = x0; x < x1; ++x) {
                const size_t q = grid.at(x, y);
                g.id[q] = kNoTap;
                g.nx[q] = g.ny[q] = g.nz[q] = g.z[q] = g.gradX[q] = g.gradY[q] = 0.0f;
                if (x < 0 || y < 0 || x >= f.width || y >= f.height) continue;
                const size_t p = size_t(y) * size_t(f.width) + size_t(x);
                if (mixed[p] || !std::isfinite(f.z[p]) || !finite(f.normal[p])) continue;
                g.id[q] = f.id[p];
                g.nx[q] = f.normal[p].x;
                g.ny[q] = f.normal[p].y;
                g.nz[q] = f.normal[p].z;
                g.z[q] = f.z[p];
                g.gradX[q] = depthSlope(f, x, y, 1, 0);
                g.gradY[q] = depthSlope(f, x, y, 0, 1);
            }
        });
    });
}

// A field as the passes filter it, padded: the value, the variance of that value (summed over
// the channels) and the area, in pixels, that the passes so far have spread it over.
struct Planes {
    Plane r, g, b, variance, area;
};

// One field as the stage works on it: the planes the passes ping-pong between, which pixels
// are filtered and which are taps (1 or 0), and the temporal mean's variance. A pixel that is
// not filtered holds the same value in both planes throughout. The planes are written only
// where the passes and the blend read them (`region`).
struct FieldState {
    bool any = false;  // some pixel is filtered
    BlockMask region;  // the blocks with a pixel to filter, and those their passes reach
    Planes a, b;
    Plane filtered, usable, temporalVariance;
};

// A pixel of a field as the stage takes it: a tap when its samples saw one object and its
// value and noise are finite; filtered when it is also on an object, noisy, and averaged over
// fewer than n frames.
struct FieldPixel {
    bool usable = false, filtered = false;
    glm::vec3 value{0.0f};
    float variance = 0.0f;  // of the temporal mean, summed over the channels
};

struct FieldInputs {
    const FrameRows& f;
    std::span<const uint8_t> mixed;
    const Image3& noiseOfOnePixel;
    std::span<const uint8_t> accepted;
    int window;
    std::span<const glm::vec3> field;

    FieldPixel at(size_t p) const {
        const glm::vec3 n = noiseOfOnePixel[p], v = field[p];
        const float variance = (n.x + n.y + n.z) / float(accepted[p]);
        if (mixed[p] || !finite(v) || !std::isfinite(variance)) return {};
        const bool filtered = accepted[p] < window && f.id[p] != kBackgroundId && variance > 0.0f;
        return {true, filtered, v, variance};
    }
};

// The blocks of field k that may hold a pixel to filter (FieldPixel::filtered, but for its
// noise, which is estimated only around them): on an object, one object's samples, averaged
// over fewer than n frames.
BlockMask candidatesOf(const FrameRows& f, const Grid& grid, std::span<const uint8_t> mixed,
                       std::span<const uint8_t> accepted, int window) {
    BlockMask m = gridMask(grid);
    tbb::parallel_for(0, f.height, [&](int y) {
        for (int x = 0; x < f.width; ++x) {
            const size_t p = size_t(y) * size_t(f.width) + size_t(x);
            if (accepted[p] < window && f.id[p] != kBackgroundId && !mixed[p]) {
                m.set(y, m.blockOf(x));
                x = (m.blockOf(x) + 1) * kLanes - 1;  // the block is on: on to the next
            }
        }
    });
    return m;
}

// How far field k's passes and blend reach from a pixel they filter: 2 steps of the last pass,
// and the blend's 5x5.
int passReach(const SpatialFilterOptions& o, int k) {
    const int passes = o.passesOf(Field(k));
    return std::max(2, passes > 0 ? 2 << (passes - 1) : 0);
}

// The field's planes where its passes and blend read them, or none when no pixel of
// `candidates` is filtered (most fields of most bands: 1080p, 100 MB a field).
FieldState prepareField(const FieldInputs& in, const Grid& grid, const BlockMask& candidates,
                        int reach) {
    const FrameRows& f = in.f;
    BlockMask filtered = gridMask(grid);
    tbb::parallel_for(0, f.height, [&](int y) {
        candidates.forRuns(y, 0, f.width, [&](int x0, int x1) {
            for (int x = x0; x < x1; ++x)
                if (in.at(size_t(y) * size_t(f.width) + size_t(x)).filtered) {
                    filtered.set(y, filtered.blockOf(x));
                    x = (filtered.blockOf(x) + 1) * kLanes - 1;
                }
        });
    });
    if (!filtered.any()) return {};
    FieldState s;
    s.any = true;
    s.region = filtered.dilated(reach, reach);
    Plane* planes[] = {&s.a.r, &s.a.g, &s.a.b, &s.a.variance, &s.usable, &s.a.area,
                       &s.b.r, &s.b.g, &s.b.b, &s.b.variance, &s.b.area, &s.temporalVariance};
    for (Plane* plane : planes) plane->resize(grid.size());
    s.filtered.resize(grid.size());
    tbb::parallel_for(-grid.apron, grid.height + grid.apron, [&](int y) {
        s.region.forRuns(y, -grid.apron, grid.stride - grid.apron, [&](int x0, int x1) {
            for (int x = x0; x < x1; ++x) {
                const bool inside = x >= 0 && x < f.width && y >= 0 && y < f.height;
                const FieldPixel v =
                    inside ? in.at(size_t(y) * size_t(f.width) + size_t(x)) : FieldPixel{};
                const size_t q = grid.at(x, y);
                s.a.r[q] = s.b.r[q] = v.value.x;
                s.a.g[q] = s.b.g[q] = v.value.y;
                s.a.b[q] = s.b.b[q] = v.value.z;
                s.a.variance[q] = s.b.variance[q] = s.temporalVariance[q] = v.variance;
                s.filtered[q] = v.filtered ? 1.0f : 0.0f;
                s.usable[q] = v.usable ? 1.0f : 0.0f;
                s.a.area[q] = s.b.area[q] = 1.0f;
            }
        });
    });
    return s;
}

struct Pass {
    const Guide& guide;
    const SpatialFilterOptions& options;
    int step = 1;
    std::span<FieldState*> fields;  // those with a filtered pixel; a is read, b written
};

// Rows [first, last) of a frame's results, kept aside until the next band has read the
// frame's temporal means there.
struct HeldRows {
    int first = 0, last = 0;  // the frame's rows
    std::array<Image3, kFieldCount> field;
    std::array<std::vector<float>, kFieldCount> effectiveCount;
};

// Where a band's results go: the rows it owns ([ownFirst, ownLast) of the band, whose row 0 is
// the frame's row bandFirst) into the frame's results in place, but for those from heldFirst
// on, which the next band still reads as temporal means: those into `held` until it has.
struct ResultRows {
    DenoisedFrame* frame = nullptr;
    int bandFirst = 0, ownFirst = 0, ownLast = 0, heldFirst = 0;
    HeldRows* held = nullptr;

    struct Row {
        glm::vec3* field = nullptr;  // null: a row of the band's reach, which it does not own
        float* effectiveCount = nullptr;
    };
    Row row(int k, int y) const {
        if (y < ownFirst || y >= ownLast) return {};
        const size_t w = size_t(frame->frame.width);
        if (y >= heldFirst) {
            const size_t at = size_t(y - heldFirst) * w;
            return {&held->field[size_t(k)][at], &held->effectiveCount[size_t(k)][at]};
        }
        const size_t at = size_t(bandFirst + y) * w;
        return {&frame->frame.fields[size_t(k)][at], &frame->effectiveCount[size_t(k)][at]};
    }
};

// What the MinimumError blend of a row reads.
struct MinimumErrorRow {
    const FrameRows& f;
    const Grid& grid;
    const FieldState& s;
    // In the field's region: |F - T|^2, padded, 0 where not filtered; the id where filtered,
    // kNoTap elsewhere.
    const Plane& difference;
    const UninitialisedVector<uint32_t>& filteredId;
    std::span<const uint8_t> accepted;
    std::span<const glm::vec3> field;  // the temporal means
};

// The passes' and the blend's kernels, built for AVX-512, AVX2 with FMA and plain x86-64.
#define MCNR_KERNEL "denoise/spatial_kernel.inc"
#include "denoise/isa_builds.inc"
MCNR_ISA_DISPATCH(filterRow)
MCNR_ISA_DISPATCH(blendMinimumError)

// The blend of field k's filtered value (s.a after the passes) into its temporal mean, and the
// effective count of the result, written into the rows the band owns.
void blendField(const FrameRows& f, const Grid& grid, const FieldState& s,
                std::span<const uint8_t> accepted, int window, const SpatialFilterOptions& o,
                std::span<const glm::vec3> field, int k, const ResultRows& target) {
    const int w = f.width, h = f.height;
    auto filteredAt = [&](int x, int y) { return s.filtered[grid.at(x, y)] != 0.0f; };
    auto filteredValue = [&](size_t q) { return glm::vec3(s.a.r[q], s.a.g[q], s.a.b[q]); };
    if (o.blend == SpatialBlend::Window) {
        tbb::parallel_for(0, h, [&](int y) {
            const ResultRows::Row out = target.row(k, y);
            if (!out.field) return;
            s.region.forRuns(y, 0, w, [&](int x0, int x1) {
                for (int x = x0; x < x1; ++x) {
                    const size_t p = size_t(y) * size_t(w) + size_t(x), q = grid.at(x, y);
                    if (!filteredAt(x, y)) continue;
                    const float blend = float(window - accepted[p]) / float(window - 1);
                    out.field[x] = field[p] + blend * (filteredValue(q) - field[p]);
                    // The variance of a convex combination is at most the combination of the
                    // variances.
                    const float vT = s.temporalVariance[q];
                    const float variance = (1.0f - blend) * vT + blend * s.a.variance[q];
                    if (variance > 0.0f) out.effectiveCount[x] = float(accepted[p]) * vT / variance;
                }
            });
        });
        return;
    }
    // MinimumError: the filtered value's error is its variance plus its bias squared. The bias
    // is estimated from the difference to the temporal mean, whose expected square is the bias
    // squared plus both variances, averaged over the 5x5 same-id neighbours (a bias is smooth,
    // the noise of one difference is not; over 3x3 its noise alone, 27% of the variances, read
    // as a bias held the filter back on flat noisy fields). The temporal mean and the filtered
    // value are then combined with the weights that minimise the expected squared error.
    // |F - T|^2 per pixel of the rows the owned rows' 5x5 reaches, padded as the planes are,
    // in the field's region (which reaches 2 pixels past its filtered blocks).
    Plane difference(grid.size());
    UninitialisedVector<uint32_t> filteredId(grid.size());
    const int from = std::max(0, target.ownFirst - 2), to = std::min(h, target.ownLast + 2);
    tbb::parallel_for(
        std::max(-grid.apron, target.ownFirst - 2), std::min(h + grid.apron, target.ownLast + 2),
        [&](int y) {
            s.region.forRuns(y, -grid.apron, grid.stride - grid.apron, [&](int x0, int x1) {
                for (int x = x0; x < x1; ++x) {
                    const size_t q = grid.at(x, y);
                    difference[q] = 0.0f;
                    filteredId[q] = kNoTap;
                    if (y < from || y >= to || x < 0 || x >= w || !filteredAt(x, y)) continue;
                    const size_t p = size_t(y) * size_t(w) + size_t(x);
                    const glm::vec3 d = filteredValue(q) - field[p];
                    difference[q] = glm::dot(d, d);
                    filteredId[q] = f.id[p];
                }
            });
        });
    const MinimumErrorRow row{f, grid, s, difference, filteredId, accepted, field};
    tbb::parallel_for(target.ownFirst, target.ownLast,
                      [&](int y) { blendMinimumError(row, y, target.row(k, y)); });
}

}  // namespace

BlendWeight minimumErrorBlend(float vT, float vF, float meanSquaredDifference) {
    if (!(vT > 0.0f)) return {};  // a noise-free temporal mean keeps its value
    const float ratio = vF / vT;
    const float c = std::min(2.0f * ratio, std::sqrt(ratio)), covariance = c * vT;
    // E|F - T|^2 = bias^2 + vT + vF - 2 cov; the error of T + b (F - T) is
    // (1 - b)^2 vT + b^2 (vF + bias^2) + 2 b (1 - b) cov, least at b below.
    const float bias2 = std::max(0.0f, meanSquaredDifference - vT - vF + 2.0f * covariance);
    const float errorF = vF + bias2;
    const float denominator = vT + errorF - 2.0f * covariance;
    if (!(denominator > 0.0f)) return {0.0f, vT};
    const float b = std::clamp((vT - covariance) / denominator, 0.0f, 1.0f);
    return {b, (1.0f - b) * (1.0f - b) * vT + b * b * errorF + 2.0f * b * (1.0f - b) * covariance};
}

void SpatialFilterOptions::validate() const {
    if (iterations < 0 || iterations > 8)
        throw std::invalid_argument("--spatial-iterations: expected 0 to 8, found " +
                                    std::to_string(iterations));
    for (int k = 0; k < kFieldCount; ++k)
        if (fieldIterations[size_t(k)] < -1 || fieldIterations[size_t(k)] > 8)
            throw std::invalid_argument(std::string("--spatial-passes: expected ") +
                                        kFieldNames[size_t(k)] + "=0 to 8, found " +
                                        std::to_string(fieldIterations[size_t(k)]));
    if (!(sigmaValue > 0.0f))
        throw std::invalid_argument("--spatial-sigma-value: expected a value > 0, found " +
                                    std::to_string(sigmaValue));
    if (!(sigmaNormal >= 0.0f))
        throw std::invalid_argument("spatial filter normal exponent: expected >= 0");
    if (!(sigmaDepth > 0.0f))
        throw std::invalid_argument("spatial filter depth sigma: expected > 0");
    if (varianceRadius < 1 || varianceRadius > 8)
        throw std::invalid_argument("spatial filter variance radius: expected 1 to 8");
}

namespace {
// The whole stage on rows [first, last) of a frame (all of them, or one band's): it reads the
// temporal means of those rows in `out` and writes the rows `target` owns.
void filterRows(const Frame& frame, int first, int last, const DenoisedFrame& out, int window,
                const SpatialFilterOptions& o, const ResultRows& target) {
    const FrameRows noisy = rowsOf(frame, first, last);
    const size_t from = size_t(first) * size_t(frame.width), count = noisy.pixelCount();
    std::array<std::span<const glm::vec3>, kFieldCount> temporal;
    std::array<std::span<const uint8_t>, kFieldCount> accepted;
    for (size_t k = 0; k < size_t(kFieldCount); ++k) {
        temporal[k] = std::span(out.frame.fields[k]).subspan(from, count);
        accepted[k] = std::span(out.acceptance[k].accepted).subspan(from, count);
    }
    // The largest step's outer taps reach 2 step pixels out.
    const Grid grid(noisy.width, noisy.height, 2 << (o.iterations - 1));
    const std::vector<uint8_t> mixed = mixedPixels(noisy);
    // Each field's work where it may have pixels to filter and as far as its passes reach:
    // the noise of the taps, the planes, the guide.
    std::array<BlockMask, kFieldCount> candidates, noiseNeeded;
    tbb::parallel_for(0, kFieldCount, [&](int k) {
        candidates[size_t(k)] = gridMask(grid);
        if (o.fields & (1u << unsigned(k)))
            candidates[size_t(k)] = candidatesOf(noisy, grid, mixed, accepted[size_t(k)], window);
        const int reach = passReach(o, k);
        noiseNeeded[size_t(k)] = candidates[size_t(k)].dilated(reach, reach);
    });
    std::array<Image3, kFieldCount> noise =
        pixelNoises(frame, o.varianceRadius, first, last, noiseNeeded);
    // Allocated before the fields' planes, as it was when it was filled first: after them, the
    // heap's holes left 1080p `mcnr run` 17 MB more resident at its peak.
    Guide guide = allocateGuide(grid);
    std::array<FieldState, kFieldCount> states;
    std::vector<FieldState*> active;
    BlockMask guided = gridMask(grid);  // the blocks some field's passes read
    for (size_t k = 0; k < size_t(kFieldCount); ++k) {
        if (candidates[k].any())
            states[k] = prepareField({noisy, mixed, noise[k], accepted[k], window, temporal[k]},
                                     grid, candidates[k], passReach(o, int(k)));
        Image3().swap(noise[k]);  // in the planes now: free it for the next field's
        if (!states[k].any) continue;
        active.push_back(&states[k]);
        guided |= states[k].region;
    }
    if (active.empty()) return;
    fillGuide(noisy, mixed, guided, guide);
    for (int i = 0; i < o.iterations; ++i) {
        for (int k = 0; k < kFieldCount; ++k)
            if (i == o.passesOf(Field(k))) std::erase(active, &states[size_t(k)]);
        if (active.empty()) break;
        const Pass pass{guide, o, 1 << i, active};
        tbb::parallel_for(0, noisy.height, [&](int y) { filterRow(pass, y); });
        for (FieldState* s : active) std::swap(s->a, s->b);
    }
    for (int k = 0; k < kFieldCount; ++k)
        if (states[size_t(k)].any)
            blendField(noisy, guide.grid, states[size_t(k)], accepted[size_t(k)], window, o,
                       temporal[size_t(k)], k, target);
}

// Rows [first, last) of the frame's results as they stand (the temporal means, the acceptance
// counts), to be written into by a band while the next band still reads the frame's.
HeldRows holdRows(const DenoisedFrame& out, int first, int last) {
    HeldRows held{first, last, {}, {}};
    const size_t w = size_t(out.frame.width), from = size_t(first) * w, to = size_t(last) * w;
    for (size_t k = 0; k < size_t(kFieldCount); ++k) {
        const Image3& f = out.frame.fields[k];
        const std::vector<float>& e = out.effectiveCount[k];
        held.field[k].assign(f.begin() + ptrdiff_t(from), f.begin() + ptrdiff_t(to));
        held.effectiveCount[k].assign(e.begin() + ptrdiff_t(from), e.begin() + ptrdiff_t(to));
    }
    return held;
}

void writeBack(const HeldRows& held, DenoisedFrame& out) {
    const size_t at = size_t(held.first) * size_t(out.frame.width);
    for (size_t k = 0; k < size_t(kFieldCount); ++k) {
        std::copy(held.field[k].begin(), held.field[k].end(),
                  out.frame.fields[k].begin() + ptrdiff_t(at));
        std::copy(held.effectiveCount[k].begin(), held.effectiveCount[k].end(),
                  out.effectiveCount[k].begin() + ptrdiff_t(at));
    }
}
}  // namespace

int spatialReachRows(const SpatialFilterOptions& o) {
    // The passes' taps reach 2 step rows (steps 1, 2, 4, ...); the minimum-error blend reads
    // the 5x5 around a pixel; the noise estimate its own radius, the guide's depth slope 1.
    const int passes = 2 * ((1 << o.iterations) - 1);
    return passes + 2 + std::max(o.varianceRadius, 1);
}

void filterSpatially(const Frame& noisy, DenoisedFrame& out, int window,
                     const SpatialFilterOptions& o, int bandRows) {
    if (o.iterations == 0 || window < 2) return;
    for (int k = 0; k < kFieldCount; ++k) {
        const std::vector<uint8_t>& accepted = out.acceptance[size_t(k)].accepted;
        out.effectiveCount[size_t(k)].assign(accepted.begin(), accepted.end());
    }
    const int reach = spatialReachRows(o), h = noisy.height;
    bandRows = std::max(bandRows, reach);
    if (h <= bandRows + 2 * reach)
        return filterRows(noisy, 0, h, out, window, o, ResultRows{&out, 0, 0, h, h, nullptr});
    // Each band reads the temporal means of its rows and of `reach` rows either side, and
    // writes its own rows' results into the frame's in place, except its last `reach` rows,
    // which the next band reads (bandRows >= reach): those are held until it has. So every
    // band reads the temporal means as they were before any band was filtered.
    std::optional<HeldRows> held;
    for (int first = 0; first < h; first += bandRows) {
        const int last = std::min(h, first + bandRows), bandFirst = std::max(0, first - reach),
                  bandLast = std::min(h, last + reach);
        const int waiting = last < h ? last - reach : last;
        std::optional<HeldRows> next;
        if (waiting < last) next = holdRows(out, waiting, last);
        const ResultRows target{&out,
                                bandFirst,
                                first - bandFirst,
                                last - bandFirst,
                                waiting - bandFirst,
                                next ? &*next : nullptr};
        filterRows(noisy, bandFirst, bandLast, out, window, o, target);
        if (held) writeBack(*held, out);
        held = std::move(next);
    }
}

void filterSpatially(const Frame& noisy, DenoisedFrame& out, int window,
                     const SpatialFilterOptions& o) {
    // About 512K pixels a band (1920x1080: 4 bands of 274 rows, 0.3 GiB of planes rather than
    // 0.74), at least 8 times its reach so that the rows filtered twice are few. Bands of 137
    // rows measured about 5% slower a push; these within the machine's noise of one band.
    const int width = std::max(noisy.width, 1);
    filterSpatially(noisy, out, window, o,
                    std::max(8 * spatialReachRows(o), (524288 + width - 1) / width));
}

}  // namespace mcnr
