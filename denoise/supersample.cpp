#include "supersample.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mcnr {
namespace {
glm::vec3 compose(const Frame& f, size_t p) {
    return f.field(Field::Albedo)[p] * (f.ambient + f.field(Field::Shadow)[p]) +
           f.field(Field::Emission)[p] + f.field(Field::Reflection)[p] + f.field(Field::Spot)[p];
}

std::vector<uint32_t> windowPasses(const DenoisedFrame& d, int window, int baseSpp) {
    const size_t n = d.frame.pixelCount();
    std::vector<uint32_t> extra(n, 0u);
    for (size_t p = 0; p < n; ++p) {
        int fewest = window;
        for (const FieldAcceptance& a : d.acceptance) fewest = std::min(fewest, int(a.accepted[p]));
        extra[p] = uint32_t(std::max(0, window - fewest) * baseSpp);
    }
    return extra;
}

// The variance of one noisy pixel value of a field, from its neighbours with the same
// transformation number (all neighbours when fewer than 4 share it), summed over R, G, B.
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

// Per pixel and field, the variance of one base sample's contribution to the beauty.
struct SampleVariance {
    std::array<float, kFieldCount> field{};
};

std::vector<SampleVariance> sampleVariances(const DenoisedFrame& d, const Frame& noisy, int baseSpp,
                                            int radius) {
    const Frame& den = d.frame;
    std::vector<SampleVariance> out(den.pixelCount());
    tbb::parallel_for(
        tbb::blocked_range<int>(0, den.height), [&](const tbb::blocked_range<int>& rows) {
            for (int y = rows.begin(); y < rows.end(); ++y)
                for (int x = 0; x < den.width; ++x) {
                    const size_t p = size_t(y) * size_t(den.width) + size_t(x);
                    // d beauty / d field, per channel, at the denoised values.
                    const glm::vec3 albedo = den.field(Field::Albedo)[p];
                    const glm::vec3 weight[kFieldCount] = {
                        den.ambient + den.field(Field::Shadow)[p], glm::vec3(1.0f), albedo,
                        glm::vec3(1.0f), glm::vec3(1.0f)};
                    for (int k = 0; k < kFieldCount; ++k) {
                        const glm::vec3 v =
                            localVariance(noisy, noisy.fields[size_t(k)], x, y, radius) *
                            weight[k] * weight[k];
                        // A noisy pixel is the mean of baseSpp samples.
                        out[p].field[size_t(k)] = (v.x + v.y + v.z) * float(baseSpp);
                    }
                }
        });
    return out;
}

std::vector<uint32_t> noiseMatched(const DenoisedFrame& d, const Frame& noisy, int window,
                                   int baseSpp, const SupersampleOptions& options) {
    if (noisy.width != d.frame.width || noisy.height != d.frame.height)
        throw std::invalid_argument(
            "extraSamplesFor: the noisy frame does not match the denoised one");
    const size_t n = d.frame.pixelCount();
    const std::vector<SampleVariance> variance = sampleVariances(d, noisy, baseSpp, options.radius);
    // The target: the frame's mean residual variance had every field been averaged over n frames.
    double total = 0.0;
    for (const SampleVariance& v : variance)
        for (float f : v.field) total += f;
    const double target = total / double(std::max<size_t>(n, 1)) / double(window * baseSpp);
    const uint32_t cap = uint32_t(options.maxPasses * baseSpp);

    std::vector<uint32_t> extra(n, 0u);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t p = r.begin(); p < r.end(); ++p) {
            // Expected residual variance after e extra samples, over the fields not fully averaged.
            auto residual = [&](uint32_t e) {
                double sum = 0.0;
                for (int k = 0; k < kFieldCount; ++k) {
                    const int a = d.acceptance[size_t(k)].accepted[p];
                    if (a >= window) continue;
                    sum += double(variance[p].field[size_t(k)]) / double(a * baseSpp + int(e));
                }
                return sum;
            };
            if (residual(0) <= target) continue;
            if (residual(cap) > target) {
                extra[p] = cap;
                continue;
            }
            uint32_t lo = 0, hi = cap;  // residual(lo) > target >= residual(hi)
            while (hi - lo > 1) {
                const uint32_t mid = lo + (hi - lo) / 2;
                (residual(mid) > target ? lo : hi) = mid;
            }
            extra[p] = hi;
        }
    });
    return extra;
}
}  // namespace

std::vector<uint32_t> extraSamplesFor(const DenoisedFrame& d, const Frame& noisy, int window,
                                      int baseSpp, const SupersampleOptions& options) {
    if (options.model == SupersampleModel::WindowPasses) return windowPasses(d, window, baseSpp);
    return noiseMatched(d, noisy, window, baseSpp, options);
}

Frame mergeSupersampled(const DenoisedFrame& d, const Frame& extra, int window, int baseSpp) {
    if (extra.width != d.frame.width || extra.height != d.frame.height ||
        extra.sampleCount.size() != extra.pixelCount())
        throw std::invalid_argument("mergeSupersampled: the extra samples do not match the frame");
    Frame out = d.frame;
    out.sampleCount = extra.sampleCount;
    for (size_t p = 0; p < out.pixelCount(); ++p) {
        const float e = float(extra.sampleCount[p]);
        if (e == 0.0f) continue;
        for (int k = 0; k < kFieldCount; ++k) {
            const int a = d.acceptance[size_t(k)].accepted[p];
            if (a >= window) continue;
            const float base = float(a * baseSpp);
            out.fields[k][p] = (base * d.frame.fields[k][p] + e * extra.fields[k][p]) / (base + e);
        }
        out.beauty[p] = d.frame.beauty[p] + compose(out, p) - compose(d.frame, p);
        const float base = float(baseSpp);
        out.alpha[p] = (base * d.frame.alpha[p] + e * extra.alpha[p]) / (base + e);
    }
    return out;
}

}  // namespace mcnr
