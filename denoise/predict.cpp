#include "predict.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <bit>
#include <climits>
#include <cmath>
#include <cstring>
#include <map>
#include <type_traits>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "denoise/half.h"
#include "denoise/isa.h"
#include "denoise/kernel.h"
#include "denoise/predict_detail.h"
#include "denoise/shadow_filter.h"
#include "denoise/simd.h"

namespace mcnr {
namespace {

// The union of the shadow occluders of the same-id pixels within `radius` of each pixel.
std::vector<IdSet> nearOccludersOf(const Frame& f, int radius) {
    const int w = f.width, h = f.height;
    std::vector<IdSet> out(f.pixelCount());
    // Most pixels have no occluder anywhere within `radius`: their set stays empty, and a
    // column count of the rows within reach says so without visiting the neighbours.
    std::vector<uint8_t> occluded(f.pixelCount());
    // Per pixel, how many pixels from it on hold its id and set (at most 255): such a run is
    // visited once, as merging a set again changes nothing (1080p: 23 -> 19 ms a frame, the
    // longest of prepareWaiting's side-by-side steps). A byte: the window is far narrower.
    std::vector<uint8_t> run(f.pixelCount());
    tbb::parallel_for(0, h, [&](int y) {
        const size_t first = size_t(y) * size_t(w);
        for (int x = w - 1; x >= 0; --x) {
            const size_t p = first + size_t(x);
            occluded[p] = !f.occluders[p].empty();
            const bool continues =
                x + 1 < w && f.id[p + 1] == f.id[p] && f.occluders[p + 1] == f.occluders[p];
            run[p] = continues ? uint8_t(std::min(255, run[p + 1] + 1)) : 1;
        }
    });
    tbb::parallel_for(0, h, [&](int y) {
        const int y0 = std::max(0, y - radius), y1 = std::min(h - 1, y + radius);
        std::vector<int> column(size_t(w) + 1, 0);  // prefix sums over x of the rows' counts
        for (int x = 0; x < w; ++x) {
            int n = 0;
            for (int j = y0; j <= y1; ++j) n += occluded[size_t(j) * size_t(w) + size_t(x)];
            column[size_t(x) + 1] = column[size_t(x)] + n;
        }
        for (int x = 0; x < w; ++x) {
            const int x0 = std::max(0, x - radius), x1 = std::min(w - 1, x + radius);
            if (column[size_t(x1) + 1] == column[size_t(x0)]) continue;  // none near: empty
            const size_t p = size_t(y) * size_t(w) + size_t(x);
            IdSet set = f.occluders[p], last = set;
            for (int j = y0; j <= y1; ++j)
                for (int i = x0; i <= x1; i += run[size_t(j) * size_t(w) + size_t(i)]) {
                    const size_t q = size_t(j) * size_t(w) + size_t(i);
                    // Neighbours mostly hold the same set: merging it again changes nothing.
                    if (f.id[q] != f.id[p] || f.occluders[q].empty() || f.occluders[q] == last)
                        continue;
                    set.merge(f.occluders[q]);
                    last = f.occluders[q];
                }
            out[p] = set;
        }
    });
    return out;
}

// One row of neighbourhoodVariances, from `rows`: the padded tap rows y - 1 to y + 1 as floats
// (the depth's slot too: its spread is not used). Built for AVX-512, AVX2 with FMA and plain
// x86-64, chosen once by the processor: a tap's 16 values are one, two or four registers.
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void
neighbourhoodVariancesRow(PreparedFrame& held, unsigned kept, int y, const float* rows) {
    const Frame& f = held.frame;
    constexpr int kChunks = kTapFloats / simd::kLanes;
    // Tap q's floats in `rows`, the first of which is tap tapIndex(-kApron, y - 1).
    const size_t first = held.tapIndex(-PreparedFrame::kApron, y - 1);
    auto values = [&](size_t q) { return rows + (q - first) * kTapFloats; };
    for (int x = 0; x < f.width; ++x) {
        const size_t q = held.tapIndex(x, y), p = size_t(y) * size_t(f.width) + size_t(x);
        // A tap's 16 floats as vectors (shifted by the centre's: keeps precision).
        simd::Floats c[kChunks], sum[kChunks] = {}, sum2[kChunks] = {};
        for (int h = 0; h < kChunks; ++h) c[h] = simd::load(values(q) + h * simd::kLanes);
        float own[kFieldCount] = {};
        int n = 0;
        for (int j = -1; j <= 1; ++j)
            for (int i = -1; i <= 1; ++i) {
                const size_t r = size_t(ptrdiff_t(q) + j * held.stride + i);
                if (held.tapIds[r] != held.tapIds[q]) continue;  // the apron never matches
                for (int h = 0; h < kChunks; ++h) {
                    const simd::Floats d = simd::load(values(r) + h * simd::kLanes) - c[h];
                    sum[h] += d;
                    sum2[h] += d * d;
                }
                if (kept) {
                    const size_t pr = size_t(ptrdiff_t(p) + j * f.width + i);
                    for (unsigned b = kept; b; b &= b - 1) {
                        const int k = std::countr_zero(b);
                        own[k] += f.fieldVariance[size_t(k)][pr];
                    }
                }
                ++n;
            }
        const float inv = 1.0f / float(n);
        float spread[kTapFloats];
        for (int h = 0; h < kChunks; ++h) {
            const simd::Floats mean = sum[h] * inv;
            simd::store(spread + h * simd::kLanes,
                        simd::max(sum2[h] * inv - mean * mean, simd::Floats{}));
        }
        for (int k = 0; k < kFieldCount; ++k) {
            float v = spread[3 * k] + spread[3 * k + 1] + spread[3 * k + 2];
            if (kept >> k & 1)
                v = own[k] * inv;
            else if (n <= 1)
                v = 0.0f;
            held.variance[size_t(k)][p] = v;
        }
    }
}

// Per pixel and field, the variance among the same-id pixels of its 3x3 neighbourhood (summed
// over R, G, B), from the prepared taps: the noise of one value where the renderer kept no
// variance. Texture counts as noise here, which errs towards averaging, as the paper's plain
// mean does. Where the renderer kept each pixel's own variance, it is the mean of those over
// the same neighbours instead (no texture in it): from 2 samples one pixel's is itself too
// noisy (measured on paper-wood frame 15 at 2 spp, it made the blend drop good predictions:
// predictable pixels 29.0 dB against 33.4 with no blend).
void neighbourhoodVariances(PreparedFrame& held) {
    const Frame& f = held.frame;
    unsigned kept = 0;  // bit k: the renderer kept field k's variance
    for (int k = 0; k < kFieldCount; ++k)
        if (!f.fieldVariance[size_t(k)].empty()) kept |= 1u << k;
    tbb::parallel_for(0, kFieldCount,
                      [&](int k) { held.variance[size_t(k)].resize(f.pixelCount()); });
    // The tap rows as floats once per row, by F16C where the processor has it, rather than
    // nine times per tap in the clones (which cannot name F16C's instructions).
    tbb::parallel_for(0, f.height, [&](int y) {
        thread_local std::vector<float> rows;
        const size_t taps = 3 * size_t(held.stride);
        rows.resize(taps * kTapFloats);
        // The taps' values one after another, without padding between the taps.
        static_assert(sizeof(TapValues) == kTapFloats * sizeof(uint16_t));
        const TapValues* from = &held.taps[held.tapIndex(-PreparedFrame::kApron, y - 1)];
        half::toFloats(from->v.data(), rows.data(), taps * kTapFloats);
        neighbourhoodVariancesRow(held, kept, y, rows.data());
    });
}

// The fields every pure background pixel holds, if they all hold the same.
std::optional<std::array<glm::vec3, kFieldCount>> constantBackgroundOf(const Frame& f) {
    std::optional<std::array<glm::vec3, kFieldCount>> value;
    for (size_t p = 0; p < f.pixelCount(); ++p) {
        if (f.id[p] != kBackgroundId || !(f.coverage.empty() || f.coverage[p] >= 1.0f)) continue;
        std::array<glm::vec3, kFieldCount> here;
        for (int k = 0; k < kFieldCount; ++k) here[size_t(k)] = f.fields[size_t(k)][p];
        if (!value)
            value = here;
        else if (here != *value)
            return std::nullopt;
    }
    return value;
}

template <class T>
void release(std::vector<T>& plane) {
    std::vector<T>().swap(plane);
}

// What prepareWaiting frees of a frame (see PreparedFrame::Stowed).
// `s` holds the beauty and the shadow as halves already.
void stow(Frame& f, PreparedFrame& held, PreparedFrame::Stowed s) {
    using Stowed = PreparedFrame::Stowed;
    for (int y = 0; y < f.height; ++y)
        for (int x = 0; x < f.width; ++x) {
            if (held.tapIds[held.tapIndex(x, y)] != kUnusableId) continue;
            const size_t p = size_t(y) * size_t(f.width) + size_t(x);
            std::array<glm::vec3, kFieldCount + 2> values;
            for (int k = 0; k < kFieldCount; ++k) values[size_t(k)] = f.fields[size_t(k)][p];
            values[Stowed::kFiltered] = held.filteredShadow[p];
            values[Stowed::kUnusableBeauty] = f.beauty[p];
            s.unusablePixels.push_back(uint32_t(p));
            s.unusableValues.push_back(values);
        }
    for (Image3& field : f.fields) release(field);
    release(f.beauty);
    release(held.filteredShadow);
    held.stowed = std::move(s);
}
template <class T>
size_t bytesOf(const std::vector<T>& plane) {
    return plane.capacity() * sizeof(T);
}
// A tap's depth as its bfloat16 (detail::tapDepth): only an object's usable taps are
// depth-tested, and the background's depth is never read.
uint16_t tapDepthBits(bool usable, float z) {
    return usable && std::isfinite(z) ? half::bfloatFromFloat(z) : 0;
}

// What a pair's key of a tap is made of (tapKey): taps of one class have one key in every pair.
struct TapClass {
    uint32_t id, lightMask, nearOccluders, mirrored;
    bool pure;
    bool operator==(const TapClass&) const = default;
};
TapClass tapClass(const PreparedFrame& held, int x, int y) {
    const Frame& f = held.frame;
    const size_t p = size_t(y) * size_t(f.width) + size_t(x);
    return {held.tapIds[held.tapIndex(x, y)], f.lightMask[p], held.nearOccluders.index[p],
            held.mirrored.index[p], f.coverage.empty() || f.coverage[p] >= 1.0f};
}

// A uniform block's code (detail::blockCode) from its depths' least and most.
uint8_t spreadCode(float low, float high) {
    if (!(low > 0.0f)) return detail::kUnknownSpread;
    const double units =
        std::ceil((double(high) - double(low)) / double(low) / double(detail::kBlockSpreadUnit));
    return units <= 253.0 ? uint8_t(1 + int(units)) : detail::kUnknownSpread;
}

// The 4x4 blocks' codes (detail::blockCode) of a prepared frame, a row of blocks at a time from
// each frame row's runs of four taps, which the four block rows that read a frame row share.
// Once per frame: plain loops over arrays, which GCC vectorises.
void fillBlockCodes(PreparedFrame& held) {
    const int w = held.frame.width, h = held.frame.height;
    held.blockCodes.assign(held.taps.size() + 3, detail::kMixedBlock);  // a gather reads 4 bytes
    if (w < 4 || h < 4) return;
    // A tap's class as two words: id, purity and lights; the two sets.
    struct Row {
        std::vector<uint64_t> first, second;
        std::vector<uint8_t> uniform;     // the 4 taps from x are of one class
        std::vector<uint8_t> below;       // the tap is of the class of the tap below it
        std::vector<uint8_t> same;        // the tap is of the class of its right neighbour
        std::vector<float> z, low, high;  // the taps' depths; the least and most of 4 from x
    };
    auto fillRow = [&](int y, Row& row) {
        const size_t n = size_t(w);
        for (auto* v : {&row.first, &row.second}) v->resize(n);
        for (auto* v : {&row.uniform, &row.below, &row.same}) v->resize(n);
        for (auto* v : {&row.z, &row.low, &row.high}) v->resize(n);
        for (int x = 0; x < w; ++x) {
            const TapClass c = tapClass(held, x, y);
            row.first[size_t(x)] =
                uint64_t(c.id) | uint64_t(c.pure) << 31 | uint64_t(c.lightMask) << 32;
            row.second[size_t(x)] = uint64_t(c.nearOccluders) | uint64_t(c.mirrored) << 32;
            // The tap's depth, from the frame's (a tenth of the bytes of the taps).
            const size_t p = size_t(y) * size_t(w) + size_t(x);
            const uint16_t bits = tapDepthBits(c.id != kUnusableId, held.frame.z[p]);
            row.z[size_t(x)] = std::bit_cast<float>(uint32_t(bits) << 16);
        }
        for (size_t x = 0; x + 1 < n; ++x)
            row.same[x] = row.first[x] == row.first[x + 1] && row.second[x] == row.second[x + 1];
        for (size_t x = 0; x + 3 < n; ++x) {
            row.uniform[x] = row.same[x] & row.same[x + 1] & row.same[x + 2];
            row.low[x] =
                std::min(std::min(row.z[x], row.z[x + 1]), std::min(row.z[x + 2], row.z[x + 3]));
            row.high[x] =
                std::max(std::max(row.z[x], row.z[x + 1]), std::max(row.z[x + 2], row.z[x + 3]));
        }
    };
    auto compareBelow = [&](Row& above, const Row& row) {
        for (size_t x = 0; x < size_t(w); ++x)
            above.below[x] = above.first[x] == row.first[x] && above.second[x] == row.second[x];
    };
    tbb::parallel_for(tbb::blocked_range<int>(0, h - 3, 16), [&](const tbb::blocked_range<int>& r) {
        Row rows[4];
        for (int y = r.begin(); y < r.end() + 3; ++y) {
            fillRow(y, rows[y % 4]);
            if (y > r.begin()) compareBelow(rows[(y - 1) % 4], rows[y % 4]);
            const int by = y - 3;  // the block row whose four frame rows are filled
            if (by < r.begin()) continue;
            const Row &r0 = rows[by % 4], &r1 = rows[(by + 1) % 4], &r2 = rows[(by + 2) % 4],
                      &r3 = rows[(by + 3) % 4];
            uint8_t* out = &held.blockCodes[held.tapIndex(0, by)];
            for (size_t x = 0; x + 3 < size_t(w); ++x) {
                if (!(r0.uniform[x] & r1.uniform[x] & r2.uniform[x] & r3.uniform[x] & r0.below[x] &
                      r1.below[x] & r2.below[x]))
                    continue;
                const float low =
                    std::min(std::min(r0.low[x], r1.low[x]), std::min(r2.low[x], r3.low[x]));
                const float high =
                    std::max(std::max(r0.high[x], r1.high[x]), std::max(r2.high[x], r3.high[x]));
                out[x] = spreadCode(low, high);
            }
        }
    });
}
}  // namespace

IdSetPlane internIdSets(const std::vector<IdSet>& plane) {
    IdSetPlane out;
    out.index.resize(plane.size());
    std::map<std::array<uint32_t, IdSet::kCapacity>, uint32_t> seen;
    uint32_t last = 0;
    for (size_t p = 0; p < plane.size(); ++p) {
        // Neighbours mostly hold the same set: look it up only when it changes.
        if (out.sets.empty() || !(plane[p] == out.sets[last])) {
            const auto [it, added] = seen.emplace(plane[p].ids, uint32_t(out.sets.size()));
            if (added) out.sets.push_back(plane[p]);
            last = it->second;
        }
        out.index[p] = last;
    }
    return out;
}

std::vector<IdSet> expandIdSets(const IdSetPlane& plane) {
    std::vector<IdSet> out(plane.size());
    for (size_t p = 0; p < out.size(); ++p) out[p] = plane[p];
    return out;
}

void keepOnlyPredictorData(PreparedFrame& held) {
    Frame& f = held.frame;
    release(f.beauty);
    for (Image3& field : f.fields) release(field);
    release(f.id);
    release(f.z);
    release(f.alpha);
    release(f.normal);
    held.occluders = IdSetPlane();
    held.stowed.reset();
    release(f.sampleCount);
    release(f.beautyVariance);
    for (std::vector<float>& v : f.fieldVariance) release(v);
    releaseTemporalInputs(held);
}

void releaseTemporalInputs(PreparedFrame& held) {
    for (std::vector<float>& v : held.variance) release(v);
    release(held.filteredShadow);
}

Frame takeRenderedPlanes(PreparedFrame& held) {
    Frame& f = held.frame;
    Frame out;
    out.index = f.index;
    out.width = f.width;
    out.height = f.height;
    out.beauty = std::move(f.beauty);
    out.fields = std::move(f.fields);
    out.id = std::move(f.id);
    out.coverage = f.coverage;  // a prediction from the frame reads it too
    out.fieldVariance = std::move(f.fieldVariance);
    out.samplesPerPixel = f.samplesPerPixel;
    out.ambient = f.ambient;
    keepOnlyPredictorData(held);
    return out;
}

size_t heldBytes(const PreparedFrame& held) {
    const Frame& f = held.frame;
    size_t bytes = bytesOf(f.beauty) + bytesOf(f.id) + bytesOf(f.z) + bytesOf(f.alpha) +
                   bytesOf(f.normal) + bytesOf(f.occluders) + bytesOf(f.mirrored) +
                   bytesOf(f.lightMask) + bytesOf(f.sampleCount) + bytesOf(f.beautyVariance) +
                   bytesOf(f.coverage) + bytesOf(held.filteredShadow) + bytesOf(held.taps) +
                   bytesOf(held.tapIds) + bytesOf(held.blockCodes) + held.nearOccluders.bytes() +
                   held.mirrored.bytes() + held.occluders.bytes();
    if (held.stowed)
        bytes += bytesOf(held.stowed->beautyAndShadow) + bytesOf(held.stowed->unusablePixels) +
                 bytesOf(held.stowed->unusableValues);
    for (int k = 0; k < kFieldCount; ++k)
        bytes += bytesOf(f.fields[size_t(k)]) + bytesOf(f.fieldVariance[size_t(k)]) +
                 bytesOf(held.variance[size_t(k)]);
    return bytes;
}

PreparedFrame prepareWaiting(Frame frame, const ShadowFilterOptions& shadow) {
    return prepareWaiting(std::move(frame), shadow, {});
}

PreparedFrame prepareWaiting(Frame frame, const ShadowFilterOptions& shadow,
                             std::vector<TapValues> recycled) {
    PreparedFrame held;
    held.taps = std::move(recycled);
    filterShadow(frame, shadow, held.filteredShadow);
    const int w = frame.width, h = frame.height, a = PreparedFrame::kApron;
    held.stride = w + 2 * a;
    // The row loop below writes every tap of the frame: only the apron is filled here (a
    // recycled plane of the right size is not written twice).
    held.taps.resize(size_t(held.stride) * size_t(h + 2 * a));
    held.tapIds.resize(held.taps.size());
    auto apron = [&](size_t from, size_t count) {
        std::fill_n(held.taps.begin() + ptrdiff_t(from), count, TapValues{});
        std::fill_n(held.tapIds.begin() + ptrdiff_t(from), count, kApronId);
    };
    apron(0, size_t(held.stride) * size_t(a));
    apron(held.tapIndex(-a, h), size_t(held.stride) * size_t(a));
    for (int y = 0; y < h; ++y) {
        apron(held.tapIndex(-a, y), size_t(a));
        apron(held.tapIndex(w, y), size_t(a));
    }
    using Stowed = PreparedFrame::Stowed;
    Stowed stowed;
    stowed.beautyAndShadow.resize(frame.pixelCount());
    // A row at a time: its values gathered as floats, then converted in one run (one call of
    // the F16C loop per row rather than two per pixel).
    tbb::parallel_for(0, h, [&](int y) {
        const size_t first = size_t(y) * size_t(w);
        std::vector<float> values(size_t(w) * kTapFloats), rendered(size_t(w) * 6);
        for (int x = 0; x < w; ++x) {
            const size_t p = first + size_t(x);
            float* v = &values[size_t(x) * kTapFloats];
            for (int k = 0; k < kFieldCount; ++k) {
                const glm::vec3 field =
                    k == int(Field::Shadow) ? held.filteredShadow[p] : frame.fields[k][p];
                for (int c = 0; c < 3; ++c) v[3 * k + c] = field[c];
            }
            v[kTapDepth] = 0.0f;
            // The beauty and the shadow as rendered, which only the frame's own denoising reads.
            const glm::vec3 beauty = frame.beauty[p], shadow = frame.field(Field::Shadow)[p];
            float* r = &rendered[size_t(x) * 6];
            for (int c = 0; c < 3; ++c) {
                r[Stowed::kBeauty + c] = beauty[c];
                r[Stowed::kShadow + c] = shadow[c];
            }
        }
        static_assert(sizeof(TapValues) == kTapFloats * sizeof(uint16_t));
        half::fromFloats(values.data(), held.taps[held.tapIndex(0, y)].v.data(), values.size());
        static_assert(sizeof(std::array<uint16_t, 6>) == 6 * sizeof(uint16_t));
        half::fromFloats(rendered.data(), stowed.beautyAndShadow[first].data(), rendered.size());
        for (int x = 0; x < w; ++x) {
            const size_t p = first + size_t(x), q = held.tapIndex(x, y);
            TapValues& t = held.taps[q];
            const std::array<uint16_t, 6>& kept = stowed.beautyAndShadow[p];
            bool usable = true;  // not NaN, nor beyond the half floats' range
            for (int i = 0; i < 3 * kFieldCount; ++i) usable &= half::finite(t.v[size_t(i)]);
            for (uint16_t v : kept) usable &= half::finite(v);
            // A tap of zero weight may still multiply its values: keep them finite.
            if (!usable) t.v.fill(0);
            t.v[kTapDepth] = tapDepthBits(usable, frame.z[p]);
            held.tapIds[q] = usable ? frame.id[p] : kUnusableId;
        }
    });
    // Side by side: the interning and the background's scan are serial (1080p: 7-11 and 4-8 ms).
    tbb::parallel_invoke(
        [&] { held.nearOccluders = internIdSets(nearOccludersOf(frame, shadow.radius + 1)); },
        [&] { held.mirrored = internIdSets(frame.mirrored); },
        [&] { held.occluders = internIdSets(frame.occluders); },
        [&] { held.constantBackground = constantBackgroundOf(frame); });
    release(frame.mirrored);
    release(frame.occluders);
    stow(frame, held, std::move(stowed));
    held.frame = std::move(frame);
    fillBlockCodes(held);
    return held;
}

void makeCurrent(PreparedFrame& held) {
    if (!held.stowed) return;
    Frame& f = held.frame;
    PreparedFrame::Stowed& s = *held.stowed;
    using Stowed = PreparedFrame::Stowed;
    const size_t n = f.pixelCount();
    // Cleared on every thread (1080p: 170 MB, 6 ms on one).
    Image3* planes[] = {&f.fields[0], &f.fields[1], &f.fields[2],        &f.fields[3],
                        &f.fields[4], &f.beauty,    &held.filteredShadow};
    static_assert(kFieldCount == 5);
    tbb::parallel_for(0, int(std::size(planes)), [&](int i) { planes[i]->resize(n); });
    // A row at a time, as prepareWaiting made them.
    tbb::parallel_for(0, f.height, [&](int y) {
        const size_t first = size_t(y) * size_t(f.width);
        std::vector<float> row(size_t(f.width) * kTapFloats), kept(size_t(f.width) * 6);
        half::toFloats(held.taps[held.tapIndex(0, y)].v.data(), row.data(), row.size());
        half::toFloats(s.beautyAndShadow[first].data(), kept.data(), kept.size());
        for (int x = 0; x < f.width; ++x) {
            const size_t p = first + size_t(x);
            const float* values = &row[size_t(x) * kTapFloats];
            for (int k = 0; k < kFieldCount; ++k) {
                Image3& plane = k == int(Field::Shadow) ? held.filteredShadow : f.fields[size_t(k)];
                plane[p] = glm::vec3(values[3 * k], values[3 * k + 1], values[3 * k + 2]);
            }
            const float* rendered = &kept[size_t(x) * 6];
            f.beauty[p] = glm::vec3(rendered[Stowed::kBeauty], rendered[Stowed::kBeauty + 1],
                                    rendered[Stowed::kBeauty + 2]);
            f.field(Field::Shadow)[p] =
                glm::vec3(rendered[Stowed::kShadow], rendered[Stowed::kShadow + 1],
                          rendered[Stowed::kShadow + 2]);
        }
    });
    for (size_t i = 0; i < s.unusablePixels.size(); ++i) {
        const size_t p = s.unusablePixels[i];
        for (int k = 0; k < kFieldCount; ++k)
            f.fields[size_t(k)][p] = s.unusableValues[i][size_t(k)];
        held.filteredShadow[p] = s.unusableValues[i][Stowed::kFiltered];
        f.beauty[p] = s.unusableValues[i][Stowed::kUnusableBeauty];
    }
    held.stowed.reset();
    neighbourhoodVariances(held);
}

PreparedFrame prepareFrame(Frame frame, const ShadowFilterOptions& shadow) {
    PreparedFrame held = prepareWaiting(std::move(frame), shadow);
    makeCurrent(held);
    return held;
}

namespace detail {

uint8_t blockCode(const PreparedFrame& held, size_t q) {
    const int x0 = int(q % size_t(held.stride)) - PreparedFrame::kApron,
              y0 = int(q / size_t(held.stride)) - PreparedFrame::kApron;
    if (x0 < 0 || y0 < 0 || x0 + 3 >= held.frame.width || y0 + 3 >= held.frame.height)
        return kMixedBlock;  // the 4x4 reaches the apron
    const TapClass first = tapClass(held, x0, y0);
    float low = INFINITY, high = -INFINITY;
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i) {
            if (!(tapClass(held, x0 + i, y0 + j) == first)) return kMixedBlock;
            const float z = tapDepth(held.taps[held.tapIndex(x0 + i, y0 + j)]);
            low = std::min(low, z);
            high = std::max(high, z);
        }
    return spreadCode(low, high);
}

PixelPoint pixelPoint(const PreparedFrame& cur, const CameraUnprojection& camera, int x, int y) {
    const Frame& f = cur.frame;
    const size_t p = size_t(y) * f.width + x;
    const uint32_t id = f.id[p];
    const float depth = f.z[p];
    PixelPoint pt;
    if (id >= f.transforms.model.size() || cur.tapIds[cur.tapIndex(x, y)] == kUnusableId) return pt;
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

namespace {
// The largest angle, in degrees, by which the eye or a light turns about object `id`'s origin,
// seen in the object's own frame, from frame a to frame b.
float largestTurnAbout(uint32_t id, const FrameTransforms& a, const FrameTransforms& b) {
    if (id >= a.model.size() || id >= b.model.size()) return 180.0f;
    const glm::mat4 toA = glm::inverse(a.model[id]), toB = glm::inverse(b.model[id]);
    auto turn = [&](const glm::vec3& worldA, const glm::vec3& worldB) {
        const glm::vec3 da = glm::vec3(toA * glm::vec4(worldA, 1.0f)),
                        db = glm::vec3(toB * glm::vec4(worldB, 1.0f));
        const float la = glm::length(da), lb = glm::length(db);
        if (!(la > 0.0f) || !(lb > 0.0f)) return 180.0f;
        return glm::degrees(std::acos(std::clamp(glm::dot(da, db) / (la * lb), -1.0f, 1.0f)));
    };
    float largest = turn(glm::vec3(glm::inverse(a.view)[3]), glm::vec3(glm::inverse(b.view)[3]));
    for (size_t l = 0; l < a.light.size() && l < b.light.size(); ++l)
        largest = std::max(largest, turn(glm::vec3(a.light[l][3]), glm::vec3(b.light[l][3])));
    return largest;
}

// The key of a predictor tap (kKeyShift) of object `id`.
uint32_t tapKey(const PairMotion& m, uint32_t id, uint32_t lightMask, const IdSet& nearOccluders,
                const IdSet& mirrored, bool pure) {
    if (!m.hasId(id)) return kUnusableId << kKeyShift;  // the tap never passes the id test
    uint32_t bits = m.lightsMoveWith(id, lightMask) ? kLightsMove : 0;
    if (m.setMovesWith(id, nearOccluders)) bits |= kOccludersMove;
    if (m.setMovesWith(id, mirrored)) bits |= kMirroredMove;
    if (pure) bits |= kPure;
    return id << kKeyShift | bits;
}
}  // namespace

PairPredictor::PairPredictor(const PreparedFrame& current, const PreparedFrame& pred,
                             float spotTurnDegrees)
    : predictor(&pred), motion(current.frame.transforms, pred.frame.transforms) {
    const Frame& f = pred.frame;
    const PairMotion& m = motion;
    keys.assign(pred.tapIds.size(), kApronId << kKeyShift);
    tbb::parallel_for(0, f.height, [&](int y) {
        // A pixel mostly has its left neighbour's id, lights, sets and purity, and so its key.
        TapClass last{kApronId, 0, 0, 0, false};
        uint32_t lastKey = 0;
        for (int x = 0; x < f.width; ++x) {
            const size_t q = pred.tapIndex(x, y);
            const TapClass in = tapClass(pred, x, y);
            if (!(in == last)) {
                last = in;
                lastKey = tapKey(m, in.id, in.lightMask, pred.nearOccluders.sets[in.nearOccluders],
                                 pred.mirrored.sets[in.mirrored], in.pure);
            }
            keys[q] = lastKey;
        }
    });
    const size_t ids = m.objectClass.size();
    eyeMoves.resize(ids);
    allLightsMove.resize(ids);
    spotNearlyStill.assign(ids, 0);
    sameView = true;
    for (uint32_t id = 0; id < ids; ++id) {
        eyeMoves[id] = m.eyeMovesWith(id);
        allLightsMove[id] = m.allLightsMoveWith(id);
        sameView = sameView && eyeMoves[id];
        if (spotTurnDegrees > 0.0f && id != kBackgroundId && m.hasId(id))
            spotNearlyStill[id] = largestTurnAbout(id, current.frame.transforms,
                                                   pred.frame.transforms) <= spotTurnDegrees;
    }
}

namespace {

// Where a pixel's point lands in a predictor frame, the local map J there (eq. 3, 6, 7) and
// what the depth test expects of the taps.
struct Placement {
    glm::vec2 pj{0.0f};
    bool unwarped = true;                  // J is near enough the identity for the plain 4x4
    glm::mat2 Kinv{1.0f};                  // where warped: the inverse of the kernel's map
    int x0 = 0, x1 = -1, y0 = 0, y1 = -1;  // and the bounding box of its parallelogram
    bool testDepth = false;                // an object's point (not the background)
    float depth = 0.0f;                    // the point's camera depth in the predictor frame
    glm::vec2 depthSlope{0.0f};            // its change per predictor pixel
    float depthTolerance = 0.0f;
};

// The warped kernel: J with each singular value clamped to [1, maxFootprint], so the kernel
// never falls between pixel centres, and the predictor pixels it can reach.
void warpedFootprint(const glm::mat2& J, const DenoiseOptions& options, int w, int h,
                     Placement& pl) {
    const Svd2 dec = svd(J);
    const glm::vec2 sig = glm::clamp(dec.sigma, glm::vec2(1.0f), glm::vec2(options.maxFootprint));
    const glm::mat2 K = dec.u * glm::mat2(sig.x, 0.0f, 0.0f, sig.y) * glm::transpose(dec.v);
    pl.Kinv = dec.v * glm::mat2(1.0f / sig.x, 0.0f, 0.0f, 1.0f / sig.y) * glm::transpose(dec.u);
    // Every predictor pixel centre inside the parallelogram pj + u k1 + v k2, |u|, |v| < 2;
    // beyond the apron the kernel is cut off.
    const float ex = 2.0f * (std::fabs(K[0].x) + std::fabs(K[1].x));
    const float ey = 2.0f * (std::fabs(K[0].y) + std::fabs(K[1].y));
    const int a = PreparedFrame::kApron;
    pl.x0 = std::max(-a, int(std::ceil(pl.pj.x - ex - 0.5f)));
    pl.x1 = std::min(w - 1 + a, int(std::floor(pl.pj.x + ex - 0.5f)));
    pl.y0 = std::max(-a, int(std::ceil(pl.pj.y - ey - 0.5f)));
    pl.y1 = std::min(h - 1 + a, int(std::floor(pl.pj.y + ey - 0.5f)));
}

// Where J magnifies by little and turns by little, the plain 4x4 stands in for the warped
// kernel (at up to 1.5x magnification it measured the same or higher SNR on every test shot).
// maxSkew is sin(DenoiseOptions::unwarpedTurnDegrees).
bool isUnwarped(const glm::mat2& J, const glm::vec2& sigma, const DenoiseOptions& options,
                float maxSkew) {
    const float trace = J[0][0] + J[1][1], skew = J[0][1] - J[1][0];  // rotation atan2(skew, trace)
    const bool turns = !(trace > 0.0f) || glm::determinant(J) <= 0.0f ||
                       std::fabs(skew) > maxSkew * std::sqrt(trace * trace + skew * skew);
    return sigma.x <= options.unwarpedMagnification && !turns;
}

// The placement in one frame, or the status saying why there is none.
__attribute__((always_inline)) inline PredictStatus place(const PixelPoint& point, uint32_t id,
                                                          const PairPredictor& pair,
                                                          const DenoiseOptions& options,
                                                          float maxSkew, Placement& pl) {
    const PairMotion& m = pair.motion;
    if (!point.valid || !m.hasId(id)) return PredictStatus::Offscreen;
    const int w = pair.predictor->frame.width, h = pair.predictor->frame.height;
    const glm::mat4& S = m.worldToScreen[id];
    const glm::vec4 s = S * point.X, s1 = S * point.X1, s2 = S * point.X2;
    if (!(s.w > 0.0f) || !(s1.w > 0.0f) || !(s2.w > 0.0f)) return PredictStatus::Offscreen;
    pl.pj = glm::vec2(s) / s.w;
    if (!(pl.pj.x >= 0.0f && pl.pj.x < float(w) && pl.pj.y >= 0.0f && pl.pj.y < float(h)))
        return PredictStatus::Offscreen;

    // J maps the current frame's pixel vectors to the predictor's (eq. 6, 7).
    const glm::mat2 J(glm::vec2(s1) / s1.w - pl.pj, glm::vec2(s2) / s2.w - pl.pj);
    const glm::vec2 sigma = singularValues(J);
    // M = J^-1 has a singular value above the threshold: the predictor holds only low
    // frequencies here and would blur the result.
    if (!(sigma.y >= 1.0f / options.svThreshold)) return PredictStatus::Singular;
    pl.unwarped = isUnwarped(J, sigma, options, maxSkew);
    if (!pl.unwarped) warpedFootprint(J, options, w, h, pl);

    // Camera depth is clip w. Its change per current pixel, mapped to predictor pixels by J^-T.
    pl.testDepth = id != kBackgroundId;
    if (pl.testDepth) {
        pl.depth = s.w;
        pl.depthSlope = glm::transpose(glm::inverse(J)) * glm::vec2(s1.w - s.w, s2.w - s.w);
        pl.depthTolerance =
            options.depthTolerance * s.w + std::fabs(pl.depthSlope.x) + std::fabs(pl.depthSlope.y);
    }
    return PredictStatus::Accepted;
}

// The sums of one prediction's taps and the outcome of their tests.
// A tap's 16 values as simd::Floats (one AVX-512 register in a GCC build, four SSE ones in
// clang's); the auto-vectoriser does not see through the tap loops.
struct Taps16 {
    static constexpr int kChunks = kTapFloats / simd::kLanes;
    simd::Floats acc[kChunks] = {};
    void addScaled(float w, const TapValues& t) {
        for (int h = 0; h < kChunks; ++h) acc[h] += w * tapChunk(t, h);
    }
    void add(const Taps16& other) {
        for (int h = 0; h < kChunks; ++h) acc[h] += other.acc[h];
    }
    void storeScaled(float s, float* out) const {
        for (int h = 0; h < kChunks; ++h) simd::store(out + h * simd::kLanes, acc[h] * s);
    }
    // Chunk h of a tap's values as floats, the depth's slot as zero.
    [[gnu::always_inline]] static simd::Floats tapChunk(const TapValues& t, int h) {
        simd::Floats v = half::loadHalves(t.v.data() + h * simd::kLanes);
        if (h == kChunks - 1) v[simd::kLanes - 1] = 0.0f;
        return v;
    }
};

struct TapSums {
    Taps16 acc;
    float weight = 0.0f;
    uint32_t moves = kMoveBits;
    bool mismatch = false, occluded = false;
};

// One tap of weight w at predictor pixel (cx, cy). A tap of (nearly) zero weight contributes
// nothing to eq. 5, so its id does not matter either: at a pixel centre only the centre tap
// of the 4x4 counts (1e-4 allows for the rounding of the predicted position).
__attribute__((always_inline)) inline void addTap(const PairPredictor& pair, const Placement& pl,
                                                  uint32_t id, bool pure, int cx, int cy, float w,
                                                  TapSums& s) {
    if (std::fabs(w) < 1e-4f) return;
    const PreparedFrame& pred = *pair.predictor;
    const size_t q = pred.tapIndex(cx, cy);
    const uint32_t key = pair.keys[q], tapId = key >> kKeyShift;
    if (tapId == kApronId) return;  // outside the frame: the kernel is cut off
    // The transformation-number test (eq. 5); a pure pixel also refuses a mixed tap, whose
    // jittered samples saw another object than its centre's id says.
    if (tapId != id || (pure && !(key & kPure))) {
        s.mismatch = true;
        return;
    }
    if (pl.testDepth) {
        const glm::vec2 d(float(cx) + 0.5f - pl.pj.x, float(cy) + 0.5f - pl.pj.y);
        const float expected = pl.depth + glm::dot(pl.depthSlope, d);
        if (!(std::fabs(tapDepth(pred.taps[q]) - expected) <= pl.depthTolerance)) s.occluded = true;
    }
    s.moves &= key;
    s.acc.addScaled(w, pred.taps[q]);
    s.weight += w;
}

__attribute__((always_inline)) inline void sumTaps(const PairPredictor& pair, const Placement& pl,
                                                   uint32_t id, bool pure, float a, TapSums& s) {
    const glm::vec2 pj = pl.pj;
    if (pl.unwarped) {
        const int bx = int(std::floor(pj.x - 0.5f)) - 1, by = int(std::floor(pj.y - 0.5f)) - 1;
        float wx[4], wy[4];
        for (int i = 0; i < 4; ++i) {
            wx[i] = keysCubic(pj.x - (float(bx + i) + 0.5f), a);
            wy[i] = keysCubic(pj.y - (float(by + i) + 0.5f), a);
        }
        // The 16 taps' tests without a branch per tap, then their sums: a tap that does not
        // count (negligible weight, or in the apron) gets weight 0 and passes every test.
        const PreparedFrame& pred = *pair.predictor;
        const size_t base = pred.tapIndex(bx, by), stride = size_t(pred.stride);
        float w[16];
        bool bad = false, hidden = false;
        uint32_t moves = kMoveBits;
        const uint32_t purity = pure ? kPure : 0;
        for (int t = 0; t < 16; ++t) {
            const int i = t & 3, j = t >> 2;
            const size_t q = base + size_t(j) * stride + size_t(i);
            const uint32_t key = pair.keys[q], tapId = key >> kKeyShift;
            const float wt = wx[i] * wy[j];
            const bool counts = std::fabs(wt) >= 1e-4f && tapId != kApronId;
            bad |= counts & ((tapId != id) | ((key & purity) != purity));
            if (pl.testDepth) {
                const float dx = float(bx + i) + 0.5f - pj.x, dy = float(by + j) + 0.5f - pj.y;
                const float expected = pl.depth + pl.depthSlope.x * dx + pl.depthSlope.y * dy;
                hidden |=
                    counts & !(std::fabs(tapDepth(pred.taps[q]) - expected) <= pl.depthTolerance);
            }
            moves &= counts ? key : kMoveBits;
            w[t] = counts ? wt : 0.0f;
        }
        s.mismatch = bad;
        s.occluded = hidden;
        s.moves = moves;
        if (bad) return;
        for (int t = 0; t < 16; ++t) {
            s.acc.addScaled(w[t], pred.taps[base + size_t(t >> 2) * stride + size_t(t & 3)]);
            s.weight += w[t];
        }
        return;
    }
    // The warped kernel (eq. 6, 7): every candidate centre c mapped back by K^-1.
    for (int cy = pl.y0; cy <= pl.y1; ++cy) {
        const float dy = float(cy) + 0.5f - pj.y;
        for (int cx = pl.x0; cx <= pl.x1; ++cx) {
            const glm::vec2 uv = pl.Kinv * glm::vec2(float(cx) + 0.5f - pj.x, dy);
            if (std::fabs(uv.x) >= 2.0f || std::fabs(uv.y) >= 2.0f) continue;
            addTap(pair, pl, id, pure, cx, cy, keysCubic(uv.x, a) * keysCubic(uv.y, a), s);
        }
    }
}

}  // namespace

// The kernel stage of one placed prediction. Inlined into filterTile's clones, so that each
// carries it for its vector width.
// Written into `r` (its status, and its values and moves where accepted), not returned: the
// tile loop keeps one Prediction rather than zeroing and copying 64 bytes per prediction.
__attribute__((always_inline)) inline void predictPlaced(const Placement& pl, uint32_t id,
                                                         bool pure, const PairPredictor& pair,
                                                         const DenoiseOptions& options,
                                                         Prediction& r) {
    TapSums s;
    sumTaps(pair, pl, id, pure && !pair.sameView, options.kernelA, s);
    if (s.mismatch) {
        r.status = PredictStatus::IdMismatch;
    } else if (s.occluded) {
        r.status = PredictStatus::Occluded;
    } else if (!(s.weight > 1e-3f)) {
        r.status = PredictStatus::Offscreen;  // only cut-off taps: nothing to interpolate
    } else {
        r.status = PredictStatus::Accepted;
        s.acc.storeScaled(1.0f / s.weight, r.values);
        r.moves = s.moves;
    }
}

__attribute__((always_inline)) inline Prediction predictInline(const PixelPoint& point, uint32_t id,
                                                               bool pure, const PairPredictor& pair,
                                                               const DenoiseOptions& options,
                                                               float maxSkew) {
    Placement pl;
    const PredictStatus placed = place(point, id, pair, options, maxSkew, pl);
    if (placed != PredictStatus::Accepted) {
        Prediction r;
        r.status = placed;
        return r;
    }
    Prediction r;
    predictPlaced(pl, id, pure, pair, options, r);
    return r;
}

Prediction predict(const PixelPoint& point, uint32_t id, bool pure, const PairPredictor& pair,
                   const DenoiseOptions& options) {
    return predictInline(point, id, pure, pair, options,
                         std::sin(glm::radians(options.unwarpedTurnDegrees)));
}

namespace {

constexpr int kMaxTilePixels = kTileWidth * kTileWidth;

// One pixel of a tile: what every pair's prediction of it needs, and the running sums.
// startPixel() writes every member: the constructor leaves them (64 pixels, 38 KB a tile).
struct TilePixel {
    PixelPoint point;
    size_t p;
    uint32_t id;
    bool pure;
    bool still;  // a pure pixel of a constant background: nothing to average
    // Per value as the taps hold them (field k's channels at 3k..3k+2), so that a prediction
    // is blended as one vector; a field's variance, weight and counts are repeated over its
    // three channels and read at 3k. Value 15 is no field's.
    alignas(64) int32_t ownZero[kTapFloats];  // all bits: the field is zero as rendered
    alignas(64) float own[kTapFloats];        // the pixel's fields (the shadow filtered)
    alignas(64) float variance[kTapFloats];
    alignas(64) float sum[kTapFloats];  // the weighted accepted predictions
    alignas(64) float weight[kTapFloats];
    alignas(64) int32_t count[kTapFloats], unpredictable[kTapFloats];
    // The tile's estimate of the predictions' shared bias.
    alignas(64) float bias2[kTapFloats];
    int offscreen, idMismatch, singular, occluded;
};

// The fields of an accepted prediction that are rbm-predictable from the pair's frame
// (docs: the predictability rules), as bits.
__attribute__((always_inline)) inline unsigned predictableFields(const PreparedFrame& cur,
                                                                 const PairPredictor& pair,
                                                                 const Prediction& pr,
                                                                 const TilePixel& t) {
    const PairMotion& m = pair.motion;
    const Frame& f = cur.frame;
    // The lights that lit the point in either frame must move with it.
    const bool lightsMove = (pr.moves & kLightsMove) && m.lightsMoveWith(t.id, f.lightMask[t.p]);
    const bool eyeMoves = pair.eyeMoves[t.id];
    unsigned take = 1u << int(Field::Albedo) | 1u << int(Field::Emission);
    if (lightsMove && (pr.moves & kOccludersMove) && m.setMovesWith(t.id, cur.nearOccluders[t.p]))
        take |= 1u << int(Field::Shadow);
    if ((lightsMove && eyeMoves) || pair.spotNearlyStill[t.id]) take |= 1u << int(Field::Spot);
    if (eyeMoves && pair.allLightsMove[t.id] && (pr.moves & kMirroredMove) &&
        m.setMovesWith(t.id, cur.mirrored[t.p]))
        take |= 1u << int(Field::Reflection);
    return take;
}

// The bias the accepted predictions share, per field, estimated over the tile's pixels of
// each id and written to TilePixel::bias2. A cubic resampling softens the texture the same way
// in every predictor frame, so its errors do not average out as the noise does: the mean of W
// predictions has error v / W + B^2 against the pixel's v, and where B^2 is not small against
// v / W (many samples per pixel) the pixel should keep more of its own value. One pixel's
// |mean - own|^2 - v - v / W estimates B^2 with a noise as large as v; the tile's pixels of
// one id pool it, and the estimate's own spread (one standard deviation) is taken off so that
// at low spp, where B^2 << v, it stays at zero. Only for the fields whose variance the
// renderer kept (more than one sample a pixel): elsewhere v is the neighbourhood's spread,
// texture included, which is meant to err towards averaging (penumbra shot at 1 spp: -0.13 dB
// on predictable pixels with the estimate, none without).
void estimateSharedBias(const PreparedFrame& cur, std::span<TilePixel> tile) {
    constexpr int kSlots = 4;  // the ids of a tile: most have one or two
    for (int k = 0; k < kFieldCount; ++k) {
        if (cur.frame.fieldVariance[size_t(k)].empty()) continue;
        uint32_t ids[kSlots];
        float sum[kSlots] = {}, noise[kSlots] = {};
        int n[kSlots] = {}, used = 0;
        auto slotOf = [&](uint32_t id) {
            for (int s = 0; s < used; ++s)
                if (ids[s] == id) return s;
            if (used == kSlots) return -1;
            ids[used] = id;
            return used++;
        };
        for (const TilePixel& t : tile) {
            const float w = t.weight[3 * k], v = t.variance[3 * k];
            if (t.still || !(w > 0.0f) || !(v > 0.0f)) continue;
            const int s = slotOf(t.id);
            if (s < 0) continue;
            const int l = 3 * k;
            float d2 = 0.0f;
            for (int c = 0; c < 3; ++c)
                d2 += (t.sum[l + c] / w - t.own[l + c]) * (t.sum[l + c] / w - t.own[l + c]);
            const float expected = v + v / w;  // the noise of own and of the mean
            sum[s] += d2 - expected;
            noise[s] += expected;
            ++n[s];
        }
        for (TilePixel& t : tile) {
            const int s = t.still || !(t.weight[3 * k] > 0.0f) ? -1 : slotOf(t.id);
            if (s < 0 || n[s] == 0) continue;
            // With 3 channels one pixel's d2 has a standard deviation of sqrt(2/3) its mean.
            const float spread = std::sqrt(2.0f / (3.0f * float(n[s]))) * noise[s] / float(n[s]);
            for (int c = 0; c < 3; ++c)
                t.bias2[3 * k + c] = std::max(0.0f, sum[s] / float(n[s]) - spread);
        }
    }
}

}  // namespace

// The tile kernel, built for AVX-512, for AVX2 with FMA and for plain x86-64 (denoise/isa.h;
// FMA is on in this file).
#define MCNR_KERNEL "denoise/tile_kernel.inc"
#include "denoise/isa_builds.inc"

namespace {
// The build of the tile kernel this processor runs (denoise/isa.h).
struct TileKernel {
    decltype(&plain::filterTile) filterTile;
    decltype(&plain::predictTile) predictTile;
};
TileKernel tileKernel() {
    switch (processorIsa()) {
        case Isa::Avx512:
            return {&avx512::filterTile, &avx512::predictTile};
        case Isa::Avx2:
            return {&avx2::filterTile, &avx2::predictTile};
        case Isa::Plain:
            break;
    }
    return {&plain::filterTile, &plain::predictTile};
}
}  // namespace

void filterTile(const PreparedFrame& cur, std::span<const PairPredictor> pairs,
                const CameraUnprojection& camera, const DenoiseOptions& options,
                bool stillBackground, int x0, int y0, int x1, int y1, DenoisedFrame& out) {
    tileKernel().filterTile(cur, pairs, camera, options, stillBackground, x0, y0, x1, y1, out);
}

void predictTile(const PreparedFrame& cur, const PairPredictor& pair,
                 const CameraUnprojection& camera, const DenoiseOptions& options, int x0, int y0,
                 int x1, int y1, std::span<Prediction> out) {
    tileKernel().predictTile(cur, pair, camera, options, x0, y0, x1, y1, out);
}

}  // namespace detail

PredictedFrame predictFrame(const PreparedFrame& current, const PreparedFrame& predictor,
                            const DenoiseOptions& options) {
    const Frame& f = current.frame;
    const detail::PairPredictor pair(current, predictor);
    const CameraUnprojection camera(f.transforms);
    PredictedFrame out;
    out.status.resize(f.pixelCount());
    for (Image3& field : out.fields) field.assign(f.pixelCount(), glm::vec3(0.0f));
    for (int y = 0; y < f.height; ++y)
        for (int x = 0; x < f.width; ++x) {
            const size_t p = size_t(y) * f.width + x;
            const bool pure = f.coverage.empty() || f.coverage[p] >= 1.0f;
            const detail::Prediction pr = detail::predict(detail::pixelPoint(current, camera, x, y),
                                                          f.id[p], pure, pair, options);
            out.status[p] = pr.status;
            for (int k = 0; k < kFieldCount; ++k)
                out.fields[k][p] =
                    glm::vec3(pr.values[3 * k], pr.values[3 * k + 1], pr.values[3 * k + 2]);
        }
    return out;
}

}  // namespace mcnr
