#include "supersample.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <utility>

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

// Per field, the variance of one base sample's contribution to pixel (x, y)'s beauty.
struct SampleVariance {
    std::array<float, kFieldCount> field{};
};

// `noise` holds pixelNoises() of rows firstRow on.
struct BandNoise {
    int firstRow = 0;
    std::array<Image3, kFieldCount> noise;
};

SampleVariance sampleVariance(const DenoisedFrame& d, const Frame& noisy, const BandNoise& band,
                              int baseSpp, int radius, int x, int y) {
    const Frame& den = d.frame;
    const size_t p = size_t(y) * size_t(den.width) + size_t(x);
    const size_t inBand = size_t(y - band.firstRow) * size_t(den.width) + size_t(x);
    // d beauty / d field, per channel, at the denoised values.
    const glm::vec3 albedo = den.field(Field::Albedo)[p];
    const glm::vec3 weight[kFieldCount] = {den.ambient + den.field(Field::Shadow)[p],
                                           glm::vec3(1.0f), albedo, glm::vec3(1.0f),
                                           glm::vec3(1.0f)};
    SampleVariance out;
    for (int k = 0; k < kFieldCount; ++k) {
        const Image3& field = noisy.fields[size_t(k)];
        // A noisy pixel is the mean of baseSpp samples; on an id boundary its samples also
        // differ by the object they saw.
        const glm::vec3 v = (band.noise[size_t(k)][inBand] * float(baseSpp) +
                             betweenIdVariance(noisy, field, x, y, radius, baseSpp)) *
                            weight[k] * weight[k];
        out.field[size_t(k)] = v.x + v.y + v.z;
    }
    return out;
}

