#include "shadow_filter.h"

#include <tbb/parallel_for.h>

#include <cmath>

namespace mcnr {

void filterShadow(const Frame& frame, const ShadowFilterOptions& o, Image3& out) {
    const Image3& shadow = frame.field(Field::Shadow);
    const int w = frame.width, h = frame.height;
    out.resize(frame.pixelCount());
    tbb::parallel_for(0, h, [&](int y) {
        for (int x = 0; x < w; ++x) {
            const size_t p = size_t(y) * w + x;
            const glm::vec3 centre = shadow[p];
            const float a = centre.x + centre.y + centre.z;
            if (!std::isfinite(a)) {
                out[p] = centre;
                continue;
            }
            // The centre always counts, whatever its sign.
            glm::vec3 sum = centre;
            int count = 1;
            for (int dy = -o.radius; dy <= o.radius; ++dy) {
                const int yy = y + dy;
                if (yy < 0 || yy >= h) continue;
                for (int dx = -o.radius; dx <= o.radius; ++dx) {
                    const int xx = x + dx;
                    if (xx < 0 || xx >= w || (dx == 0 && dy == 0)) continue;
                    const size_t q = size_t(yy) * w + xx;
                    if (frame.id[q] != frame.id[p]) continue;
                    const glm::vec3 n = shadow[q];
                    const float b = n.x + n.y + n.z;
                    // max(a/b, b/a) < ratio, written without dividing by zero.
                    const bool similar =
                        (a == 0.0f && b == 0.0f) ||
                        (a > 0.0f && b > 0.0f && a < o.ratio * b && b < o.ratio * a);
                    if (!similar) continue;
                    sum += n;
                    ++count;
                }
            }
            out[p] = sum / float(count);
        }
    });
}

}  // namespace mcnr
