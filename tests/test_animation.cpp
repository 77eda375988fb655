#include <catch2/catch.hpp>
#include <glm/gtc/quaternion.hpp>

#include "renderer/animation.h"

using namespace mcnr;

namespace {
Animation twoKeys() {
    AnimationKey a, b;
    a.time = 1.0f;
    a.transform.translation = {0, 0, 0};
    a.transform.rotation = glm::angleAxis(0.0f, glm::vec3(0, 0, 1));
    a.transform.scale = 1.0f;
    b.time = 3.0f;
    b.transform.translation = {4, -2, 6};
    b.transform.rotation = glm::angleAxis(glm::radians(90.0f), glm::vec3(0, 0, 1));
    b.transform.scale = 3.0f;
    return Animation({b, a});  // out of order on purpose: keys are sorted
}
}  // namespace

TEST_CASE("slerp midpoint of two keys 90 degrees apart is the 45 degree rotation", "[animation]") {
    const RigidTransform mid = twoKeys().at(2.0f);
    const glm::quat expected = glm::angleAxis(glm::radians(45.0f), glm::vec3(0, 0, 1));
    CHECK(std::abs(glm::dot(mid.rotation, expected)) == Approx(1.0f).margin(1e-6));
    // Rotating x by the midpoint gives (cos 45, sin 45, 0): slerp, not nlerp of the matrices.
    const glm::vec3 x = glm::mat3_cast(mid.rotation) * glm::vec3(1, 0, 0);
    CHECK(x.x == Approx(std::sqrt(0.5f)).margin(1e-6));
    CHECK(x.y == Approx(std::sqrt(0.5f)).margin(1e-6));
    CHECK(mid.translation.x == Approx(2.0f));
    CHECK(mid.translation.y == Approx(-1.0f));
    CHECK(mid.translation.z == Approx(3.0f));
    CHECK(mid.scale == Approx(2.0f));
}

TEST_CASE("slerp is constant angular speed between keys", "[animation]") {
    const RigidTransform q = twoKeys().at(1.5f);  // a quarter of the way
    const glm::vec3 x = glm::mat3_cast(q.rotation) * glm::vec3(1, 0, 0);
    CHECK(std::atan2(x.y, x.x) == Approx(glm::radians(22.5f)).margin(1e-6));
}

TEST_CASE("the first key holds before it and the last after it", "[animation]") {
    const Animation anim = twoKeys();
    const RigidTransform before = anim.at(-5.0f), first = anim.at(1.0f);
    const RigidTransform after = anim.at(100.0f), last = anim.at(3.0f);
    CHECK(before.translation == first.translation);
    CHECK(before.scale == first.scale);
    CHECK(after.translation == last.translation);
    CHECK(after.translation == glm::vec3(4, -2, 6));
    CHECK(after.scale == 3.0f);
    CHECK(std::abs(glm::dot(after.rotation, last.rotation)) == Approx(1.0f));
}

TEST_CASE("slerp takes the short way round", "[animation]") {
    AnimationKey a, b;
    a.time = 0.0f;
    b.time = 1.0f;
    a.transform.rotation = glm::angleAxis(glm::radians(10.0f), glm::vec3(0, 1, 0));
    // The same 350-degree rotation written as a quaternion on the far hemisphere.
    b.transform.rotation = -glm::angleAxis(glm::radians(-10.0f), glm::vec3(0, 1, 0));
    const RigidTransform mid = Animation({a, b}).at(0.5f);
    const glm::vec3 z = glm::mat3_cast(mid.rotation) * glm::vec3(0, 0, 1);
    CHECK(z.z == Approx(1.0f).margin(1e-5));  // through 0 degrees, not through 180
}

TEST_CASE("the matrix is rotation and uniform scale then translation", "[animation]") {
    RigidTransform t;
    t.translation = {1, 2, 3};
    t.rotation = glm::angleAxis(glm::radians(90.0f), glm::vec3(0, 0, 1));
    t.scale = 2.0f;
    const glm::vec4 p = t.matrix() * glm::vec4(1, 0, 0, 1);
    CHECK(p.x == Approx(1.0f).margin(1e-6));
    CHECK(p.y == Approx(4.0f).margin(1e-6));
    CHECK(p.z == Approx(3.0f).margin(1e-6));
}
