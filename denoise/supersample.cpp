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
    const std::array<Image3, kFieldCount> noise = pixelNoises(noisy, radius);
    std::vector<SampleVariance> out(den.pixelCount());
    tbb::parallel_for(tbb::blocked_range<int>(0, den.height),
                      [&](const tbb::blocked_range<int>& rows) {
                          for (int y = rows.begin(); y < rows.end(); ++y)
                              for (int x = 0; x < den.width; ++x) {
                                  const size_t p = size_t(y) * size_t(den.width) + size_t(x);
                                  // d beauty / d field, per channel, at the denoised values.
                                  const glm::vec3 albedo = den.field(Field::Albedo)[p];
                                  const glm::vec3 weight[kFieldCount] = {
                                      den.ambient + den.field(Field::Shadow)[p], glm::vec3(1.0f),
                                      albedo, glm::vec3(1.0f), glm::vec3(1.0f)};
                                  for (int k = 0; k < kFieldCount; ++k) {
                                      const Image3& field = noisy.fields[size_t(k)];
                                      // A noisy pixel is the mean of baseSpp samples; on an id
                                      // boundary its samples also differ by the object they saw.
                                      const glm::vec3 v =
                                          (noise[size_t(k)][p] * float(baseSpp) +
                                           betweenIdVariance(noisy, field, x, y, radius, baseSpp)) *
                                          weight[k] * weight[k];
                                      out[p].field[size_t(k)] = v.x + v.y + v.z;
                                  }
                              }
                      });
    return out;
}

// Per pixel, the expected residual variance in the beauty after e extra samples, over the
// fields not averaged over the whole window: sum_k V_k / (c_k + e), c_k the field's worth in
// samples. Convex and decreasing in e.
struct PixelResidual {
    std::array<double, kFieldCount> variance{};  // V_k, 0 for fields fully averaged
    std::array<double, kFieldCount> worth{};     // c_k
    double allFields = 0.0;  // sum of V_k over every field, those fully averaged included
    double operator()(uint32_t e) const {
        double sum = 0.0;
        for (int k = 0; k < kFieldCount; ++k)
            if (variance[size_t(k)] > 0.0)
                sum += variance[size_t(k)] / (worth[size_t(k)] + double(e));
        return sum;
    }
    // The fewest extra samples (at most cap) whose next sample would lower the residual by no
    // more than `gain`: the residual's marginal gain falls with e, so bisection finds it.
    uint32_t samplesForGain(double gain, uint32_t cap) const {
        auto next = [&](uint32_t e) { return (*this)(e) - (*this)(e + 1); };
        if (next(0) <= gain) return 0;
        if (next(cap - 1) > gain) return cap;
        uint32_t lo = 0, hi = cap - 1;  // next(lo) > gain >= next(hi)
        while (hi - lo > 1) {
            const uint32_t mid = lo + (hi - lo) / 2;
            (next(mid) > gain ? lo : hi) = mid;
        }
        return hi;
    }
};

std::vector<PixelResidual> pixelResiduals(const DenoisedFrame& d, const Frame& noisy, int window,
                                          int baseSpp, int radius) {
    const std::vector<SampleVariance> variance = sampleVariances(d, noisy, baseSpp, radius);
    std::vector<PixelResidual> out(variance.size());
    tbb::parallel_for(size_t(0), out.size(), [&](size_t p) {
        for (int k = 0; k < kFieldCount; ++k) {
            out[p].allFields += double(variance[p].field[size_t(k)]);
            if (d.acceptance[size_t(k)].accepted[p] >= window) continue;
            out[p].variance[size_t(k)] = double(variance[p].field[size_t(k)]);
            out[p].worth[size_t(k)] = double(effectiveCount(d, k, p, window)) * baseSpp;
        }
    });
    return out;
}

// The frame's mean residual variance had every field been averaged over n frames: the noise
// level the equalising model brings each pixel down to.
double equalisedTarget(const std::vector<PixelResidual>& r, int window, int baseSpp) {
    double total = 0.0;
    for (const PixelResidual& p : r) total += p.allFields;
    return total / double(std::max<size_t>(r.size(), 1)) / double(window * baseSpp);
}

// Each pixel's residual brought down to the target (samples where the noise is, capped).
std::vector<uint32_t> equalised(const std::vector<PixelResidual>& r, double target, uint32_t cap) {
    std::vector<uint32_t> extra(r.size(), 0u);
    tbb::parallel_for(size_t(0), r.size(), [&](size_t p) {
        if (r[p](0) <= target) return;
        if (r[p](cap) > target) {
            extra[p] = cap;
            return;
        }
        uint32_t lo = 0, hi = cap;  // residual(lo) > target >= residual(hi)
        while (hi - lo > 1) {
            const uint32_t mid = lo + (hi - lo) / 2;
            (r[p](mid) > target ? lo : hi) = mid;
        }
        extra[p] = hi;
    });
    return extra;
}

// The pixels with a residual to lower (a field not averaged over the whole window), in order, in
// blocks of kBlock pixels. The rest have none whatever their samples (about 95% of paper-wood's
// pixels), so the searches below skip them; the blocks are kept so that every sum adds the same
// terms in the same order as over all pixels (a skipped pixel adds an exact 0).
struct ActivePixels {
    static constexpr size_t kBlock = 4096;
    std::vector<uint32_t> pixels;
    std::vector<size_t> blockBegin;  // per block, its first entry in pixels; then pixels.size()

