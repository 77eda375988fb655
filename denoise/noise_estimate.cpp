#include "noise_estimate.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "denoise/isa.h"
#include "denoise/simd.h"
#include "denoise/uninitialised.h"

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
    // Written where the noise is asked for and `radius` around it, not elsewhere.
    UninitialisedVector<uint32_t> id;
    std::array<UninitialisedVector<float>, 3 * kFieldCount> channel;
    std::array<UninitialisedVector<float>, kFieldCount> own;  // empty where the frame has none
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

// Every block of rows [0, rows) of a frame `width` wide.
BlockMask everyBlock(int width, int rows) {
    BlockMask all(kLanes, 0, rows, 0, width);
    all.setAll();
    return all;
}

// The planes of rows [firstRow, lastRow), padded by the frame's own rows within `radius` of
// them (and the padding beyond the frame's edges), written where field k's noise is asked for
// (need[k], rows from firstRow) and within `radius` of it.
Planes planesOf(const Frame& f, int radius, int firstRow, int lastRow,
                std::span<const BlockMask> need) {
    Planes pl;
    pl.radius = radius;
    pl.firstRow = firstRow;
    pl.stride = (f.width + kLanes - 1) / kLanes * kLanes + 2 * radius;
    const int rows = lastRow - firstRow, columns = pl.stride - 2 * radius;
    const size_t size = size_t(pl.stride) * size_t(rows + 2 * radius);
    pl.id.resize(size);
    for (auto& c : pl.channel) c.resize(size);
    for (size_t k = 0; k < size_t(kFieldCount); ++k)
        if (f.fieldVariance[k].size() == f.pixelCount()) pl.own[k].resize(size);
    pl.blocks = Planes::blockOf(f.width + kLanes + 8) + 1;  // every block zeroAround reads
    for (auto& flags : pl.nonZero) flags.assign(size_t(pl.blocks) * size_t(rows + 2 * radius), 0);
    std::array<BlockMask, kFieldCount> fill;
    BlockMask any(kLanes, -radius, rows + radius, -radius, columns + radius);
    for (size_t k = 0; k < size_t(kFieldCount); ++k) {
        fill[k] = need[k]
                      .resized(-radius, rows + radius, -radius, columns + radius)
                      .dilated(radius, radius);
        any |= fill[k];
    }
    tbb::parallel_for(-radius, rows + radius, [&](int row) {
        const int y = firstRow + row;
        const bool rowInside = y >= 0 && y < f.height;
        auto inside = [&](int x) { return rowInside && x >= 0 && x < f.width; };
        any.forRuns(row, -radius, columns + radius, [&](int x0, int x1) {
            for (int x = x0; x < x1; ++x)
                pl.id[pl.at(x, y)] =
                    inside(x) ? f.id[size_t(y) * size_t(f.width) + size_t(x)] : kOutside;
        });
        for (size_t k = 0; k < size_t(kFieldCount); ++k)
            fill[k].forRuns(row, -radius, columns + radius, [&](int x0, int x1) {
                for (int x = x0; x < x1; ++x) {
                    const size_t q = pl.at(x, y), p = size_t(y) * size_t(f.width) + size_t(x);
                    const glm::vec3 v = inside(x) ? f.fields[k][p] : glm::vec3(0.0f);
                    for (int c = 0; c < 3; ++c) pl.channel[3 * k + size_t(c)][q] = v[c];
                    bool nonZero = v != glm::vec3(0.0f);  // NaN is not zero
                    if (!pl.own[k].empty()) {
                        const float own = inside(x) ? f.fieldVariance[k][p] : 0.0f;
                        pl.own[k][q] = own;
                        nonZero |= own != 0.0f;
                    }
                    if (nonZero) pl.nonZero[k][pl.blockAt(x, y)] = 1;
                }
            });
    });
    return pl;
}

// pixelNoise() for kLanes pixels of a row, built for AVX-512, AVX2 with FMA and plain x86-64.
#define MCNR_KERNEL "denoise/noise_kernel.inc"
#include "denoise/isa_builds.inc"
MCNR_ISA_DISPATCH(noiseBlock)

}  // namespace

// pixelNoise() for every field, 16 pixels at a time over planes of the frame's channels: the
// same neighbours and the same sums, to within rounding (FMA, and the renderer's variances
// summed in float rather than double), tested against pixelNoise().
std::array<Image3, kFieldCount> pixelNoises(const Frame& f, int radius) {
    return pixelNoises(f, radius, 0, f.height);
}

std::array<Image3, kFieldCount> pixelNoises(const Frame& f, int radius, int firstRow, int lastRow) {
    if (firstRow < 0 || lastRow > f.height || firstRow > lastRow)
        throw std::invalid_argument("pixelNoises: rows out of the frame");
    const BlockMask all = everyBlock(f.width, lastRow - firstRow);
    const std::array<BlockMask, kFieldCount> need = {all, all, all, all, all};
    return pixelNoises(f, radius, firstRow, lastRow, need);
}

std::array<Image3, kFieldCount> pixelNoises(const Frame& f, int radius, int firstRow, int lastRow,
                                            std::span<const BlockMask> need) {
    if (radius < 0 || radius > 8) throw std::invalid_argument("noise radius: expected 0 to 8");
    if (firstRow < 0 || lastRow > f.height || firstRow > lastRow)
        throw std::invalid_argument("pixelNoises: rows out of the frame");
    if (need.size() != size_t(kFieldCount) || need[0].width() != kLanes)
        throw std::invalid_argument("pixelNoises: expected a mask of kLanes blocks per field");
    std::array<Image3, kFieldCount> out;
    // Zeroed on every thread: one thread took 6 ms of a 1080p push's bands doing it. A field
    // whose noise is asked for nowhere has none.
    tbb::parallel_for(0, kFieldCount, [&](int k) {
        if (need[size_t(k)].any())
            out[size_t(k)].resize(size_t(lastRow - firstRow) * size_t(f.width));
    });
    const Planes planes = planesOf(f, radius, firstRow, lastRow, need);
    tbb::parallel_for(firstRow, lastRow, [&](int y) {
        for (int x0 = 0; x0 < f.width; x0 += kLanes) {
            unsigned fields = 0;
            for (int k = 0; k < kFieldCount; ++k)
                fields |= unsigned(need[size_t(k)].at(y - firstRow, x0 / kLanes)) << k;
            if (fields) noiseBlock(f, planes, x0, y, fields, out);
        }
    });
    return out;
}

}  // namespace mcnr
