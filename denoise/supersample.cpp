#include "supersample.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "denoise/noise_estimate.h"

namespace mcnr {
namespace {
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

// The base frames' worth of a field's value: the values the temporal mean averaged, or what
// the spatial stage estimated, at most n. The stage's estimate counts the noise it removed,
// not all of the blur it may have added (its estimate of that is itself noisy), so a filtered
// value is trusted as far as a full window's mean, no further.
float effectiveCount(const DenoisedFrame& d, int field, size_t p, int window) {
    const std::vector<float>& effective = d.effectiveCount[size_t(field)];
    const float accepted = float(d.acceptance[size_t(field)].accepted[p]);
    return effective.empty() ? accepted : std::max(accepted, std::min(effective[p], float(window)));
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
                        const Image3& field = noisy.fields[size_t(k)];
                        // A noisy pixel is the mean of baseSpp samples; on an id boundary its
                        // samples also differ by the object they saw.
                        const glm::vec3 v =
                            (localVariance(noisy, field, x, y, radius) * float(baseSpp) +
                             betweenIdVariance(noisy, field, x, y, radius, baseSpp)) *
                            weight[k] * weight[k];
                        out[p].field[size_t(k)] = v.x + v.y + v.z;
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
                    if (d.acceptance[size_t(k)].accepted[p] >= window) continue;
                    sum += double(variance[p].field[size_t(k)]) /
                           (double(effectiveCount(d, k, p, window)) * baseSpp + double(e));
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

Frame mergeSupersampled(const DenoisedFrame& d, const Frame& noisy, const Frame& extra, int window,
                        int baseSpp) {
    if (extra.width != d.frame.width || extra.height != d.frame.height ||
        extra.sampleCount.size() != extra.pixelCount())
        throw std::invalid_argument("mergeSupersampled: the extra samples do not match the frame");
    if (noisy.width != d.frame.width || noisy.height != d.frame.height)
        throw std::invalid_argument("mergeSupersampled: the noisy frame does not match the frame");
    Frame out = d.frame;
    out.sampleCount = extra.sampleCount;
    const float base = float(baseSpp);
    tbb::parallel_for(0, out.height, [&](int y) {
        for (size_t p = size_t(y) * size_t(out.width), end = p + size_t(out.width); p < end; ++p) {
            const float e = float(extra.sampleCount[p]);
            if (e == 0.0f) continue;
            // The rendered samples and the extra ones combined by count, fields and beauty.
            std::array<glm::vec3, kFieldCount> rendered;
            for (int k = 0; k < kFieldCount; ++k) {
                rendered[k] = (base * noisy.fields[k][p] + e * extra.fields[k][p]) / (base + e);
                if (d.acceptance[size_t(k)].accepted[p] >= window) continue;
                const float worth = effectiveCount(d, k, p, window) * base;
                out.fields[k][p] =
                    (worth * d.frame.fields[k][p] + e * extra.fields[k][p]) / (worth + e);
            }
            // Recomposed as the denoiser does, about the samples' own beauty: at a silhouette
            // the product of the mean albedo and the mean shadow is not the mean product.
            const glm::vec3 beauty = (base * noisy.beauty[p] + e * extra.beauty[p]) / (base + e);
            out.beauty[p] = beauty + compose(out, p) - compose(rendered, noisy.ambient);
            out.alpha[p] = (base * d.frame.alpha[p] + e * extra.alpha[p]) / (base + e);
        }
    });
    return out;
}

}  // namespace mcnr
