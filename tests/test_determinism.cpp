#include <tbb/global_control.h>

#include <catch2/catch.hpp>
#include <cstring>

#include "renderer/integrator.h"
#include "test_helpers.h"

using namespace mcnr;

namespace {

bool bitIdentical(const Image3& a, const Image3& b) {
    return a.size() == b.size() &&
           std::memcmp(a.data(), b.data(), a.size() * sizeof(glm::vec3)) == 0;
}

void requireIdentical(const Frame& a, const Frame& b) {
    REQUIRE(a.index == b.index);
    CHECK(bitIdentical(a.beauty, b.beauty));
    for (int k = 0; k < kFieldCount; ++k) {
        INFO(kFieldNames[k]);
        CHECK(bitIdentical(a.fields[k], b.fields[k]));
    }
    CHECK(a.id == b.id);
    CHECK(std::memcmp(a.z.data(), b.z.data(), a.z.size() * sizeof(float)) == 0);
    CHECK(bitIdentical(a.normal, b.normal));
    CHECK(a.occluders == b.occluders);
    CHECK(a.mirrored == b.mirrored);
    CHECK(a.lightMask == b.lightMask);
}

std::vector<Frame> render(const Scene& scene, int first, int last, int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
    Renderer renderer(scene);
    std::vector<Frame> frames;
    for (int f = first; f <= last; ++f) frames.push_back(renderer.renderFrame(f));
    return frames;
}

}  // namespace

TEST_CASE("pixels are bit-identical with 1 and 2 threads", "[determinism]") {
    const Scene scene = test::smallPaperScene("paper-wood.json", 72, 55);
    const auto one = render(scene, 0, 2, 1);
    const auto two = render(scene, 0, 2, 2);
    for (size_t i = 0; i < one.size(); ++i) requireIdentical(one[i], two[i]);
}

TEST_CASE("rendering frames 3-4 alone gives the frames 3 and 4 of rendering 0-4", "[determinism]") {
    const Scene scene = test::smallPaperScene("paper-wood.json", 64, 48);
    const auto all = render(scene, 0, 4, 2);
    const auto part = render(scene, 3, 4, 2);
    requireIdentical(all[3], part[0]);
    requireIdentical(all[4], part[1]);
}

TEST_CASE("a different seed gives different noise", "[determinism]") {
    Scene scene = test::smallPaperScene("paper-wood.json", 48, 36);
    const auto a = render(scene, 5, 5, 2);
    scene.settings.seed += 1;
    const auto b = render(scene, 5, 5, 2);
    CHECK_FALSE(bitIdentical(a[0].field(Field::Shadow), b[0].field(Field::Shadow)));
    CHECK(a[0].id == b[0].id);  // the geometry ray through the centre is not random
}
