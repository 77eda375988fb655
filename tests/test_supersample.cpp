// Adaptive supersampling where the denoiser could not average, on real renders.
#include <catch2/catch.hpp>
#include <cstring>

#include "denoise/supersample.h"
#include "renderer/integrator.h"
#include "synthetic.h"
#include "test_helpers.h"
#include "tools/metrics.h"

using namespace mcnr;

namespace {
std::vector<DenoisedFrame> denoiseFrames(Renderer& renderer, int first, int last, int window,
                                         std::vector<Frame>* noisy = nullptr) {
    DenoiseOptions options;
    options.window = window;
    Denoiser d(options);
    std::vector<DenoisedFrame> out;
    for (int f = first; f <= last; ++f) {
        Frame frame = renderer.renderFrame(f);
        if (noisy) noisy->push_back(frame);
        for (DenoisedFrame& r : d.push(std::move(frame))) out.push_back(std::move(r));
    }
    for (DenoisedFrame& r : d.finish()) out.push_back(std::move(r));
    return out;
}
}  // namespace

TEST_CASE("a fully static scene needs no supersampling in its middle frames", "[supersample]") {
    Scene scene = test::smallPaperScene("paper-gray.json", 48, 36);
    scene.camera.animation = Animation();
    for (Object& o : scene.objects) o.animation = Animation();
    Renderer renderer(scene);
    std::vector<Frame> noisy;
    const auto out = denoiseFrames(renderer, 0, 4, 5, &noisy);
    SupersampleOptions windowPasses;
    windowPasses.model = SupersampleModel::WindowPasses;
    for (const SupersampleOptions& options : {windowPasses, SupersampleOptions{}}) {
        const std::vector<uint32_t> extra = extraSamplesFor(out[2], noisy[2], 5, 1, options);
        CHECK(std::count(extra.begin(), extra.end(), 0u) == long(extra.size()));
    }
    // The first frame's window was cut short: the first model supersamples it everywhere,
    // the noise-matched one wherever the noise is above the frame's mean after averaging.
    const std::vector<uint32_t> first = extraSamplesFor(out[0], noisy[0], 5, 1, windowPasses);
    CHECK(std::count(first.begin(), first.end(), 2u) == long(first.size()));
    const std::vector<uint32_t> matched = extraSamplesFor(out[0], noisy[0], 5, 1);
    const long touched = long(matched.size()) - std::count(matched.begin(), matched.end(), 0u);
    CHECK(touched > long(matched.size()) / 10);
    CHECK(touched < long(matched.size()));  // the noise-free background is left alone
}

TEST_CASE("the noise-matched model rejects a noisy frame of another size", "[supersample]") {
    Scene scene = test::smallPaperScene("paper-gray.json", 16, 12);
    Renderer renderer(scene);
    std::vector<Frame> noisy;
    const auto out = denoiseFrames(renderer, 0, 0, 3, &noisy);
    Frame other(0, 8, 6);
    CHECK_THROWS_AS(extraSamplesFor(out[0], other, 3, 1), std::invalid_argument);
}

