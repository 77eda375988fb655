// Adaptive supersampling where the denoiser could not average, on real renders.
#include <catch2/catch.hpp>

#include "denoise/supersample.h"
#include "renderer/integrator.h"
#include "test_helpers.h"
#include "tools/metrics.h"

using namespace mcnr;

namespace {
std::vector<DenoisedFrame> denoiseFrames(Renderer& renderer, int first, int last, int window) {
    DenoiseOptions options;
    options.window = window;
    Denoiser d(options);
    std::vector<DenoisedFrame> out;
    for (int f = first; f <= last; ++f)
        for (DenoisedFrame& r : d.push(renderer.renderFrame(f))) out.push_back(std::move(r));
    for (DenoisedFrame& r : d.finish()) out.push_back(std::move(r));
    return out;
}
}  // namespace

TEST_CASE("a fully static scene needs no supersampling in its middle frames", "[supersample]") {
    Scene scene = test::smallPaperScene("paper-gray.json", 48, 36);
    scene.camera.animation = Animation();
    for (Object& o : scene.objects) o.animation = Animation();
    Renderer renderer(scene);
    const auto out = denoiseFrames(renderer, 0, 4, 5);
    const std::vector<uint32_t> extra = extraSamplesFor(out[2], 5, 1);
    CHECK(std::count(extra.begin(), extra.end(), 0u) == long(extra.size()));
    // The first frame's window was cut short: it is supersampled everywhere.
    const std::vector<uint32_t> first = extraSamplesFor(out[0], 5, 1);
    CHECK(std::count(first.begin(), first.end(), 0u) == 0);
}

TEST_CASE("supersampling raises the SNR where the highlights are not predictable", "[supersample]") {
    // paper-gray: the eye orbits, so the glossy objects' spot field is never averaged. The
    // highlights are made broad (roughness 0.5, no mirror) so that a few hundred pixels measure
    // their noise reliably: the paper scenes' sharp ones are heavy-tailed at 1 spp.
    Scene scene = test::smallPaperScene("paper-gray.json", 96, 72);
    for (Object& o : scene.objects) {
        o.material.roughness = std::max(o.material.roughness, 0.5f);
        o.material.mirror = 0.0f;
    }
    Renderer renderer(scene);
    const int window = 5;
    const auto out = denoiseFrames(renderer, 8, 16, window);
    const DenoisedFrame& d = out[4];
    REQUIRE(d.frame.index == 12);
    const std::vector<uint32_t> extra = extraSamplesFor(d, window, 1);
    const Frame samples = renderer.supersample(12, extra, 1);
    const Frame final = mergeSupersampled(d, samples, window, 1);

    Scene refScene = scene;
    refScene.settings.samplesPerPixel = 256;
    Renderer refRenderer(refScene);
    const Frame reference = refRenderer.renderFrame(12);

    const std::vector<uint8_t> mask = predictableMask(d);
    std::vector<uint8_t> notPredictable(mask.size());
    size_t touched = 0, region = 0;
    for (size_t p = 0; p < mask.size(); ++p) {
        notPredictable[p] = !mask[p];
        region += notPredictable[p];
        touched += extra[p] > 0;
        if (mask[p]) CHECK(final.fields[int(Field::Spot)][p] == d.frame.fields[int(Field::Spot)][p]);
    }
    REQUIRE(region > 300);
    CHECK(touched == region);  // exactly the pixels the denoiser could not fully average
    const double before = errorSums(d.frame.beauty, reference.beauty, &notPredictable).snrDb();
    const double after = errorSums(final.beauty, reference.beauty, &notPredictable).snrDb();
    const double spotBefore = errorSums(d.frame.field(Field::Spot), reference.field(Field::Spot), &notPredictable).snrDb();
    const double spotAfter = errorSums(final.field(Field::Spot), reference.field(Field::Spot), &notPredictable).snrDb();
    INFO("not-predictable beauty SNR " << before << " -> " << after << " dB, spot " << spotBefore << " -> " << spotAfter);
    CHECK(after > before + 2.0);
    CHECK(spotAfter > spotBefore + 4.0);  // 1 + 4 samples instead of 1: 7 dB for pure noise
}