    explicit ActivePixels(const std::vector<PixelResidual>& r) {
        for (size_t p = 0; p < r.size(); ++p) {
            if (p % kBlock == 0) blockBegin.push_back(pixels.size());
            const auto& v = r[p].variance;
            if (std::any_of(v.begin(), v.end(), [](double x) { return x > 0.0; }))
                pixels.push_back(uint32_t(p));
        }
        blockBegin.push_back(pixels.size());
    }
    size_t blocks() const { return blockBegin.size() - 1; }
};

// The sum of the residuals for given extra samples, in a fixed order whatever the threads.
double totalResidual(const std::vector<PixelResidual>& r, const ActivePixels& active,
                     const std::vector<uint32_t>& extra) {
    std::vector<double> partial(active.blocks(), 0.0);
    tbb::parallel_for(size_t(0), partial.size(), [&](size_t b) {
        for (size_t i = active.blockBegin[b]; i < active.blockBegin[b + 1]; ++i) {
            const uint32_t p = active.pixels[i];
            partial[b] += r[p](extra[p]);
        }
    });
    double sum = 0.0;
    for (double s : partial) sum += s;
    return sum;
}

// The fewest samples for the frame's expected squared error that equalising would reach: a
// sample goes where it lowers the error most, so every pixel takes samples until the next
// one's gain falls below one threshold, found by bisection (the classic allocation in
// proportion to the noise's standard deviation, not its variance).
std::vector<uint32_t> fewestRays(const std::vector<PixelResidual>& r, const ActivePixels& active,
                                 double budget, uint32_t cap) {
    std::vector<uint32_t> extra(r.size(), 0u);
    auto allocate = [&](double gain) {
        tbb::parallel_for(size_t(0), active.pixels.size(), [&](size_t i) {
            const uint32_t p = active.pixels[i];
            extra[p] = r[p].samplesForGain(gain, cap);
        });
        return totalResidual(r, active, extra);
    };
    double lo = 0.0, hi = 0.0;  // the gain threshold: allocate(hi) > budget >= allocate(lo)
    for (uint32_t p : active.pixels) hi = std::max(hi, r[p](0) - r[p](1));
    if (hi <= 0.0 || allocate(hi) <= budget) return std::vector<uint32_t>(r.size(), 0u);
    for (int i = 0; i < 60 && hi - lo > 1e-9 * hi; ++i) {
        const double mid = 0.5 * (lo + hi);
        (allocate(mid) > budget ? hi : lo) = mid;
    }
    allocate(lo);
    return extra;
}

std::vector<uint32_t> noiseModel(const DenoisedFrame& d, const Frame& noisy, int window,
                                 int baseSpp, const SupersampleOptions& options) {
    if (noisy.width != d.frame.width || noisy.height != d.frame.height)
        throw std::invalid_argument(
            "extraSamplesFor: the noisy frame does not match the denoised one");
    const std::vector<PixelResidual> r = pixelResiduals(d, noisy, window, baseSpp, options.radius);
    const uint32_t cap = uint32_t(std::max(options.maxPasses * baseSpp, 0));
    if (cap == 0) return std::vector<uint32_t>(r.size(), 0u);
    std::vector<uint32_t> extra =
        equalised(r, options.errorScale * equalisedTarget(r, window, baseSpp), cap);
    if (options.model == SupersampleModel::NoiseEqualised) return extra;
    const ActivePixels active(r);
    return fewestRays(r, active, totalResidual(r, active, extra), cap);
}
}  // namespace

std::vector<uint32_t> extraSamplesFor(const DenoisedFrame& d, const Frame& noisy, int window,
                                      int baseSpp, const SupersampleOptions& options) {
    if (options.model == SupersampleModel::WindowPasses) return windowPasses(d, window, baseSpp);
    return noiseModel(d, noisy, window, baseSpp, options);
}

namespace {
void checkMergeSizes(const Frame& denoised, const Frame& noisy, const Frame& extra) {
    if (extra.width != denoised.width || extra.height != denoised.height ||
        extra.sampleCount.size() != extra.pixelCount())
        throw std::invalid_argument("mergeSupersampled: the extra samples do not match the frame");
    if (noisy.width != denoised.width || noisy.height != denoised.height)
        throw std::invalid_argument("mergeSupersampled: the noisy frame does not match the frame");
}

// `out` holds the denoised frame's images and becomes the final frame; `d` gives the acceptance
// and effective counts. Each pixel reads its own denoised values before it writes them.
void mergeInto(Frame& out, const DenoisedFrame& d, const Frame& noisy, const Frame& extra,
               int window, int baseSpp) {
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
                    (worth * out.fields[k][p] + e * extra.fields[k][p]) / (worth + e);
            }
            // Recomposed as the denoiser does, about the samples' own beauty: at a silhouette
            // the product of the mean albedo and the mean shadow is not the mean product.
            const glm::vec3 beauty = (base * noisy.beauty[p] + e * extra.beauty[p]) / (base + e);
            out.beauty[p] = beauty + compose(out, p) - compose(rendered, noisy.ambient);
            out.alpha[p] = (base * out.alpha[p] + e * extra.alpha[p]) / (base + e);
        }
    });
}
}  // namespace

Frame mergeSupersampled(const DenoisedFrame& d, const Frame& noisy, const Frame& extra, int window,
                        int baseSpp) {
    checkMergeSizes(d.frame, noisy, extra);
    Frame out = d.frame;
    mergeInto(out, d, noisy, extra, window, baseSpp);
    return out;
}

Frame mergeSupersampledInPlace(DenoisedFrame& d, const Frame& noisy, const Frame& extra, int window,
                               int baseSpp) {
    checkMergeSizes(d.frame, noisy, extra);
    Frame out = std::move(d.frame);
    d.frame = Frame();
    d.frame.index = out.index;
    mergeInto(out, d, noisy, extra, window, baseSpp);
    return out;
}

}  // namespace mcnr