TEST_CASE("supersampling raises the SNR where the highlights are not predictable",
          "[supersample]") {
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
    std::vector<Frame> noisy;
    const auto out = denoiseFrames(renderer, 8, 16, window, &noisy);
    const DenoisedFrame& d = out[4];
    REQUIRE(d.frame.index == 12);

    Scene refScene = scene;
    refScene.settings.samplesPerPixel = 256;
    Renderer refRenderer(refScene);
    const Frame reference = refRenderer.renderFrame(12);
    const std::vector<uint8_t> mask = predictableMask(d);
    std::vector<uint8_t> notPredictable(mask.size());
    size_t region = 0;
    for (size_t p = 0; p < mask.size(); ++p) region += notPredictable[p] = !mask[p];
    REQUIRE(region > 300);
    const double before = errorSums(d.frame.beauty, reference.beauty, &notPredictable).snrDb();
    const double spotBefore =
        errorSums(d.frame.field(Field::Spot), reference.field(Field::Spot), &notPredictable)
            .snrDb();

    struct Result {
        double snr, spot;
        uint64_t samples;
        std::vector<uint32_t> extra;
    };
    auto supersampleWith = [&](const SupersampleOptions& options) {
        const std::vector<uint32_t> extra = extraSamplesFor(d, noisy[4], window, 1, options);
        const ExtraSamples samples = renderer.supersample(12, extra, 1);
        // The samples are held at the pixels that took any, and only there.
        REQUIRE(samples.size() ==
                size_t(extra.size() - std::count(extra.begin(), extra.end(), 0u)));
        for (size_t i = 0; i < samples.size(); ++i) {
            REQUIRE(extra[samples.pixel[i]] > 0);
            REQUIRE(samples.count[i] == extra[samples.pixel[i]]);  // every sample finite here
            if (i > 0) REQUIRE(samples.pixel[i - 1] < samples.pixel[i]);
        }
        const Frame final = mergeSupersampled(d, noisy[4], samples, window, 1);
        {  // Made in place from a copy of the denoised frame: the same bits, and no frame left.
            DenoisedFrame copy = d;
            const Frame inPlace = mergeSupersampledInPlace(copy, noisy[4], samples, window, 1);
            CHECK(copy.frame.index == d.frame.index);
            CHECK(copy.frame.beauty.empty());
            CHECK(copy.acceptance[0].accepted == d.acceptance[0].accepted);
            const size_t bytes = final.pixelCount() * sizeof(glm::vec3);
            CHECK(std::memcmp(inPlace.beauty.data(), final.beauty.data(), bytes) == 0);
            for (int k = 0; k < kFieldCount; ++k)
                CHECK(std::memcmp(inPlace.fields[k].data(), final.fields[k].data(), bytes) == 0);
            CHECK(inPlace.alpha == final.alpha);
            CHECK(inPlace.sampleCount == final.sampleCount);
            CHECK(inPlace.id == final.id);
        }
        uint64_t total = 0;
        for (size_t p = 0; p < mask.size(); ++p) {
            total += extra[p];
            if (mask[p]) {
                CHECK(extra[p] == 0);  // only where the denoiser could not fully average
                CHECK(final.fields[int(Field::Spot)][p] == d.frame.fields[int(Field::Spot)][p]);
            }
        }
        return Result{
            errorSums(final.beauty, reference.beauty, &notPredictable).snrDb(),
            errorSums(final.field(Field::Spot), reference.field(Field::Spot), &notPredictable)
                .snrDb(),
            total, extra};
    };
    SupersampleOptions windowPasses;
    windowPasses.model = SupersampleModel::WindowPasses;
    const Result first = supersampleWith(windowPasses);
    const Result matched = supersampleWith(SupersampleOptions{});
    SupersampleOptions equaliseOptions;
    equaliseOptions.model = SupersampleModel::NoiseEqualised;
    const Result equalised = supersampleWith(equaliseOptions);
    INFO("equalised " << equalised.snr << " dB with " << equalised.samples << " samples");
    // The same expected error for fewer samples: each goes where it lowers the error most.
    CHECK(matched.samples < equalised.samples);
    CHECK(matched.snr > equalised.snr - 0.3);
    INFO("not-predictable beauty SNR "
         << before << " dB; window passes " << first.snr << " dB with " << first.samples
         << " samples, noise-matched " << matched.snr << " dB with " << matched.samples << "; spot "
         << spotBefore << " -> " << first.spot << ", " << matched.spot);
    CHECK(std::count(first.extra.begin(), first.extra.end(), 0u) == long(mask.size() - region));
    CHECK(first.snr > before + 2.0);
    CHECK(first.spot > spotBefore + 4.0);  // 1 + 4 samples instead of 1: 7 dB for pure noise
    CHECK(matched.snr > before + 2.0);
    CHECK(matched.spot > spotBefore + 4.0);
    CHECK(matched.snr > first.snr - 0.5);
    // The noise-matched samples go where the noise is: the pixels with the largest error
    // before supersampling (top tenth) get several times the samples of the quieter half.
    std::vector<std::pair<float, size_t>> byError;
    for (size_t p = 0; p < mask.size(); ++p) {
        if (mask[p]) continue;
        const glm::vec3 e = d.frame.beauty[p] - reference.beauty[p];
        byError.push_back({glm::dot(e, e), p});
    }
    std::sort(byError.begin(), byError.end());
    auto meanExtra = [&](size_t from, size_t to) {
        double sum = 0.0;
        for (size_t k = from; k < to; ++k) sum += matched.extra[byError[k].second];
        return sum / double(to - from);
    };
    const double quiet = meanExtra(0, byError.size() / 2),
                 loud = meanExtra(byError.size() * 9 / 10, byError.size());
    INFO("mean extra samples: quieter half " << quiet << ", loudest tenth " << loud);
    CHECK(loud > 3.0 * quiet);
}

