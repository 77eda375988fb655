#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "renderer/scene_json.h"
#include "test_helpers.h"
#include "tools/render_options.h"

using namespace mcnr;
using Catch::Contains;

TEST_CASE("the paper scenes load with the paper's set-up", "[scene]") {
    for (const char* name : {"scenes/paper-wood.json", "scenes/paper-gray.json"}) {
        const Scene s = loadScene(test::sourcePath(name));
        CHECK(s.settings.width == 320);
        CHECK(s.settings.height == 243);
        CHECK(s.settings.frameCount == 30);
        CHECK(s.settings.samplesPerPixel == 1);
        CHECK(s.settings.lightSamples == 2);
        CHECK(s.lights.size() == 11);
        CHECK_FALSE(s.camera.animation.isStatic());
        int mirrors = 0, glossy = 0, moving = 0;
        bool wood = false;
        for (const Object& o : s.objects) {
            mirrors += o.material.mirror > 0.5f;
            glossy += o.material.specularColor != glm::vec3(0.0f);
            moving += !o.animation.isStatic();
            wood |= o.material.hasWood;
        }
        CHECK(mirrors >= 1);
        CHECK(glossy >= 2);
        CHECK(moving >= 1);
        CHECK(wood == (std::string(name).find("wood") != std::string::npos));
        bool mesh = false;
        for (const Object& o : s.objects) mesh |= std::holds_alternative<MeshShape>(o.shape);
        CHECK(mesh);
    }
}

TEST_CASE("bad scenes give one line naming the file and the JSON path and what was expected",
          "[scene]") {
    SECTION("malformed JSON gives line and column") {
        CHECK_THROWS_WITH(test::sceneFromJson("{\n  \"settings\": {\"width\": 3,,}\n}"),
                          Contains("test.json:2:") && Contains("malformed JSON"));
    }
    SECTION("unknown key") {
        CHECK_THROWS_WITH(test::sceneFromJson(R"({"settings": {"widht": 3}})"),
                          Contains("test.json: /settings/widht: unknown key") && Contains("width"));
    }
    SECTION("wrong type") {
        CHECK_THROWS_WITH(
            test::sceneFromJson(R"({"settings": {"width": "wide"}})"),
            Contains("/settings/width: expected a positive integer, found a string \"wide\""));
        CHECK_THROWS_WITH(test::sceneFromJson(R"({"camera": {"position": [1, 2]}})"),
                          Contains("/camera/position: expected an array of 3 numbers"));
    }
    SECTION("negative radius") {
        CHECK_THROWS_WITH(
            test::sceneFromJson(R"({"objects": [{"type": "sphere", "radius": -1}]})"),
            Contains("/objects/0/radius: expected a positive number, found a number -1"));
        CHECK_THROWS_WITH(test::sceneFromJson(R"({"lights": [{}, {"radius": -0.5}]})"),
                          Contains("/lights/1/radius: expected a positive number"));
    }
    SECTION("zero image size") {
        CHECK_THROWS_WITH(
            test::sceneFromJson(R"({"settings": {"height": 0}})"),
            Contains("/settings/height: expected a positive integer, found a number 0"));
    }
    SECTION("other checks") {
        CHECK_THROWS_WITH(test::sceneFromJson(R"({"objects": [{"type": "cone"}]})"),
                          Contains("/objects/0/type: expected one of"));
        CHECK_THROWS_WITH(test::sceneFromJson(R"({"objects": [{"type": "box", "radius": 1}]})"),
                          Contains("/objects/0/radius: only a sphere has a radius"));
        CHECK_THROWS_WITH(
            test::sceneFromJson(R"({"objects": [{"type": "sphere", "material": "chrome"}]})"),
            Contains("/objects/0/material: expected the name of a material"));
        CHECK_THROWS_WITH(
            test::sceneFromJson(
                R"({"objects": [{"type": "sphere", "animation": [{"time": 0}, {"time": 0}]}]})"),
            Contains("/objects/0/animation/1/time"));
        CHECK_THROWS_WITH(
            test::sceneFromJson(R"({"objects": [{"type": "mesh", "file": "nope.obj"}]})"),
            Contains("nope.obj: cannot open") && Contains("/objects/0/file"));
        CHECK_THROWS_WITH(test::sceneFromJson(R"({"settings": {"fps": 1e999}})"),
                          Contains("malformed JSON"));
    }
    SECTION("missing file") {
        CHECK_THROWS_WITH(loadScene("/no/such/scene.json"),
                          Contains("/no/such/scene.json: cannot open"));
    }
}

