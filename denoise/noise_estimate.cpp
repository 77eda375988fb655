#include "noise_estimate.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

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

std::array<Image3, kFieldCount> pixelNoises(const Frame& frame, int radius) {
    std::array<Image3, kFieldCount> out;
    for (Image3& v : out) v.resize(frame.pixelCount());
    tbb::parallel_for(0, frame.height, [&](int y) {
        for (int k = 0; k < kFieldCount; ++k)
            for (int x = 0; x < frame.width; ++x)
                out[size_t(k)][size_t(y) * size_t(frame.width) + size_t(x)] =
                    pixelNoise(frame, k, x, y, radius);
    });
    return out;
}

}  // namespace mcnr
