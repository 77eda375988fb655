#include <catch2/catch.hpp>

#include "renderer/integrator.h"
#include "test_helpers.h"

using namespace mcnr;

TEST_CASE("projecting the centre hit with the frame's matrices lands on the pixel centre",
          "[camera]") {
    Scene scene = test::smallPaperScene("paper-wood.json", 64, 49);
    Renderer renderer(scene);
    for (int frameIndex : {0, 17, 29}) {
        const Frame frame = renderer.renderFrame(frameIndex);
        const CameraFrame cam = renderer.camera(frameIndex);
        int checked = 0;
        for (int y = 0; y < frame.height; y += 3) {
            for (int x = 0; x < frame.width; x += 3) {
                const size_t i = size_t(y) * frame.width + x;
                const uint32_t id = frame.id[i];
                if (id == kBackgroundId) continue;
                // Reconstruct the world point from the centre ray and the stored depth.
                const Ray ray = cam.generateRay(x + 0.5f, y + 0.5f);
                const glm::vec3 forward = -glm::vec3(cam.cameraToWorld[2]);
                const glm::vec3 world =
                    ray.origin + ray.direction * (frame.z[i] / glm::dot(ray.direction, forward));
                // Into model space, then through A_o = viewport * projection * view * model (eq.
                // 3).
                const glm::vec4 model =
                    glm::inverse(frame.transforms.model[id]) * glm::vec4(world, 1.0f);
                const glm::vec4 screen = frame.transforms.objectToScreen(id) * model;
                REQUIRE(screen.w > 0.0f);
                CHECK(screen.x / screen.w == Approx(x + 0.5f).margin(2e-3));
                CHECK(screen.y / screen.w == Approx(y + 0.5f).margin(2e-3));
                ++checked;
            }
        }
        CHECK(checked > 100);
    }
}

TEST_CASE("camera depth is the distance along the viewing axis", "[camera]") {
    Scene scene = test::sceneFromJson(R"({
        "settings": {"width": 33, "height": 21, "frames": 1},
        "camera": {"position": [0, 0, 5], "look_at": [0, 0, 0], "fov": 60},
        "objects": [{"type": "quad", "size": [100, 100], "transform": {"axis_angle": [1, 0, 0, 90]}}]
    })");
    Renderer renderer(scene);
    const Frame f = renderer.renderFrame(0);
    // A plane facing the camera at distance 5: every pixel has Z = 5 and normal +z.
    for (size_t i = 0; i < f.pixelCount(); ++i) {
        REQUIRE(f.id[i] == 1u);
        CHECK(f.z[i] == Approx(5.0f).margin(1e-4));
        CHECK(f.normal[i].z == Approx(1.0f).margin(1e-5));
    }
}