TEST_CASE("a key with a null character is a key like any other", "[scene]") {
    // Found reading what fuzz_scene drives (then run through it): material names were looked
    // up through c_str(), so "a\u0000b" became "a", and a json::out_of_range escaped instead of
    // a SceneError (mcnr: exit 1, not 2).
    const Scene s = test::sceneFromJson(
        R"({"materials": {"a\u0000b": {"color": [1, 0, 0]}, "a": {"color": [0, 1, 0]}},
            "objects": [{"type": "sphere", "material": "a\u0000b"}]})");
    REQUIRE(s.objects.size() == 1);
    CHECK(s.objects[0].material.baseColor == glm::vec3(1, 0, 0));
    CHECK_THROWS_AS(test::sceneFromJson(R"({"materials": {"a\u0000b": {"colour": 1}}})"),
                    SceneError);
}

TEST_CASE("numbers are checked after conversion to the float the renderer uses", "[scene]") {
    // A finite double that is inf or 0 as a float used to pass, then abort inside Embree or
    // make the object vanish.
    CHECK_THROWS_WITH(test::sceneFromJson(R"({"camera": {"position": [0, 0, 1e308]}})"),
                      Contains("/camera/position/2: expected a number within +-1e+12, found a "
                               "number 1e+308"));
    CHECK_THROWS_WITH(test::sceneFromJson(R"({"settings": {"fps": 1e-300}})"),
                      Contains("/settings/fps: expected a positive number in [1e-06, 1e+06]"));
    CHECK_THROWS_WITH(
        test::sceneFromJson(
            R"({"objects": [{"type": "sphere", "transform": {"translation": [1e308, 0, 0]}}]})"),
        Contains("/objects/0/transform/translation/0: expected a number within"));
    CHECK_THROWS_WITH(
        test::sceneFromJson(R"({"objects": [{"type": "sphere", "transform": {"scale": 1e308}}]})"),
        Contains("/objects/0/transform/scale: expected a positive number in [1e-06, 1e+06]"));
    CHECK_THROWS_WITH(
        test::sceneFromJson(R"({"objects": [{"type": "sphere", "transform": {"scale": 1e-300}}]})"),
        Contains("/objects/0/transform/scale: expected a positive number in"));
    CHECK_THROWS_WITH(test::sceneFromJson(R"({"objects": [{"type": "sphere", "radius": 1e308}]})"),
                      Contains("/objects/0/radius: expected a positive number in"));
    CHECK_THROWS_WITH(test::sceneFromJson(R"({"lights": [{"radius": 1e-60}]})"),
                      Contains("/lights/0/radius: expected a positive number in"));
    CHECK_THROWS_WITH(test::sceneFromJson(R"({"lights": [{"intensity": 1e39}]})"),
                      Contains("/lights/0/intensity: expected a number that fits a float"));
    CHECK_THROWS_WITH(
        test::sceneFromJson(R"({"objects": [{"type": "box", "animation": [{"time": 1e39}]}]})"),
        Contains("/objects/0/animation/0/time: expected a number that fits a float"));
    CHECK_THROWS_WITH(test::sceneFromJson(R"({"camera": {"up": [0, 1e300, 0]}})"),
                      Contains("/camera/up/1: expected a number within"));
    // The largest values that are allowed still load.
    const Scene s = test::sceneFromJson(
        R"({"settings": {"fps": 1e6}, "lights": [{"intensity": 3e38}],
            "objects": [{"type": "sphere", "radius": 1e12, "transform": {"scale": 1e6}}]})");
    CHECK(s.settings.framesPerSecond == 1e6f);
    CHECK(s.lights[0].intensity == 3e38f);
}

