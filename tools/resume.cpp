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
    char text[512];
    const SpatialFilterOptions& sp = d.spatial;
    std::string fieldIterations;  // the passes each field takes, not how they were asked for
    for (int k = 0; k < kFieldCount; ++k)
        fieldIterations += std::to_string(sp.passesOf(Field(k))) + ",";
    std::snprintf(
        text, sizeof text,
        " denoise %d %a %a %a %a %d %a depth %a blend %a unwarped %a %a spot %a"
        " spatial %d %s %a %a %a %u %d %d",
        d.window, double(d.kernelA), double(d.svThreshold), double(d.shadow.ratio),
        double(d.shadow.guard), d.shadow.radius, double(d.maxFootprint), double(d.depthTolerance),
        double(d.blendThreshold), double(d.unwarpedMagnification), double(d.unwarpedTurnDegrees),
        double(d.spotTurnDegrees), sp.iterations, fieldIterations.c_str(), double(sp.sigmaValue),
        double(sp.sigmaNormal), double(sp.sigmaDepth), sp.fields, sp.varianceRadius, int(sp.blend));
    keys.denoised = keys.noisy + text;
    std::snprintf(text, sizeof text, " supersample %d %d %d %a", int(s.model), s.maxPasses,
                  s.radius, double(s.errorScale));
    keys.final = keys.denoised + text;
    return keys;
}

bool frameComplete(const std::string& dir, int frame, const std::string& key) {
    std::error_code ec;
    return !key.empty() && std::filesystem::exists(framePath(dir, frame, "png"), ec) &&
           readRenderKey(framePath(dir, frame, "exr")) == key;
}

}  // namespace mcnr
