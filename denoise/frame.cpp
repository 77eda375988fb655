#include "frame.h"

namespace mcnr {

glm::mat4 FrameTransforms::viewport() const {
    // x_pix = (x_ndc + 1) * W / 2, y_pix = (1 - y_ndc) * H / 2 (row 0 at the top).
    glm::mat4 m(1.0f);
    m[0][0] = 0.5f * float(width);
    m[3][0] = 0.5f * float(width);
    m[1][1] = -0.5f * float(height);
    m[3][1] = 0.5f * float(height);
    return m;
}

Frame::Frame(int index_, int width_, int height_) : index(index_), width(width_), height(height_) {
    const size_t n = pixelCount();
    beauty.assign(n, glm::vec3(0.0f));
    for (Image3& f : fields) f.assign(n, glm::vec3(0.0f));
    id.assign(n, kBackgroundId);
    z.assign(n, 0.0f);
    alpha.assign(n, 0.0f);
    normal.assign(n, glm::vec3(0.0f));
    occluders.assign(n, IdSet{});
    mirrored.assign(n, IdSet{});
    lightMask.assign(n, 0u);
}

void ExtraSamples::resize(size_t entries) {
    pixel.resize(entries);
    count.resize(entries);
    beauty.resize(entries);
    for (Image3& f : fields) f.resize(entries);
    alpha.resize(entries);
}

void copyAllButShading(const Frame& from, Frame& to) {
    to.index = from.index;
    to.width = from.width;
    to.height = from.height;
    to.id = from.id;
    to.z = from.z;
    to.alpha = from.alpha;
    to.normal = from.normal;
    to.occluders = from.occluders;
    to.mirrored = from.mirrored;
    to.lightMask = from.lightMask;
    to.sampleCount = from.sampleCount;
    to.beautyVariance = from.beautyVariance;
    to.coverage = from.coverage;
    to.fieldVariance = from.fieldVariance;
    to.samplesPerPixel = from.samplesPerPixel;
    to.transforms = from.transforms;
    to.ambient = from.ambient;
}

}  // namespace mcnr