// Per pixel, the expected residual variance in the beauty after e extra samples, over the
// fields not averaged over the whole window: sum_k V_k / (c_k + e), c_k the field's worth in
// samples. Convex and decreasing in e.
struct PixelResidual {
    // Floats, which the values are (44 bytes rather than 88): each term is made in double.
    std::array<float, kFieldCount> variance{};  // V_k, 0 for fields fully averaged
    std::array<float, kFieldCount> count{};     // the field's effective count: c_k / spp
    float spp = 0.0f;                           // the base samples per pixel
    double operator()(uint32_t e) const {
        double sum = 0.0;
        for (int k = 0; k < kFieldCount; ++k)
            if (variance[size_t(k)] > 0.0f)
                sum += double(variance[size_t(k)]) /
                       (double(count[size_t(k)]) * double(spp) + double(e));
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

// The pixels with a residual to lower (a field not averaged over the whole window), in order,
// with their residuals, in blocks of kBlock pixels. The rest have none whatever their samples,
// so they are neither held nor searched. The blocks are kept so that every sum adds the same
// terms in the same order as over all pixels (a skipped pixel adds an exact 0), and so that
// no plane is as large as the frame (on paper-wood at 1920x1080 more than half the pixels have
// a residual: a vector of them grew to 0.2 GiB).
struct Residuals {
    static constexpr size_t kBlock = 4096;
    struct Block {
        std::vector<uint32_t> pixels;
        std::vector<PixelResidual> residual;  // of pixels[i]
    };
    size_t frameSize = 0;
    std::vector<Block> blocks;
    double allFields = 0.0;  // every field's V_k summed over every pixel, in pixel order
};

// The pixel's residual, and the sum of V_k over every field (those fully averaged included).
std::pair<PixelResidual, double> residualOf(const SampleVariance& v, const DenoisedFrame& d,
                                            size_t p, int window, int baseSpp) {
    PixelResidual out;
    out.spp = float(baseSpp);
    double allFields = 0.0;
    for (int k = 0; k < kFieldCount; ++k) {
        allFields += double(v.field[size_t(k)]);
        if (d.acceptance[size_t(k)].accepted[p] >= window) continue;
        out.variance[size_t(k)] = v.field[size_t(k)];
        out.count[size_t(k)] = effectiveCount(d, k, p, window);
    }
    return {out, allFields};
}

bool hasResidual(const PixelResidual& r) {
    return std::any_of(r.variance.begin(), r.variance.end(), [](float x) { return x > 0.0f; });
}

// A band of rows at a time, so that the noise estimate's planes are a band's (at 1920x1080
// the whole frame's were 0.25 GiB).
Residuals residualsOf(const DenoisedFrame& d, const Frame& noisy, int window, int baseSpp,
                      int radius) {
    constexpr int kBandRows = 128;
    const Frame& den = d.frame;
    const size_t width = size_t(den.width);
    Residuals r;
    r.frameSize = den.pixelCount();
    r.blocks.resize((r.frameSize + Residuals::kBlock - 1) / Residuals::kBlock);
    std::vector<std::pair<PixelResidual, double>> band(size_t(kBandRows) * width);
    for (int first = 0; first < den.height; first += kBandRows) {
        const int last = std::min(den.height, first + kBandRows);
        const size_t begin = size_t(first) * width, end = size_t(last) * width;
        const BandNoise noise{first, pixelNoises(noisy, radius, first, last)};
        tbb::parallel_for(begin, end, [&](size_t p) {
            const SampleVariance v =
                sampleVariance(d, noisy, noise, baseSpp, radius, int(p % width), int(p / width));
            band[p - begin] = residualOf(v, d, p, window, baseSpp);
        });
        for (size_t p = begin; p < end; ++p) r.allFields += band[p - begin].second;
        // The blocks this band reaches, each by one thread, in pixel order.
        tbb::parallel_for(begin / Residuals::kBlock, (end - 1) / Residuals::kBlock + 1,
                          [&](size_t b) {
                              Residuals::Block& block = r.blocks[b];
                              const size_t from = std::max(begin, b * Residuals::kBlock);
                              const size_t to = std::min(end, (b + 1) * Residuals::kBlock);
                              for (size_t p = from; p < to; ++p) {
                                  if (!hasResidual(band[p - begin].first)) continue;
                                  block.pixels.push_back(uint32_t(p));
                                  block.residual.push_back(band[p - begin].first);
                              }
                          });
    }
    return r;
}

// The frame's mean residual variance had every field been averaged over n frames: the noise
// level the equalising model brings each pixel down to.
double equalisedTarget(const Residuals& r, int window, int baseSpp) {
    return r.allFields / double(std::max<size_t>(r.frameSize, 1)) / double(window * baseSpp);
}

// Each pixel's residual brought down to the target (samples where the noise is, capped).
std::vector<uint32_t> equalised(const Residuals& r, double target, uint32_t cap) {
    std::vector<uint32_t> extra(r.frameSize, 0u);
    tbb::parallel_for(size_t(0), r.blocks.size(), [&](size_t b) {
        const Residuals::Block& block = r.blocks[b];
        for (size_t i = 0; i < block.pixels.size(); ++i) {
            const PixelResidual& residual = block.residual[i];
            if (residual(0) <= target) continue;
            uint32_t& e = extra[block.pixels[i]];
            if (residual(cap) > target) {
                e = cap;
                continue;
            }
            uint32_t lo = 0, hi = cap;  // residual(lo) > target >= residual(hi)
            while (hi - lo > 1) {
                const uint32_t mid = lo + (hi - lo) / 2;
                (residual(mid) > target ? lo : hi) = mid;
            }
            e = hi;
        }
    });
    return extra;
}

// The sum of the residuals for given extra samples, in a fixed order whatever the threads.
double totalResidual(const Residuals& r, const std::vector<uint32_t>& extra) {
    std::vector<double> partial(r.blocks.size(), 0.0);
    tbb::parallel_for(size_t(0), partial.size(), [&](size_t b) {
        const Residuals::Block& block = r.blocks[b];
        for (size_t i = 0; i < block.pixels.size(); ++i)
            partial[b] += block.residual[i](extra[block.pixels[i]]);
    });
    double sum = 0.0;
    for (double s : partial) sum += s;
    return sum;
}

// The fewest samples for the frame's expected squared error that equalising would reach: a
// sample goes where it lowers the error most, so every pixel takes samples until the next
// one's gain falls below one threshold, found by bisection (the classic allocation in
// proportion to the noise's standard deviation, not its variance).
std::vector<uint32_t> fewestRays(const Residuals& r, double budget, uint32_t cap) {
    std::vector<uint32_t> extra(r.frameSize, 0u);
    std::vector<uint64_t> blockSamples(r.blocks.size());
    uint64_t samples = 0;  // of the last allocation
    auto allocate = [&](double gain) {
        tbb::parallel_for(size_t(0), r.blocks.size(), [&](size_t b) {
            const Residuals::Block& block = r.blocks[b];
            blockSamples[b] = 0;
            for (size_t i = 0; i < block.pixels.size(); ++i) {
                const uint32_t e = block.residual[i].samplesForGain(gain, cap);
                extra[block.pixels[i]] = e;
                blockSamples[b] += e;
            }
        });
        samples = std::accumulate(blockSamples.begin(), blockSamples.end(), uint64_t(0));
        return totalResidual(r, extra);
    };
    double lo = 0.0, hi = 0.0;  // the gain threshold: allocate(hi) > budget >= allocate(lo)
    for (const Residuals::Block& block : r.blocks)
        for (const PixelResidual& p : block.residual) hi = std::max(hi, p(0) - p(1));
    if (hi <= 0.0 || allocate(hi) <= budget) return std::vector<uint32_t>(r.frameSize, 0u);
    // Samples fall as the threshold rises, pixel by pixel. Once lo's allocation has at most one
    // sample more than hi's, every threshold between gives one of the two, so bisecting further
    // cannot change lo's: stopping there returns what the full bisection would (on paper-wood
    // at 1080p that was half of its 60 steps).
    std::optional<uint64_t> samplesLo;
    uint64_t samplesHi = samples;
    for (int i = 0; i < 60 && hi - lo > 1e-9 * hi; ++i) {
        if (samplesLo && *samplesLo <= samplesHi + 1) break;
        const double mid = 0.5 * (lo + hi);
        if (allocate(mid) > budget)
            hi = mid, samplesHi = samples;
        else
            lo = mid, samplesLo = samples;
    }
    allocate(lo);
    return extra;
}

std::vector<uint32_t> noiseModel(const DenoisedFrame& d, const Frame& noisy, int window,
                                 int baseSpp, const SupersampleOptions& options) {
    if (noisy.width != d.frame.width || noisy.height != d.frame.height)
        throw std::invalid_argument(
            "extraSamplesFor: the noisy frame does not match the denoised one");
    const uint32_t cap = uint32_t(std::max(options.maxPasses * baseSpp, 0));
    if (cap == 0) return std::vector<uint32_t>(d.frame.pixelCount(), 0u);
    const Residuals r = residualsOf(d, noisy, window, baseSpp, options.radius);
    std::vector<uint32_t> extra =
        equalised(r, options.errorScale * equalisedTarget(r, window, baseSpp), cap);
    if (options.model == SupersampleModel::NoiseEqualised) return extra;
    return fewestRays(r, totalResidual(r, extra), cap);
}
}  // namespace

std::vector<uint32_t> extraSamplesFor(const DenoisedFrame& d, const Frame& noisy, int window,
                                      int baseSpp, const SupersampleOptions& options) {
    if (options.model == SupersampleModel::WindowPasses) return windowPasses(d, window, baseSpp);
    return noiseModel(d, noisy, window, baseSpp, options);
}

namespace {
void checkMergeSizes(const Frame& denoised, const Frame& noisy, const ExtraSamples& extra) {
    const size_t n = extra.size();
    bool planes = extra.count.size() == n && extra.beauty.size() == n && extra.alpha.size() == n;
    for (const Image3& f : extra.fields) planes = planes && f.size() == n;
    if (extra.width != denoised.width || extra.height != denoised.height || !planes ||
        !std::is_sorted(extra.pixel.begin(), extra.pixel.end()) ||
        (n > 0 && extra.pixel.back() >= denoised.pixelCount()))
        throw std::invalid_argument("mergeSupersampled: the extra samples do not match the frame");
    if (noisy.width != denoised.width || noisy.height != denoised.height)
        throw std::invalid_argument("mergeSupersampled: the noisy frame does not match the frame");
}

// `out` holds the denoised frame's images and becomes the final frame; `d` gives the acceptance
// and effective counts. Each pixel reads its own denoised values before it writes them.
void mergeInto(Frame& out, const DenoisedFrame& d, const Frame& noisy, const ExtraSamples& extra,
               int window, int baseSpp) {
    out.sampleCount.assign(out.pixelCount(), 0u);
    const float base = float(baseSpp);
    tbb::parallel_for(size_t(0), extra.size(), [&](size_t i) {
        const size_t p = extra.pixel[i];
        out.sampleCount[p] = extra.count[i];
        const float e = float(extra.count[i]);
        if (e == 0.0f) return;
        // The rendered samples and the extra ones combined by count, fields and beauty.
        std::array<glm::vec3, kFieldCount> rendered;
        for (int k = 0; k < kFieldCount; ++k) {
            rendered[k] = (base * noisy.fields[k][p] + e * extra.fields[k][i]) / (base + e);
            if (d.acceptance[size_t(k)].accepted[p] >= window) continue;
            const float worth = effectiveCount(d, k, p, window) * base;
            out.fields[k][p] = (worth * out.fields[k][p] + e * extra.fields[k][i]) / (worth + e);
        }
        // Recomposed as the denoiser does, about the samples' own beauty: at a silhouette the
        // product of the mean albedo and the mean shadow is not the mean product.
        const glm::vec3 beauty = (base * noisy.beauty[p] + e * extra.beauty[i]) / (base + e);
        out.beauty[p] = beauty + compose(out, p) - compose(rendered, noisy.ambient);
        out.alpha[p] = (base * out.alpha[p] + e * extra.alpha[i]) / (base + e);
    });
}
}  // namespace

Frame mergeSupersampled(const DenoisedFrame& d, const Frame& noisy, const ExtraSamples& extra,
                        int window, int baseSpp) {
    checkMergeSizes(d.frame, noisy, extra);
    Frame out = d.frame;
    mergeInto(out, d, noisy, extra, window, baseSpp);
    return out;
}

Frame mergeSupersampledInPlace(DenoisedFrame& d, const Frame& noisy, const ExtraSamples& extra,
                               int window, int baseSpp) {
    checkMergeSizes(d.frame, noisy, extra);
    Frame out = std::move(d.frame);
    d.frame = Frame();
    d.frame.index = out.index;
    mergeInto(out, d, noisy, extra, window, baseSpp);
    return out;
}

}  // namespace mcnr
