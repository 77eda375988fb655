#include "noise_estimate.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "denoise/simd.h"

namespace mcnr {

glm::vec3 localVariance(const Frame& f, const Image3& field, int x, int y, int radius) {
    const size_t centre = size_t(y) * size_t(f.width) + size_t(x);
    const glm::vec3 c = field[centre];  // shifted sums keep float precision
    for (int pass = 0; pass < 2; ++pass) {
        glm::vec3 sum(0.0f), sum2(0.0f);
        int count = 0;
        for (int j = std::max(0, y - radius); j <= std::min(f.height - 1, y + radius); ++j)
            for (int i = std::max(0, x - radius); i <= std::min(f.width - 1, x + radius); ++i) {
                const size_t q = size_t(j) * size_t(f.width) + size_t(i);
                if (pass == 0 && f.id[q] != f.id[centre]) continue;
                const glm::vec3 v = field[q] - c;
                sum += v;
                sum2 += v * v;
                ++count;
            }
        if (count >= 4 || pass == 1) {
            const glm::vec3 mean = sum / float(count);
            return glm::max(sum2 / float(count) - mean * mean, glm::vec3(0.0f));
        }
    }
    return glm::vec3(0.0f);
}

glm::vec3 betweenIdVariance(const Frame& f, const Image3& field, int x, int y, int radius,
                            int spp) {
    const size_t centre = size_t(y) * size_t(f.width) + size_t(x);
    const bool recorded = f.coverage.size() == f.pixelCount();
    bool boundary = recorded && f.coverage[centre] < 1.0f;
    for (int j = std::max(0, y - 1); j <= std::min(f.height - 1, y + 1); ++j)
        for (int i = std::max(0, x - 1); i <= std::min(f.width - 1, x + 1); ++i)
            boundary |= f.id[size_t(j) * size_t(f.width) + size_t(i)] != f.id[centre];
    if (!boundary) return glm::vec3(0.0f);
    glm::vec3 own(0.0f), other(0.0f);
    int owns = 0, others = 0;
    for (int j = std::max(0, y - radius); j <= std::min(f.height - 1, y + radius); ++j)
        for (int i = std::max(0, x - radius); i <= std::min(f.width - 1, x + radius); ++i) {
            const size_t q = size_t(j) * size_t(f.width) + size_t(i);
            if (q == centre) continue;
            if (f.id[q] == f.id[centre]) {
                own += field[q];
                ++owns;
            } else {
                other += field[q];
                ++others;
            }
        }
    if (owns == 0 || others == 0) return glm::vec3(0.0f);
    const glm::vec3 difference = own / float(owns) - other / float(others);
    const float hits =
        recorded ? std::round(std::clamp(f.coverage[centre], 0.0f, 1.0f) * float(spp)) : float(spp);
    const float c = (hits + 0.5f) / (float(spp) + 1.0f);
    return c * (1.0f - c) * difference * difference;
}

glm::vec3 pixelNoise(const Frame& f, int k, int x, int y, int radius) {
    const Image3& field = f.fields[size_t(k)];
    const glm::vec3 local = localVariance(f, field, x, y, radius);
    const std::vector<float>& own = f.fieldVariance[size_t(k)];
    if (own.size() != f.pixelCount()) return local;
    const size_t centre = size_t(y) * size_t(f.width) + size_t(x);
    for (int pass = 0; pass < 2; ++pass) {  // the neighbours localVariance() takes
        double sum = 0.0;
        int count = 0;
        for (int j = std::max(0, y - radius); j <= std::min(f.height - 1, y + radius); ++j)
            for (int i = std::max(0, x - radius); i <= std::min(f.width - 1, x + radius); ++i) {
                const size_t q = size_t(j) * size_t(f.width) + size_t(i);
                if (pass == 0 && f.id[q] != f.id[centre]) continue;
                sum += double(own[q]);
                ++count;
            }
        if (count >= 4 || pass == 1) {
            const float total = float(sum / double(count));
            const float shares = local.x + local.y + local.z;
            return shares > 0.0f ? total * local / shares : glm::vec3(total / 3.0f);
        }
    }
    return local;
}

namespace {

using simd::Floats;
using simd::kLanes;
using simd::Mask;
constexpr uint32_t kOutside = 0xffffffffu;  // the padding: no pixel of the frame

// A frame's channels as planes padded by `radius` on every side and to whole blocks of
// kLanes pixels, so that every neighbour of every lane is a plain load.
struct Planes {
    int radius = 0, stride = 0;
    int firstRow = 0;  // the frame's row that the planes' first unpadded row holds
    std::vector<uint32_t> id;
    std::array<std::vector<float>, 3 * kFieldCount> channel;
    std::array<std::vector<float>, kFieldCount> own;  // empty where the frame has none
    // Per field, padded row and block of kLanes columns (and blocks enough either side for
    // the largest radius, 8): 1 where a value or renderer's variance of the field is not zero.
    // A block whose neighbourhood is all zero (most of the emission, the reflection away from
    // mirrors) has zero noise, and its sums are skipped.
    static constexpr int kBlockPad = (8 + kLanes - 1) / kLanes;
    int blocks = 0;  // per padded row
    std::array<std::vector<uint8_t>, kFieldCount> nonZero;
    size_t at(int x, int y) const {
        return size_t(y - firstRow + radius) * size_t(stride) + size_t(x + radius);
    }
    // The block of column x (-8 <= x), counted from the padding's first.
    static int blockOf(int x) { return (x + kBlockPad * kLanes) / kLanes; }
    size_t blockAt(int x, int y) const {
        return size_t(y - firstRow + radius) * size_t(blocks) + size_t(blockOf(x));
    }
    // Every value of field k within `radius` of the block starting at x0 in row y is zero.
    bool zeroAround(int k, int x0, int y) const {
        const int from = blockOf(x0 - radius), to = blockOf(x0 + kLanes - 1 + radius);
        for (int j = y - radius; j <= y + radius; ++j) {
            const uint8_t* row =
                &nonZero[size_t(k)][size_t(j - firstRow + radius) * size_t(blocks)];
            for (int b = from; b <= to; ++b)
                if (row[b]) return false;
        }
        return true;
    }
};

// The planes of rows [firstRow, lastRow), padded by the frame's own rows within `radius` of
// them (and the padding beyond the frame's edges).
Planes planesOf(const Frame& f, int radius, int firstRow, int lastRow) {
    Planes pl;
    pl.radius = radius;
    pl.firstRow = firstRow;
    pl.stride = (f.width + kLanes - 1) / kLanes * kLanes + 2 * radius;
    const int rows = lastRow - firstRow + 2 * radius;
    const size_t size = size_t(pl.stride) * size_t(rows);
    pl.id.assign(size, kOutside);
    for (auto& c : pl.channel) c.assign(size, 0.0f);
    for (int k = 0; k < kFieldCount; ++k)
        if (f.fieldVariance[size_t(k)].size() == f.pixelCount())
            pl.own[size_t(k)].assign(size, 0.0f);
    pl.blocks = Planes::blockOf(f.width + kLanes + 8) + 1;  // every block zeroAround reads
    for (auto& flags : pl.nonZero) flags.assign(size_t(pl.blocks) * size_t(rows), 0);
    tbb::parallel_for(
        std::max(0, firstRow - radius), std::min(f.height, lastRow + radius), [&](int y) {
            for (int x = 0; x < f.width; ++x) {
                const size_t p = size_t(y) * size_t(f.width) + size_t(x), q = pl.at(x, y);
                pl.id[q] = f.id[p];
                for (int k = 0; k < kFieldCount; ++k) {
                    const glm::vec3 v = f.fields[size_t(k)][p];
                    for (int c = 0; c < 3; ++c) pl.channel[size_t(3 * k + c)][q] = v[c];
                    bool nonZero = v != glm::vec3(0.0f);  // NaN is not zero
                    if (!pl.own[size_t(k)].empty()) {
                        pl.own[size_t(k)][q] = f.fieldVariance[size_t(k)][p];
                        nonZero |= f.fieldVariance[size_t(k)][p] != 0.0f;
                    }
                    if (nonZero) pl.nonZero[size_t(k)][pl.blockAt(x, y)] = 1;
                }
            }
        });
    return pl;
}

// The neighbourhood's sums for one channel of a block: over the same-id neighbours and over
// all of them, shifted by the centre's value.
struct Sums {
    Floats same{}, same2{}, all{}, all2{};
};

// pixelNoise() for kLanes pixels of a row from x0 on, written into `out`. Built for AVX-512,
// AVX2 with FMA and plain x86-64; a processor always runs the same clone.
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void noiseBlock(
    const Frame& f, const Planes& pl, int x0, int y, std::array<Image3, kFieldCount>& out) {
    const size_t outRow = size_t(y - pl.firstRow) * size_t(f.width);
    const int r = pl.radius, side = 2 * r + 1, taps = side * side;
    const size_t p0 = pl.at(x0, y);
    const simd::Ints centreId = simd::loadInts(&pl.id[p0]);
    // Which neighbours share the centre's id, which are in the frame, and how many of each.
    Mask same[17 * 17], inside[17 * 17];
    Floats sameCount{}, allCount{};
    Mask allSame = simd::Ints{} - 1;
    for (int t = 0; t < taps; ++t) {
        const size_t q = size_t(ptrdiff_t(p0) + ptrdiff_t(t / side - r) * pl.stride + t % side - r);
        const simd::Ints id = simd::loadInts(&pl.id[q]);
        inside[t] = id != simd::Ints{} + int32_t(kOutside);
        same[t] = (id == centreId) & inside[t];
        sameCount += simd::select(same[t], simd::broadcast(1.0f), Floats{});
        allCount += simd::select(inside[t], simd::broadcast(1.0f), Floats{});
        allSame &= same[t];
    }
    // Inside an object every neighbour of every lane shares its id: then the sums over the
    // same-id neighbours and over all of them are the same sums, made once without masks.
    const bool uniform = !simd::any(~allSame);
    // localVariance() takes all neighbours when fewer than 4 share the id.
    const Mask useSame = sameCount >= 4.0f;
    const Floats count = simd::select(useSame, sameCount, allCount);
    const Floats inverse = 1.0f / simd::max(count, simd::broadcast(1.0f));
    const int lanes = std::min(kLanes, f.width - x0);
    for (int k = 0; k < kFieldCount; ++k) {
        Image3& o = out[size_t(k)];
        if (pl.zeroAround(k, x0, y)) {  // every sum below would be zero
            for (int l = 0; l < lanes; ++l) o[outRow + size_t(x0 + l)] = glm::vec3(0.0f);
            continue;
        }
        // The three channels in one walk over the taps, which reads each tap's masks once.
        const std::vector<float>* planes[3] = {&pl.channel[size_t(3 * k)],
                                               &pl.channel[size_t(3 * k + 1)],
                                               &pl.channel[size_t(3 * k + 2)]};
        Floats centre[3];
        for (int c = 0; c < 3; ++c) centre[c] = simd::load(&(*planes[c])[p0]);
        Sums s[3];
        auto tap = [&](int t, int c) {
            const size_t q =
                size_t(ptrdiff_t(p0) + ptrdiff_t(t / side - r) * pl.stride + t % side - r);
            return simd::load(&(*planes[c])[q]) - centre[c];
        };
        if (uniform) {
            for (int t = 0; t < taps; ++t)
                for (int c = 0; c < 3; ++c) {
                    const Floats d = tap(t, c);
                    s[c].same += d;
                    s[c].same2 += d * d;
                }
        } else {
            for (int t = 0; t < taps; ++t)
                for (int c = 0; c < 3; ++c) {
                    const Floats d = tap(t, c);
                    const Floats a = simd::select(inside[t], d, Floats{}),
                                 b = simd::select(same[t], d, Floats{});
                    s[c].all += a;
                    s[c].all2 += a * a;
                    s[c].same += b;
                    s[c].same2 += b * b;
                }
        }
        Floats local[3];
        for (int c = 0; c < 3; ++c) {
            if (uniform) {
                s[c].all = s[c].same;
                s[c].all2 = s[c].same2;
            }
            const Floats sum = simd::select(useSame, s[c].same, s[c].all),
                         sum2 = simd::select(useSame, s[c].same2, s[c].all2);
            const Floats mean = sum * inverse;
            local[c] = simd::max(sum2 * inverse - mean * mean, Floats{});
        }
        Floats result[3] = {local[0], local[1], local[2]};
        if (!pl.own[size_t(k)].empty()) {
            Floats ownSame{}, ownAll{};
            auto own = [&](int t) {
                const size_t q =
                    size_t(ptrdiff_t(p0) + ptrdiff_t(t / side - r) * pl.stride + t % side - r);
                return simd::load(&pl.own[size_t(k)][q]);
            };
            if (uniform) {
                for (int t = 0; t < taps; ++t) ownSame += own(t);
                ownAll = ownSame;
            } else {
                for (int t = 0; t < taps; ++t) {
                    ownAll += simd::select(inside[t], own(t), Floats{});
                    ownSame += simd::select(same[t], own(t), Floats{});
                }
            }
            const Floats mine = simd::select(useSame, ownSame, ownAll) * inverse;
            const Floats shares = local[0] + local[1] + local[2];
            const Mask shared = shares > 0.0f;
            const Floats split = mine / simd::select(shared, shares, simd::broadcast(1.0f));
            for (int c = 0; c < 3; ++c)
                result[c] = simd::select(shared, split * local[c], mine * (1.0f / 3.0f));
        }
        for (int l = 0; l < lanes; ++l)
            o[outRow + size_t(x0 + l)] = glm::vec3(result[0][l], result[1][l], result[2][l]);
    }
}

}  // namespace

// pixelNoise() for every field, 16 pixels at a time over planes of the frame's channels: the
// same neighbours and the same sums, to within rounding (FMA, and the renderer's variances
// summed in float rather than double), tested against pixelNoise().
std::array<Image3, kFieldCount> pixelNoises(const Frame& f, int radius) {
    return pixelNoises(f, radius, 0, f.height);
}

std::array<Image3, kFieldCount> pixelNoises(const Frame& f, int radius, int firstRow, int lastRow) {
    if (radius < 0 || radius > 8) throw std::invalid_argument("noise radius: expected 0 to 8");
    if (firstRow < 0 || lastRow > f.height || firstRow > lastRow)
        throw std::invalid_argument("pixelNoises: rows out of the frame");
    std::array<Image3, kFieldCount> out;
    for (Image3& v : out) v.resize(size_t(lastRow - firstRow) * size_t(f.width));
    const Planes planes = planesOf(f, radius, firstRow, lastRow);
    tbb::parallel_for(firstRow, lastRow, [&](int y) {
        for (int x0 = 0; x0 < f.width; x0 += kLanes) noiseBlock(f, planes, x0, y, out);
    });
    return out;
}

}  // namespace mcnr
