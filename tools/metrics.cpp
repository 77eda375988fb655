#include "metrics.h"

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "tools/frame_io.h"

namespace mcnr {

const char* regionName(Region r) {
    switch (r) {
        case Region::All:
            return "all";
        case Region::Predictable:
            return "predictable";
        default:
            return "not_predictable";
    }
}

double ErrorSums::snrDb() const {
    if (error == 0.0) return std::numeric_limits<double>::infinity();
    return 10.0 * std::log10(signal / error);
}

double ErrorSums::snrDbCorrected() const {
    if (!(referenceNoise > 0.0)) return std::numeric_limits<double>::quiet_NaN();
    const double left = error - referenceNoise;
    if (!(left > 0.0)) return std::numeric_limits<double>::infinity();
    return 10.0 * std::log10(signal / left);
}

double ErrorSums::psnrDb() const {
    if (error == 0.0) return std::numeric_limits<double>::infinity();
    return 10.0 * std::log10(peak * peak / (error / double(values)));
}

ErrorSums errorSums(const Image3& image, const Image3& reference, const std::vector<uint8_t>* mask,
                    const Image3* referenceVariance) {
    if (image.size() != reference.size() || (mask && mask->size() != reference.size()))
        throw std::invalid_argument("errorSums: " + std::to_string(image.size()) + " pixels, " +
                                    std::to_string(reference.size()) + " in the reference, " +
                                    std::to_string(mask ? mask->size() : 0) + " in the mask");
    if (referenceVariance && referenceVariance->size() != reference.size())
        referenceVariance = nullptr;  // none (a reference without the channels)
    ErrorSums s;
    for (size_t i = 0; i < reference.size(); ++i) {
        if (mask && !(*mask)[i]) continue;
        for (int c = 0; c < 3; ++c) {
            const double r = reference[i][c], e = double(image[i][c]) - r;
            s.signal += r * r;
            s.error += e * e;
            s.peak = std::max(s.peak, r);
            if (referenceVariance) s.referenceNoise += (*referenceVariance)[i][c];
            ++s.values;
        }
    }
    return s;
}

std::vector<uint8_t> predictableMask(const DenoisedFrame& d) {
    // From the acceptance alone: a frame finalised in place keeps no images (pipeline.h).
    const size_t n = d.acceptance[0].accepted.size();
    std::vector<uint8_t> mask(n, 1);
    for (const FieldAcceptance& a : d.acceptance) {
        if (a.idMismatch.size() != n)
            throw std::invalid_argument(
                "predictableMask: the frame was denoised without its "
                "drop reasons");
        for (size_t i = 0; i < n; ++i)
            if (a.idMismatch[i] || a.offscreen[i] || a.singular[i] || a.occluded[i] ||
                a.unpredictable[i])
                mask[i] = 0;
    }
    return mask;
}

std::vector<uint8_t> predictableMaskFromExr(const std::string& path, glm::ivec2* size) {
    // The acceptance channels are in the frame's bookkeeping file.
    auto in = OIIO::ImageInput::open(bookkeepingPath(path));
    if (!in) return {};
    const OIIO::ImageSpec& spec = in->spec();
    if (size) *size = {spec.width, spec.height};
    std::vector<int> dropChannels;
    for (int c = 0; c < spec.nchannels; ++c)
        if (spec.channelnames[size_t(c)].find(".dropped.") != std::string::npos)
            dropChannels.push_back(c);
    if (dropChannels.empty()) return {};
    std::vector<uint32_t> px(size_t(spec.width) * spec.height * spec.nchannels);
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT32, px.data())) return {};
    std::vector<uint8_t> mask(size_t(spec.width) * spec.height, 1);
    for (size_t i = 0; i < mask.size(); ++i)
        for (int c : dropChannels)
            if (px[i * spec.nchannels + size_t(c)] != 0) mask[i] = 0;
    return mask;
}

std::vector<Comparison> compareFrames(const Frame& image, const Frame& reference,
                                      const std::vector<uint8_t>* predictable) {
    std::vector<Comparison> out;
    std::vector<uint8_t> notPredictable;
    if (predictable) {
        notPredictable.resize(predictable->size());
        for (size_t i = 0; i < predictable->size(); ++i) notPredictable[i] = !(*predictable)[i];
    }
    for (Region region : {Region::All, Region::Predictable, Region::NotPredictable}) {
        if (region != Region::All && !predictable) continue;
        const std::vector<uint8_t>* mask = region == Region::All           ? nullptr
                                           : region == Region::Predictable ? predictable
                                                                           : &notPredictable;
        out.push_back({region, "beauty",
                       errorSums(image.beauty, reference.beauty, mask, &reference.beautyVariance)});
        for (int k = 0; k < kFieldCount; ++k)
            out.push_back(
                {region, kFieldNames[k], errorSums(image.fields[k], reference.fields[k], mask)});
    }
    return out;
}

}  // namespace mcnr
