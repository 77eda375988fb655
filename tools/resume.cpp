#include "resume.h"

#include <cstdio>
#include <filesystem>

#include "tools/frame_io.h"
#include "tools/render_options.h"

namespace mcnr {

RunFrameKeys runFrameKeys(const Scene& scene, int frame, const DenoiseOptions& d,
                          const SupersampleOptions& s) {
    RunFrameKeys keys;
    keys.noisy = renderKey(scene, frame);
    if (keys.noisy.empty()) return keys;
    // Readable rather than hashed: the options are few, and %a keeps every bit of a float.
    char text[256];
    std::snprintf(text, sizeof text, " denoise %d %a %a %a %d %a", d.window, double(d.kernelA),
                  double(d.svThreshold), double(d.shadow.ratio), d.shadow.radius,
                  double(d.maxFootprint));
    keys.denoised = keys.noisy + text;
    std::snprintf(text, sizeof text, " supersample %d %d %d", int(s.model), s.maxPasses, s.radius);
    keys.final = keys.denoised + text;
    return keys;
}

bool frameComplete(const std::string& dir, int frame, const std::string& key) {
    std::error_code ec;
    return !key.empty() && std::filesystem::exists(framePath(dir, frame, "png"), ec) &&
           readRenderKey(framePath(dir, frame, "exr")) == key;
}

}  // namespace mcnr
