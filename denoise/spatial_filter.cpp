#include "spatial_filter.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>

#include "denoise/denoiser.h"
#include "denoise/isa.h"
#include "denoise/noise_estimate.h"
#include "denoise/simd.h"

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

// What the edge-stopping functions read, shared by every field, padded. Every float is finite
// (a pixel without a finite depth or normal is no tap), so no lane computes a NaN.
struct Guide {
    Grid grid;
    std::vector<uint32_t> id;
    std::vector<float> nx, ny, nz, z, gradX, gradY;
    std::vector<uint8_t> mixed;  // unpadded: the pixel's samples saw another object too
};

Guide makeGuide(const FrameRows& f, int apron) {
    Guide g{Grid(f.width, f.height, apron), {}, {}, {}, {}, {}, {}, {}, {}};
    const size_t size = g.grid.size();
    g.id.assign(size, kNoTap);
    for (auto* plane : {&g.nx, &g.ny, &g.nz, &g.z, &g.gradX, &g.gradY}) plane->assign(size, 0.0f);
    g.mixed.resize(f.pixelCount());
    tbb::parallel_for(0, f.height, [&](int y) {
        for (int x = 0; x < f.width; ++x) {
            const size_t p = size_t(y) * size_t(f.width) + size_t(x), q = g.grid.at(x, y);
            g.mixed[p] = f.coverage.size() == f.pixelCount() && !(f.coverage[p] >= 1.0f);
            if (g.mixed[p] || !std::isfinite(f.z[p]) || !finite(f.normal[p])) continue;
            g.id[q] = f.id[p];
            g.nx[q] = f.normal[p].x;
            g.ny[q] = f.normal[p].y;
            g.nz[q] = f.normal[p].z;
            g.z[q] = f.z[p];
            g.gradX[q] = depthSlope(f, x, y, 1, 0);
            g.gradY[q] = depthSlope(f, x, y, 0, 1);
        }
    });
    return g;
}

// A plane's floats as resize() leaves them: not initialised. prepareField() writes every one,
// apron included, rather than after a pass of zeros (1080p: about 340 MB of them a push).
template <class T>
struct UninitialisedAllocator : std::allocator<T> {
    template <class U>
    struct rebind {
        using other = UninitialisedAllocator<U>;
    };
    template <class U>
    void construct(U* p) noexcept {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
};
using Plane = std::vector<float, UninitialisedAllocator<float>>;

// A field as the passes filter it, padded: the value, the variance of that value (summed over
// the channels) and the area, in pixels, that the passes so far have spread it over.
struct Planes {
    Plane r, g, b, variance, area;
};

// One field as the stage works on it: the planes the passes ping-pong between, which pixels
// are filtered and which are taps (1 or 0), and the temporal mean's variance. A pixel that is
// not filtered holds the same value in both planes throughout.
struct FieldState {
    bool any = false;  // some pixel is filtered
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
    const Guide& g;
    const Image3& noiseOfOnePixel;
    std::span<const uint8_t> accepted;
    int window;
    std::span<const glm::vec3> field;

