#include "supersample.h"

#include <algorithm>
#include <stdexcept>

namespace mcnr {
namespace {
glm::vec3 compose(const Frame& f, size_t p) {
    return f.field(Field::Albedo)[p] * (f.ambient + f.field(Field::Shadow)[p]) + f.field(Field::Emission)[p] +
           f.field(Field::Reflection)[p] + f.field(Field::Spot)[p];
}
}  // namespace

std::vector<uint32_t> extraSamplesFor(const DenoisedFrame& d, int window, int baseSpp) {
    const size_t n = d.frame.pixelCount();
    std::vector<uint32_t> extra(n, 0u);
    for (size_t p = 0; p < n; ++p) {
        int fewest = window;
        for (const FieldAcceptance& a : d.acceptance) fewest = std::min(fewest, int(a.accepted[p]));
        extra[p] = uint32_t(std::max(0, window - fewest) * baseSpp);
    }
    return extra;
}

Frame mergeSupersampled(const DenoisedFrame& d, const Frame& extra, int window, int baseSpp) {
    if (extra.width != d.frame.width || extra.height != d.frame.height || extra.sampleCount.size() != extra.pixelCount())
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
    }
    return out;
}

}  // namespace mcnr