namespace {
// A denoised frame as the denoiser leaves a pixel it could not average at all: every field
// and the beauty as rendered, each field accepted once.
DenoisedFrame notAveraged(const Frame& noisy) {
    DenoisedFrame d;
    d.frame = noisy;
    for (FieldAcceptance& a : d.acceptance)
        for (auto* channel :
             {&a.accepted, &a.idMismatch, &a.offscreen, &a.singular, &a.unpredictable})
            channel->assign(noisy.pixelCount(), 0);
    for (FieldAcceptance& a : d.acceptance) a.accepted.assign(noisy.pixelCount(), 1);
    return d;
}

Frame onePixel(glm::vec3 albedo, glm::vec3 shadow, glm::vec3 ambient) {
    Frame f(0, 1, 1);
    f.ambient = ambient;
    f.field(Field::Albedo)[0] = albedo;
    f.field(Field::Shadow)[0] = shadow;
    f.beauty[0] = albedo * (ambient + shadow);
    return f;
}
}  // namespace

TEST_CASE("a supersampled silhouette pixel keeps its samples' albedo-shadow correlation",
          "[supersample]") {
    // The base sample sees a lit box, the extra one the shadowed floor beside it: albedo and
    // shadow are correlated across the samples, so the mean of albedo times the mean of
    // shadow is below the mean of their products. The beauty must be the samples' mean.
    const glm::vec3 ambient(0.05f);
    const Frame noisy = onePixel(glm::vec3(0.8f), glm::vec3(0.9f), ambient);
    const Frame sample = onePixel(glm::vec3(0.3f), glm::vec3(0.05f), ambient);
    ExtraSamples extra;
    extra.width = extra.height = 1;
    extra.resize(1);
    extra.pixel[0] = 0;
    extra.count[0] = 1;
    extra.beauty[0] = sample.beauty[0];
    for (int k = 0; k < kFieldCount; ++k) extra.fields[k][0] = sample.fields[k][0];
    const DenoisedFrame d = notAveraged(noisy);
    const Frame final = mergeSupersampled(d, noisy, extra, 9, 1);
    const glm::vec3 expected = 0.5f * (noisy.beauty[0] + extra.beauty[0]);
    CHECK(final.sampleCount == std::vector<uint32_t>{1u});
    // Samples that do not fit the frame are refused, not read out of bounds.
    ExtraSamples outside = extra;
    outside.pixel[0] = 1;
    CHECK_THROWS_AS(mergeSupersampled(d, noisy, outside, 9, 1), std::invalid_argument);
    ExtraSamples torn = extra;
    torn.alpha.clear();
    CHECK_THROWS_AS(mergeSupersampled(d, noisy, torn, 9, 1), std::invalid_argument);
    CHECK(final.field(Field::Albedo)[0].x == Approx(0.55f));
    CHECK(final.field(Field::Shadow)[0].x == Approx(0.475f));
    CHECK(final.beauty[0].x == Approx(expected.x).epsilon(1e-5));
}

TEST_CASE("pixels on an id boundary get samples though each id alone is noise-free",
          "[supersample]") {
    // A dark disc on a bright wall, noise-free: the same-id neighbours of every pixel agree,
    // yet a pixel on the silhouette mixes the two, and its samples vary between them.
    test::SyntheticObject wall, disc;
    wall.albedo = [](glm::vec2) { return glm::vec3(0.9f); };
    wall.shadow = glm::vec3(0.8f);
    disc.albedo = [](glm::vec2) { return glm::vec3(0.05f); };
    disc.shadow = glm::vec3(0.8f);
    disc.radius = 0.5f;
    disc.model = glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, 0.5f));
    Frame noisy = test::syntheticFrame(0, 40, 30, {}, {wall, disc});
    for (bool recorded : {false, true}) {
        INFO("coverage recorded: " << recorded);
        if (recorded) {
            // One sample per pixel: a silhouette pixel's sample fell on its centre's object.
            noisy.coverage.assign(noisy.pixelCount(), 1.0f);
        }
        const DenoisedFrame d = notAveraged(noisy);
        const std::vector<uint32_t> extra = extraSamplesFor(d, noisy, 9, 1);
        int edge = 0, edgeSampled = 0;
        for (int y = 1; y < noisy.height - 1; ++y)
            for (int x = 1; x < noisy.width - 1; ++x) {
                const size_t p = size_t(y) * size_t(noisy.width) + size_t(x);
                bool boundary = false;
                for (int j = -1; j <= 1; ++j)
                    for (int i = -1; i <= 1; ++i)
                        boundary |= noisy.id[p + size_t(j * noisy.width + i)] != noisy.id[p];
                if (!boundary) {
                    REQUIRE(extra[p] == 0u);  // the interiors are noise-free
                    continue;
                }
                ++edge;
                edgeSampled += extra[p] > 0;
            }
        REQUIRE(edge > 20);
        CHECK(edgeSampled == edge);
    }
}
