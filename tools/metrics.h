// Image quality against a reference (docs/algorithm.md §7): SNR in dB = 10 log10(sum R^2 / sum
// (X - R)^2) over a region, and PSNR with the reference's peak, per field and for the beauty.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "denoise/denoiser.h"
#include "denoise/frame.h"

namespace mcnr {

// Which pixels a figure is over.
enum class Region { All, Predictable, NotPredictable };
const char* regionName(Region r);

struct ErrorSums {
    double signal = 0.0;          // sum R^2
    double error = 0.0;           // sum (X - R)^2
    double peak = 0.0;            // max R
    size_t values = 0;            // channel values summed
    double referenceNoise = 0.0;  // sum of the reference's estimated variance, when it has one
    double snrDb() const;
    double psnrDb() const;
    // The SNR with the reference's own noise taken out of the error (docs/algorithm.md §7): the
    // expected squared error against a noisy reference is the true one plus its variance.
    // NaN when the reference has no variance; +inf when what is left is not positive.
    double snrDbCorrected() const;
};

// Sums over the pixels where mask is set (all pixels with no mask), over R, G, B of `image`.
// Throws std::invalid_argument when the image, the reference and the mask differ in size.
ErrorSums errorSums(const Image3& image, const Image3& reference,
                    const std::vector<uint8_t>* mask = nullptr,
                    const Image3* referenceVariance = nullptr);

// A pixel is predictable when every field was averaged over every frame of its window: no
// predictor dropped for any reason. Window ends count as full (the window is cut short).
std::vector<uint8_t> predictableMask(const DenoisedFrame& d);
// The same, from the acceptance channels of a denoised EXR (empty when it has none); `size`
// gets the file's width and height.
std::vector<uint8_t> predictableMaskFromExr(const std::string& path, glm::ivec2* size = nullptr);

struct Comparison {
    Region region;
    std::string channel;  // "beauty" or a field name
    ErrorSums sums;
};
std::vector<Comparison> compareFrames(const Frame& image, const Frame& reference,
                                      const std::vector<uint8_t>* predictable);

}  // namespace mcnr
