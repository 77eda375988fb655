// The test shots (scenes/shot-*.json) show what scenes/README.md says they show: checked on
// the loaded scenes' geometry and motion, not by rendering.
#include <catch2/catch.hpp>
#include <cmath>
#include <glm/gtc/quaternion.hpp>

#include "renderer/camera.h"
#include "test_helpers.h"

using namespace mcnr;

namespace {

Scene shot(const char* name) {
    return loadScene(test::sourcePath(std::string("scenes/shot-") + name + ".json"));
}

const Object& named(const Scene& s, const std::string& name) {
    for (const Object& o : s.objects)
        if (o.name == name) return o;
    FAIL("no object " << name);
    return s.objects.front();
}

glm::vec3 centreAt(const Object& o, float time) {
    return glm::vec3(o.modelAt(time) * glm::vec4(0, 0, 0, 1));
}

// Pixel coordinates (x right, y down) of a world point in frame f.
glm::vec2 project(const Scene& s, int f, const glm::vec3& world) {
    const CameraFrame c =
        makeCameraFrame(s.camera, s.settings.width, s.settings.height, s.timeOfFrame(f));
    const glm::vec4 clip = c.projection * c.view * glm::vec4(world, 1.0f);
    const glm::vec2 ndc = glm::vec2(clip) / clip.w;
    return {(ndc.x + 1.0f) * 0.5f * float(c.width), (1.0f - ndc.y) * 0.5f * float(c.height)};
}

// The angle (degrees) an object turns between two times.
float turnDegrees(const Object& o, float t0, float t1) {
    const glm::quat q = o.animation.at(t1).rotation * glm::inverse(o.animation.at(t0).rotation);
    return glm::degrees(2.0f * std::acos(std::min(1.0f, std::abs(q.w))));
}

}  // namespace

TEST_CASE("the test shots are small, one camera sample per pixel", "[scene][shots]") {
    for (const char* name :
         {"zoom", "orbit-mirror", "fast-ball", "spin-sphere", "penumbra", "spin-ushape"}) {
        INFO(name);
        const Scene s = shot(name);
        CHECK(s.settings.width <= 320);
        CHECK(s.settings.height <= 243);
        CHECK(s.settings.samplesPerPixel == 1);
        CHECK(s.settings.frameCount >= 9);  // at least one full window of the default n
    }
}

TEST_CASE("shot-zoom dollies the camera along its view axis towards the box", "[scene][shots]") {
    const Scene s = shot("zoom");
    const int last = s.settings.frameCount - 1;
    const CameraFrame first = makeCameraFrame(s.camera, 320, 243, 0.0f);
    const CameraFrame end = makeCameraFrame(s.camera, 320, 243, s.timeOfFrame(last));
    const glm::vec3 forward = -glm::vec3(first.cameraToWorld[2]);
    const glm::vec3 moved = end.eye() - first.eye();
    CHECK(glm::length(glm::cross(glm::normalize(moved), forward)) < 1e-4f);
    CHECK(glm::dot(moved, forward) > 3.0f);
    CHECK(glm::length(glm::vec3(end.cameraToWorld[2]) - glm::vec3(first.cameraToWorld[2])) < 1e-5f);
    // The box's top front edge, seen larger at the end: over twice the height in pixels.
    const Object& box = named(s, "wood_box");
    const glm::vec3 top = glm::vec3(box.modelAt(0) * glm::vec4(0, 0.6f, 0, 1));
    const glm::vec3 bottom = glm::vec3(box.modelAt(0) * glm::vec4(0, -0.6f, 0, 1));
    const float h0 = project(s, 0, bottom).y - project(s, 0, top).y;
    const float h1 = project(s, last, bottom).y - project(s, last, top).y;
    CHECK(h1 / h0 > 2.0f);
}

TEST_CASE("shot-orbit-mirror orbits the eye around the mirror sphere", "[scene][shots]") {
    const Scene s = shot("orbit-mirror");
    const Object& ball = named(s, "mirror_ball");
    CHECK(ball.animation.isStatic());
    CHECK(ball.material.mirror >= 0.9f);
    const glm::vec3 c = centreAt(ball, 0);
    const float d0 = glm::length(makeCameraFrame(s.camera, 320, 243, 0).eye() - c);
    for (int f = 1; f < s.settings.frameCount; ++f) {
        const CameraFrame cam = makeCameraFrame(s.camera, 320, 243, s.timeOfFrame(f));
        CHECK(glm::length(cam.eye() - c) == Approx(d0).epsilon(1e-4));
    }
    const glm::vec3 e0 = makeCameraFrame(s.camera, 320, 243, 0).eye() - c;
    const glm::vec3 e1 =
        makeCameraFrame(s.camera, 320, 243, s.timeOfFrame(s.settings.frameCount - 1)).eye() - c;
    const float turned = glm::degrees(std::acos(
        glm::dot(glm::normalize(glm::vec2(e0.x, e0.z)), glm::normalize(glm::vec2(e1.x, e1.z)))));
    CHECK(turned > 45.0f);
    int wood = 0;
    for (const Object& o : s.objects) wood += o.material.hasWood;
    CHECK(wood >= 2);  // something textured to reflect besides the floor
}