    FieldPixel at(size_t p) const {
        const glm::vec3 n = noiseOfOnePixel[p], v = field[p];
        const float variance = (n.x + n.y + n.z) / float(accepted[p]);
        if (g.mixed[p] || !finite(v) || !std::isfinite(variance)) return {};
        const bool filtered = accepted[p] < window && f.id[p] != kBackgroundId && variance > 0.0f;
        return {true, filtered, v, variance};
    }
};

FieldState prepareField(const FieldInputs& in) {
    const FrameRows& f = in.f;
    // Most fields of most bands have no pixel to filter: then no plane is made (1080p: 100 MB
    // a field).
    std::atomic<bool> any{false};
    tbb::parallel_for(0, f.height, [&](int y) {
        if (any.load(std::memory_order_relaxed)) return;
        for (size_t p = size_t(y) * size_t(f.width), end = p + size_t(f.width); p < end; ++p)
            if (in.at(p).filtered) {
                any.store(true, std::memory_order_relaxed);
                return;
            }
    });
    if (!any) return {};
    const Grid& grid = in.g.grid;
    FieldState s;
    s.any = true;
    Plane* planes[] = {&s.a.r, &s.a.g, &s.a.b, &s.a.variance, &s.filtered, &s.usable, &s.a.area};
    for (Plane* plane : planes) plane->resize(grid.size());
    // Every float of every padded row, the apron's as no tap.
    tbb::parallel_for(0, grid.rows, [&](int row) {
        const int y = row - grid.apron;
        const size_t first = size_t(row) * size_t(grid.stride);
        for (int column = 0; column < grid.stride; ++column) {
            const int x = column - grid.apron;
            const bool inside = x >= 0 && x < f.width && y >= 0 && y < f.height;
            const FieldPixel v =
                inside ? in.at(size_t(y) * size_t(f.width) + size_t(x)) : FieldPixel{};
            const size_t q = first + size_t(column);
            s.a.r[q] = v.value.x;
            s.a.g[q] = v.value.y;
            s.a.b[q] = v.value.z;
            s.a.variance[q] = v.variance;
            s.filtered[q] = v.filtered ? 1.0f : 0.0f;
            s.usable[q] = v.usable ? 1.0f : 0.0f;
            s.a.area[q] = 1.0f;
        }
    });
    // The copies on every thread: serially these left the other cores idle.
    Plane* copies[] = {&s.temporalVariance, &s.b.r, &s.b.g, &s.b.b, &s.b.variance, &s.b.area};
    const Plane* sources[] = {&s.a.variance, &s.a.r, &s.a.g, &s.a.b, &s.a.variance, &s.a.area};
    tbb::parallel_for(0, 6, [&](int i) { *copies[i] = *sources[i]; });
    return s;
}

struct Pass {
    const Guide& guide;
    const SpatialFilterOptions& options;
    int step = 1;
    const std::vector<float>& anyFiltered;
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
    const std::vector<float>& difference;     // |F - T|^2, padded; 0 where not filtered
    const std::vector<uint32_t>& filteredId;  // the id where filtered, kNoTap elsewhere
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
            for (int x = 0; x < w; ++x) {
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
        return;
    }
    // MinimumError: the filtered value's error is its variance plus its bias squared. The bias
    // is estimated from the difference to the temporal mean, whose expected square is the bias
    // squared plus both variances, averaged over the 5x5 same-id neighbours (a bias is smooth,
    // the noise of one difference is not; over 3x3 its noise alone, 27% of the variances, read
    // as a bias held the filter back on flat noisy fields). The temporal mean and the filtered
    // value are then combined with the weights that minimise the expected squared error.
    // |F - T|^2 per pixel of the rows the owned rows' 5x5 reaches, padded as the planes are.
    std::vector<float> difference(grid.size(), 0.0f);
    std::vector<uint32_t> filteredId(grid.size(), kNoTap);
    const int from = std::max(0, target.ownFirst - 2), to = std::min(h, target.ownLast + 2);
    tbb::parallel_for(from, to, [&](int y) {
        for (int x = 0; x < w; ++x) {
            const size_t p = size_t(y) * size_t(w) + size_t(x), q = grid.at(x, y);
            if (!filteredAt(x, y)) continue;
            const glm::vec3 d = filteredValue(q) - field[p];
            difference[q] = glm::dot(d, d);
            filteredId[q] = f.id[p];
        }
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
    std::array<Image3, kFieldCount> noise = pixelNoises(frame, o.varianceRadius, first, last);
    // The largest step's outer taps reach 2 step pixels out.
    const Guide guide = makeGuide(noisy, 2 << (o.iterations - 1));
    std::array<FieldState, kFieldCount> states;
    std::vector<FieldState*> active;
    for (size_t k = 0; k < size_t(kFieldCount); ++k) {
        if (o.fields & (1u << unsigned(k)))
            states[k] = prepareField({noisy, guide, noise[k], accepted[k], window, temporal[k]});
        Image3().swap(noise[k]);  // in the planes now: free it for the next field's
        if (states[k].any) active.push_back(&states[k]);
    }
    if (active.empty()) return;
    std::vector<float> anyFiltered(guide.grid.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, anyFiltered.size(), size_t(1) << 16),
                      [&](const tbb::blocked_range<size_t>& r) {
                          for (size_t q = r.begin(); q != r.end(); ++q) {
                              float sum = 0.0f;
                              for (const FieldState* s : active) sum += s->filtered[q];
                              anyFiltered[q] = sum;
                          }
                      });
    for (int i = 0; i < o.iterations; ++i) {
        for (int k = 0; k < kFieldCount; ++k)
            if (i == o.passesOf(Field(k))) std::erase(active, &states[size_t(k)]);
        if (active.empty()) break;
        const Pass pass{guide, o, 1 << i, anyFiltered, active};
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
