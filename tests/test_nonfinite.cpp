// Non-finite samples (NaN, Inf) never reach a frame: they are dropped, counted, and the first
// is named by pixel and sample so that `mcnr render --debug-sample` can replay it alone.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "renderer/integrator.h"
#include "test_helpers.h"

using namespace mcnr;

namespace {
bool finite(const glm::vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
bool allFinite(const Frame& f) {
    for (size_t i = 0; i < f.pixelCount(); ++i) {
        if (!finite(f.beauty[i])) return false;
        for (const Image3& field : f.fields)
            if (!finite(field[i])) return false;
    }
    return true;
}
// Emitters at the edge of float range: one sample of an emitter is finite (3e38), the sum of
// two is not; an emitting mirror that sees the other emitter gives inf in a single sample.
std::string overflowScene(bool emittingMirror) {
    std::string objects =
        R"({"type": "quad", "size": [10, 10], "material": {"color": [0.5, 0.5, 0.5]}},
        {"type": "sphere", "radius": 0.5, "transform": {"translation": [0.6, 0, 0.5]},
         "material": {"emission": [3e38, 3e38, 3e38]}})";
    if (emittingMirror)
        objects +=
            R"(, {"type": "sphere", "radius": 0.5, "transform": {"translation": [-0.6, 0, 0.5]},
                        "material": {"emission": [3e38, 3e38, 3e38], "mirror": 1}})";
    return R"({"settings": {"width": 12, "height": 9, "frames": 1, "spp": 4}, "objects": [)" +
           objects + "]}";
}
}  // namespace

TEST_CASE("non-finite samples are dropped, counted and can be replayed", "[nonfinite]") {
    Renderer renderer(test::sceneFromJson(overflowScene(true)));
    FrameStats stats;
    const Frame f = renderer.renderFrame(0, &stats);
    CHECK(stats.nanSamples > 0);
    CHECK(allFinite(f));
    // The first one reported is non-finite when replayed alone.
    const SampleValues v = renderer.replaySample(0, stats.firstNonFinite.x, stats.firstNonFinite.y,
                                                 uint32_t(stats.firstNonFinite.sample));
    CHECK_FALSE(finite(v.beauty));
    // And a pixel that sees only the diffuse quad gives a finite sample.
    const SampleValues corner = renderer.replaySample(0, 0, 0, 0);
    CHECK(finite(corner.beauty));
}

TEST_CASE("a pixel whose finite samples sum past float range is not written as inf",
          "[nonfinite]") {
    Renderer renderer(test::sceneFromJson(overflowScene(false)));
    FrameStats stats;
    const Frame f = renderer.renderFrame(0, &stats);
    CHECK(allFinite(f));
    CHECK(stats.nanSamples == 0);
    CHECK(stats.overflowSamples > 0);
    // The supersampling pass drops and counts them too.
    std::vector<uint32_t> extra(f.pixelCount(), 2);
    FrameStats more;
    const ExtraSamples s = renderer.supersample(0, extra, 4, &more);
    CHECK(s.size() == f.pixelCount());
    bool finiteMeans = true;
    for (size_t i = 0; i < s.size(); ++i) {
        finiteMeans = finiteMeans && finite(s.beauty[i]);
        for (const Image3& field : s.fields) finiteMeans = finiteMeans && finite(field[i]);
    }
    CHECK(finiteMeans);
    CHECK(more.overflowSamples > 0);
}