TEST_CASE("shot-fast-ball's ball crosses the frame at 18 px per frame", "[scene][shots]") {
    const Scene s = shot("fast-ball");
    const Object& ball = named(s, "ball");
    const int n = s.settings.frameCount;
    CHECK(project(s, 0, centreAt(ball, 0)).x < 0.0f);
    CHECK(project(s, n - 1, centreAt(ball, s.timeOfFrame(n - 1))).x > float(s.settings.width));
    for (int f = 1; f < n; ++f) {
        const float dx = project(s, f, centreAt(ball, s.timeOfFrame(f))).x -
                         project(s, f - 1, centreAt(ball, s.timeOfFrame(f - 1))).x;
        CHECK(dx == Approx(18.0f).margin(0.75f));
    }
    // It rolls: the turn per frame is the distance over the radius.
    const float step = glm::length(centreAt(ball, s.timeOfFrame(1)) - centreAt(ball, 0));
    CHECK(turnDegrees(ball, 0, s.timeOfFrame(1)) ==
          Approx(glm::degrees(step / 0.4f)).epsilon(1e-3));
}

TEST_CASE("shot-spin-sphere spins a wood sphere 20 degrees a frame in place", "[scene][shots]") {
    const Scene s = shot("spin-sphere");
    const Object& sphere = named(s, "wood_sphere");
    CHECK(sphere.material.hasWood);
    for (int f = 1; f < s.settings.frameCount; ++f) {
        const float t0 = s.timeOfFrame(f - 1), t1 = s.timeOfFrame(f);
        CHECK(glm::length(centreAt(sphere, t1) - centreAt(sphere, 0)) < 1e-5f);
        CHECK(turnDegrees(sphere, t0, t1) == Approx(20.0f).margin(0.01));
    }
}

TEST_CASE("shot-penumbra's moving occluder casts a wide penumbra on the static floor",
          "[scene][shots]") {
    const Scene s = shot("penumbra");
    CHECK(named(s, "floor").animation.isStatic());
    const Object& occluder = named(s, "occluder");
    const float t = s.timeOfFrame(s.settings.frameCount / 2);
    CHECK(glm::length(centreAt(occluder, t) - centreAt(occluder, 0)) > 1.0f);
    // Penumbra width on the floor (y = 0) of an edge at height h under a light of radius r at
    // height H: 2 r h / (H - h).
    const WorldSphereLight key = placeLight(s.lights.front(), t);
    const float h = centreAt(occluder, t).y, H = key.center.y;
    CHECK(2.0f * key.radius * h / (H - h) > 0.75f);
}

TEST_CASE("shot-spin-ushape spins one closed non-convex U mesh past edge-on", "[scene][shots]") {
    const Scene s = shot("spin-ushape");
    const Object& u = named(s, "u_shape");
    const auto* mesh = std::get_if<MeshShape>(&u.shape);
    REQUIRE(mesh);
    // Signed volume by the divergence theorem: positive means the faces point outwards. The
    // U (a 1.6 x 0.3 base and two 0.3 x 1.2 arms, 0.4 deep) fills half its convex hull
    // (1.6 x 1.5 x 0.4 = 0.96): not convex.
    double volume = 0;
    for (const glm::uvec3& t : mesh->triangles)
        volume += glm::dot(glm::dvec3(mesh->positions[t.x]),
                           glm::cross(glm::dvec3(mesh->positions[t.y]),
                                      glm::dvec3(mesh->positions[t.z]))) /
                  6.0;
    CHECK(volume == Approx(0.48).epsilon(1e-6));
    // Edge-on (the arms' plane through the eye, one arm behind the other) and face-on both
    // happen during the shot.
    const glm::vec3 eye = makeCameraFrame(s.camera, 320, 243, 0).eye();
    float mostEdgeOn = 1, mostFaceOn = 0;
    for (int f = 0; f < s.settings.frameCount; ++f) {
        const glm::mat4 m = u.modelAt(s.timeOfFrame(f));
        // Seen from above: the arms' axis against the direction to the eye.
        const glm::vec3 armsApart = glm::vec3(m * glm::vec4(1, 0, 0, 0));
        const glm::vec3 toEye = eye - glm::vec3(m[3]);
        const float c = std::abs(glm::dot(glm::normalize(glm::vec2(armsApart.x, armsApart.z)),
                                          glm::normalize(glm::vec2(toEye.x, toEye.z))));
        mostEdgeOn = std::min(mostEdgeOn, 1 - c);
        mostFaceOn = std::max(mostFaceOn, 1 - c);
    }
    CHECK(mostEdgeOn < 0.05f);
    CHECK(mostFaceOn > 0.9f);
}