TEST_CASE("frame ranges outside the scene are rejected before rendering", "[scene]") {
    RenderOptions o;
    o.scenePath = test::sourcePath("scenes/paper-gray.json");
    FrameRange range;
    o.frames = "3-4";
    loadSceneWithOverrides(o, range);
    CHECK(range.first == 3);
    CHECK(range.last == 4);
    o.frames = "28-30";
    CHECK_THROWS_WITH(loadSceneWithOverrides(o, range),
                      Contains("--frames: expected frames within 0-29"));
    // The one grammar: a list of frames and ranges; the denoising subcommands need them
    // consecutive.
    std::vector<int> frames;
    o.frames = "3,5,10-12";
    loadSceneWithOverrides(o, frames);
    CHECK(frames == std::vector<int>{3, 5, 10, 11, 12});
    CHECK(frameListText(frames) == "3,5,10-12");
    CHECK_THROWS_WITH(loadSceneWithOverrides(o, range),
                      Contains("--frames: expected consecutive frames (the denoiser's window), "
                               "found 3,5,10-12"));
    o.frames = "12,10-11";
    loadSceneWithOverrides(o, range);
    CHECK(range.first == 10);
    CHECK(range.last == 12);
    o.frames = "";
    loadSceneWithOverrides(o, frames);
    CHECK(frames.size() == 30);
    o.frames = "5-2";
    CHECK_THROWS_AS(loadSceneWithOverrides(o, range), InputError);
    o.frames = "-1";
    CHECK_THROWS_AS(loadSceneWithOverrides(o, range), InputError);
    o.frames = "";
    o.spp = 0;
    CHECK_THROWS_WITH(loadSceneWithOverrides(o, range), Contains("--spp"));
}

TEST_CASE("scene overrides (-D key.path=value) set a value before the scene is checked",
          "[scene]") {
    RenderOptions o;
    o.scenePath = test::sourcePath("scenes/paper-gray.json");
    std::vector<int> frames;
    o.defines = {"settings.width=64", "settings.frames=5", "lights.0.radius=0.5"};
    const Scene s = loadSceneWithOverrides(o, frames);
    CHECK(s.settings.width == 64);
    CHECK(s.settings.height == 243);
    CHECK(frames.size() == 5);
    CHECK(s.lights[0].radius == 0.5f);
    // The scene's own checks apply to the value, with its key path.
    o.defines = {"settings.width=0"};
    CHECK_THROWS_WITH(loadSceneWithOverrides(o, frames),
                      Contains("/settings/width: expected a positive integer"));
    o.defines = {"settings.width=wide"};
    CHECK_THROWS_WITH(loadSceneWithOverrides(o, frames),
                      Contains("/settings/width: expected a positive integer, found a string"));
    o.defines = {"settings.colour=1"};
    CHECK_THROWS_WITH(loadSceneWithOverrides(o, frames), Contains("/settings/colour: unknown key"));
    // Paths that name nothing in the scene.
    o.defines = {"setings.width=64"};
    CHECK_THROWS_WITH(loadSceneWithOverrides(o, frames),
                      Contains("-D setings.width=64: ") && Contains("no key /setings"));
    o.defines = {"lights.99.radius=1"};
    CHECK_THROWS_WITH(loadSceneWithOverrides(o, frames),
                      Contains("/lights is an array of 11, found index \"99\""));
    o.defines = {"settings.width"};
    CHECK_THROWS_WITH(loadSceneWithOverrides(o, frames), Contains("expected key.path=value"));
    o.defines = {"settings..width=3"};
    CHECK_THROWS_AS(loadSceneWithOverrides(o, frames), SceneError);
    o.defines = {"settings.width.x=3"};
    CHECK_THROWS_WITH(loadSceneWithOverrides(o, frames), Contains("not an object or array"));
}

TEST_CASE("obj coordinates beyond what Embree takes are rejected with the line", "[scene]") {
    const auto path = std::filesystem::temp_directory_path() / "mcnr_test_far.obj";
    std::ofstream(path) << "v 0 0 0\nv 0 1 0\nv 0 0 -1e20\nf 1 2 3\n";
    CHECK_THROWS_WITH(loadObj(path.string()),
                      Contains("mcnr_test_far.obj:3: expected coordinates within +-1e+12"));
    CHECK_THROWS_WITH(loadObj(std::filesystem::temp_directory_path().string()),
                      Contains("expected a .obj file"));
}

TEST_CASE("obj files are read into triangles", "[scene]") {
    const MeshShape m = loadObj(test::sourcePath("scenes/meshes/icosahedron.obj"));
    CHECK(m.positions.size() == 12);
    CHECK(m.triangles.size() == 20);
    for (const glm::vec3& p : m.positions) CHECK(glm::length(p) == Approx(1.0f).epsilon(1e-5));
}
