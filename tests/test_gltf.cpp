// glTF 2.0 scenes: the Khronos sample assets in tests/data/gltf/ (README there), files written
// here (lights, errors), and `mcnr run` on an animated file.
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "denoise/motion.h"
#include "renderer/gltf_scene.h"
#include "renderer/integrator.h"
#include "test_helpers.h"
#include "tools/frame_io.h"

using namespace mcnr;
namespace fs = std::filesystem;

namespace {

std::string asset(const std::string& name) {
    return test::sourcePath("tests/data/gltf/" + name);
}

// A fresh folder for one test's files.
fs::path scratch(const std::string& name) {
    const fs::path dir = fs::temp_directory_path() / ("mcnr_test_gltf_" + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

void checkMatrix(const glm::mat4& actual, const glm::mat4& expected) {
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) {
            INFO("column " << c << " row " << r);
            CHECK(actual[c][r] == Approx(expected[c][r]).margin(1e-5));
        }
}

glm::mat4 translate(float x, float y, float z) {
    return glm::translate(glm::mat4(1.0f), glm::vec3(x, y, z));
}
glm::mat4 rotate(float degrees, glm::vec3 axis) {
    return glm::rotate(glm::mat4(1.0f), glm::radians(degrees), axis);
}

// A quad on y = 0 (two triangles, 2 by 2 about the origin, facing +y) in floor.bin, and a
// glTF text that uses it with the given extra top-level keys and nodes.
// The floor's UVs follow x and z ((0, 0) at x = z = -1), read when `material` has a
// baseColorTexture (then it is checker.png).
void writeFloor(const fs::path& dir, const std::string& extensionsAndLights,
                const std::string& extraNodes, const std::string& sceneNodes,
                const std::string& material = R"({"pbrMetallicRoughness": {
        "baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0, "roughnessFactor": 1}})") {
    const float positions[] = {-1, 0, -1, -1, 0, 1, 1, 0, 1, 1, 0, -1};
    const uint16_t indices[] = {0, 1, 2, 0, 2, 3};
    const float uvs[] = {0, 0, 0, 1, 1, 1, 1, 0};
    std::ofstream bin(dir / "floor.bin", std::ios::binary);
    bin.write(reinterpret_cast<const char*>(positions), sizeof positions);
    bin.write(reinterpret_cast<const char*>(indices), sizeof indices);
    bin.write(reinterpret_cast<const char*>(uvs), sizeof uvs);
    bin.close();
    const bool textured = material.find("baseColorTexture") != std::string::npos;
    std::ofstream gltf(dir / "floor.gltf");
    gltf << R"({
  "asset": {"version": "2.0"},
  "buffers": [{"uri": "floor.bin", "byteLength": 92}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48},
                  {"buffer": 0, "byteOffset": 48, "byteLength": 12},
                  {"buffer": 0, "byteOffset": 60, "byteLength": 32}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                 "min": [-1, 0, -1], "max": [1, 0, 1]},
                {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"},
                {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"}],
  "materials": [)"
         << material << R"(],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0)"
         << (textured ? R"(, "TEXCOORD_0": 2)" : "") << R"(}, "indices": 1, "material": 0}]}],
  "textures": [{"source": 0}],
  "images": [{"uri": "checker.png"}],
  "cameras": [{"type": "perspective", "perspective": {"yfov": 0.5, "znear": 0.01}}],
  "nodes": [{"mesh": 0},
            {"camera": 0, "translation": [0, 3, 0], "rotation": [-0.70710678, 0, 0, 0.70710678]})"
         << extraNodes << R"(],
  "scenes": [{"nodes": [0, 1)"
         << sceneNodes << R"(]}],
  "scene": 0)"
         << extensionsAndLights << "\n}\n";
}

int runMcnr(const std::string& args) {
    const std::string command = std::string(MCNR_EXE) + " " + args;
    const int status = std::system(command.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST_CASE("each Khronos sample loads with its objects", "[gltf]") {
    struct Expected {
        const char* file;
        size_t objects;
        bool deforming;
        int frames;
    };
    // Frames: the animation's last key at 30 fps, frame 0 at t = 0; a still file keeps 30.
    for (const Expected& e :
         {Expected{"BoxAnimated.gltf", 2, false, 113},
          Expected{"AnimatedTriangle.gltf", 1, false, 31}, Expected{"Cameras.gltf", 1, false, 30},
          Expected{"SimpleSkin.gltf", 1, true, 166}, Expected{"SimpleMorph.gltf", 1, true, 121}}) {
        INFO(e.file);
        const Scene s = loadScene(asset(e.file));
        REQUIRE(s.objects.size() == e.objects);
        CHECK(s.objects[0].deforming == e.deforming);
        CHECK(s.settings.frameCount == e.frames);
        CHECK(s.lights.size() == 2);  // none in the files: the default key and fill
        for (const Object& o : s.objects) CHECK(std::holds_alternative<SharedMeshShape>(o.shape));
    }
}

TEST_CASE("BoxAnimated: the hierarchy's transforms at given times, computed from the file",
          "[gltf][animation]") {
    const Scene s = loadScene(asset("BoxAnimated.gltf"));
    // Object 1 is node 3 (outer box, static); object 2 is node 2, under nodes 0 and 1.
    REQUIRE(s.objects[0].material.baseColor.x == Approx(0.3016040027));
    checkMatrix(s.objects[0].modelAt(2.0f), glm::mat4(1.0f));
    const Object& inner = s.objects[1];
    // Node 0's translation keys: y = 0, 2.52, 2.52, 0 at t = 0, 1.25, 2.5, 3.70833.
    checkMatrix(inner.modelAt(0.625f), translate(0, 1.26f, 0));
    // Node 2's rotation starts at t = 1.25: until then the first key (identity) holds.
    checkMatrix(inner.modelAt(1.0f), translate(0, 2.016f, 0));
    // Its keys are -identity and a half turn about x (90 degrees apart as quaternions);
    // slerp the short way is a turn of 180 u degrees about +x. At the midpoint, 90 degrees:
    checkMatrix(inner.modelAt(1.875f), translate(0, 2.52f, 0) * rotate(90, {1, 0, 0}));
    // At a quarter, slerp gives 45 degrees; nlerp would give 2 atan(1/3) = 36.87.
    const glm::mat4 quarter = inner.modelAt(1.5625f);
    checkMatrix(quarter, translate(0, 2.52f, 0) * rotate(45, {1, 0, 0}));
    const glm::vec3 y = glm::normalize(glm::vec3(quarter[1]));
    CHECK(glm::degrees(std::atan2(y.z, y.y)) == Approx(45.0f).margin(1e-3));
    // After the last keys everything holds.
    checkMatrix(inner.modelAt(10.0f), rotate(180, {1, 0, 0}));
}

TEST_CASE("AnimatedTriangle: rotation keys slerped the short way through a full turn",
          "[gltf][animation]") {
    const Scene s = loadScene(asset("AnimatedTriangle.gltf"));
    const Object& o = s.objects[0];
    checkMatrix(o.modelAt(0.125f), rotate(45, {0, 0, 1}));
    checkMatrix(o.modelAt(0.5f), rotate(180, {0, 0, 1}));
    // Keys at 270 and 360 degrees (quaternions (0, 0, .707, -.707) and identity).
    checkMatrix(o.modelAt(0.875f), rotate(315, {0, 0, 1}));
}

TEST_CASE("Cameras: the first perspective camera, through its node", "[gltf][camera]") {
    const Scene s = loadScene(asset("Cameras.gltf"));
    CHECK(s.camera.verticalFovDegrees == Approx(glm::degrees(0.7f)));
    checkMatrix(s.camera.cameraToWorld(0.0f), translate(0.5f, 0.5f, 3.0f));
    // The mesh node's rotation (-45 degrees about x, as its quaternion says) is kept.
    const glm::vec3 y(s.objects[0].modelAt(0.0f)[1]);
    CHECK(y.y == Approx(std::cos(glm::radians(45.0f))).margin(1e-3));
}

TEST_CASE("SimpleMorph: the static pose at the default weights", "[gltf]") {
    const Scene s = loadScene(asset("SimpleMorph.gltf"));
    const TriangleMesh& m = *std::get<SharedMeshShape>(s.objects[0].shape).mesh;
    REQUIRE(m.positions.size() == 3);
    // (0.5, 0.5, 0) + 0.5 (-1, 1, 0) + 0.5 (1, 1, 0)
    CHECK(m.positions[2].x == Approx(0.5f));
    CHECK(m.positions[2].y == Approx(1.5f));
}

TEST_CASE("node animation: STEP, CUBICSPLINE and general matrices", "[gltf][animation]") {
    KeyTrack step;
    step.interpolation = Interpolation::Step;
    step.times = {0.0f, 1.0f};
    step.values = {glm::vec4(0.0f), glm::vec4(2.0f)};
    CHECK(step.at(0.99f, false).x == 0.0f);
    CHECK(step.at(1.0f, false).x == 2.0f);

    // Cubic Hermite from 0 to 1 with out-tangent 3 and in-tangent 0 over 2 s: at s = 1/2,
    // p = 0.5 v1 + dt (1/8 - 1/2 + 1/2) b0 + dt (1/8 - 1/4) a1 = 0.5 + 2 * 0.125 * 3 = 1.25.
    KeyTrack cubic;
    cubic.interpolation = Interpolation::CubicSpline;
    cubic.times = {0.0f, 2.0f};
    cubic.values = {glm::vec4(9.0f), glm::vec4(0.0f), glm::vec4(3.0f),   // a0, v0, b0
                    glm::vec4(0.0f), glm::vec4(1.0f), glm::vec4(9.0f)};  // a1, v1, b1
    CHECK(cubic.at(1.0f, false).x == Approx(1.25f));
    CHECK(cubic.at(-1.0f, false).x == 0.0f);  // first value, not the tangent, holds
    CHECK(cubic.at(5.0f, false).x == 1.0f);

    // Non-uniform scale is kept, and normals go by the inverse transpose.
    NodeTransform n;
    n.scale = {1.0f, 4.0f, 1.0f};
    n.rotation = glm::angleAxis(glm::radians(30.0f), glm::vec3(0, 0, 1));
    const glm::mat4 m = n.localAt(0.0f);
    checkMatrix(m, rotate(30, {0, 0, 1}) * glm::scale(glm::mat4(1.0f), glm::vec3(1, 4, 1)));
}

TEST_CASE("a deforming object is never predicted, and sequence.json keeps the flag",
          "[gltf][denoiser]") {
    const Scene s = loadScene(asset("SimpleSkin.gltf"));
    Renderer r(s);
    const FrameTransforms a = r.transforms(0), b = r.transforms(1);
    REQUIRE(a.deforming.size() == 2);
    CHECK(a.deforming[1] == 1);
    const PairMotion motion(a, b);
    CHECK_FALSE(motion.hasId(1));
    CHECK(motion.objectClass[1] != motion.eyeClass);
    CHECK(motion.hasId(0));

    const fs::path dir = scratch("sequence");
    writeSequence((dir / "sequence.json").string(), sequenceOf(r));
    const Sequence read = readSequence((dir / "sequence.json").string());
    REQUIRE(read.frames.size() == size_t(s.settings.frameCount));
    CHECK(read.frames[3].deforming == std::vector<uint8_t>{0, 1});
    // A rigid scene's file has no key, and reads back as all rigid.
    Renderer box(loadScene(asset("BoxAnimated.gltf")));
    writeSequence((dir / "box.json").string(), sequenceOf(box));
    CHECK(readSequence((dir / "box.json").string()).frames[0].deforming.empty());
}

TEST_CASE("KHR_lights_punctual point lights light the scene as spheres of their intensity",
          "[gltf][lights]") {
    const fs::path dir = scratch("lights");
    // A point light 1 above the floor's centre, 2 candela, radius 0.02 (extras).
    writeFloor(
        dir,
        R"(,
  "extensionsUsed": ["KHR_lights_punctual"],
  "extensions": {"KHR_lights_punctual": {"lights": [
      {"type": "point", "color": [1, 1, 1], "intensity": 2, "extras": {"radius": 0.02}}]}})",
        R"(, {"translation": [0, 1, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}})",
        ", 2");
    Scene s = loadScene((dir / "floor.gltf").string());
    REQUIRE(s.lights.size() == 1);
    CHECK(s.lights[0].radius == 0.02f);
    s.settings.width = 40;
    s.settings.height = 30;
    s.settings.lightSamples = 8;
    Renderer r(s);
    const Frame f = r.renderFrame(0);
    // Irradiance of a small sphere of intensity I at distance d, angle theta: I cos / d^2;
    // the shadow field is E / pi.
    const CameraFrame cam = r.camera(0);
    double ratio = 0.0;
    int counted = 0;
    for (int y = 10; y < 20; ++y)
        for (int x = 15; x < 25; ++x) {
            const size_t p = size_t(y) * 40 + size_t(x);
            REQUIRE(f.id[p] == 1u);
            const Ray ray = cam.generateRay(float(x) + 0.5f, float(y) + 0.5f);
            const glm::vec3 hit = ray.origin + (-ray.origin.y / ray.direction.y) * ray.direction;
            const glm::vec3 toLight = glm::vec3(0, 1, 0) - hit;
            const float d2 = glm::dot(toLight, toLight);
            const float expected = 2.0f * (toLight.y / std::sqrt(d2)) / d2 / float(M_PI);
            ratio += f.field(Field::Shadow)[p].x / expected;
            ++counted;
        }
    CHECK(ratio / counted == Approx(1.0).epsilon(0.03));
}

TEST_CASE("a glTF without lights gets default lights and renders lit", "[gltf][lights]") {
    Scene s = loadScene(asset("BoxAnimated.gltf"));
    s.settings.width = 40;
    s.settings.height = 30;
    Renderer r(s);
    const Frame f = r.renderFrame(0);
    int lit = 0, seen = 0, onBorder = 0;
    for (int y = 0; y < 30; ++y)
        for (int x = 0; x < 40; ++x) {
            const size_t p = size_t(y) * 40 + size_t(x);
            const bool object = f.id[p] != kBackgroundId;
            seen += object;
            onBorder += object && (x == 0 || y == 0 || x == 39 || y == 29);
            lit += f.field(Field::Shadow)[p].x > 0.05f;
        }
    // The default camera frames the boxes' whole motion: they are in view, not cut off.
    CHECK(seen > int(f.pixelCount()) / 40);
    CHECK(onBorder == 0);
    CHECK(lit > seen / 3);
}

TEST_CASE("bad glTF files: one line naming the file and the problem", "[gltf][errors]") {
    const fs::path dir = scratch("errors");
    writeFloor(dir, "", "", "");
    REQUIRE_NOTHROW(loadScene((dir / "floor.gltf").string()));

    auto message = [](const fs::path& file) -> std::string {
        try {
            loadScene(file.string());
        } catch (const SceneError& e) {
            return e.what();
        }
        return "no error";
    };
    // A truncated .gltf is not valid JSON.
    {
        std::ifstream in(dir / "floor.gltf");
        const std::string text((std::istreambuf_iterator<char>(in)), {});
        std::ofstream(dir / "cut.gltf") << text.substr(0, text.size() / 2);
        const std::string m = message(dir / "cut.gltf");
        CHECK(m.find((dir / "cut.gltf").string() + ": cannot load the glTF file: ") == 0);
        CHECK(m.find('\n') == std::string::npos);
    }
    // A truncated .bin is shorter than its byteLength.
    fs::resize_file(dir / "floor.bin", 30);
    {
        const std::string m = message(dir / "floor.gltf");
        INFO(m);
        CHECK(m.find((dir / "floor.gltf").string() + ": ") == 0);
        CHECK(m.find("floor.bin") != std::string::npos);
    }
    // A missing .bin is named.
    fs::remove(dir / "floor.bin");
    {
        const std::string m = message(dir / "floor.gltf");
        INFO(m);
        CHECK(m.find((dir / "floor.gltf").string() + ": ") == 0);
        CHECK(m.find("floor.bin") != std::string::npos);
        CHECK(m.find('\n') == std::string::npos);
    }
    // The executable says it in one line, exits with 2 and writes nothing.
    const fs::path out = dir / "out";
    CHECK(runMcnr("run " + (dir / "floor.gltf").string() + " -o " + out.string() +
                  " --no-reference --quiet 2> " + (dir / "stderr.txt").string()) == 2);
    CHECK_FALSE(fs::exists(out));
    std::ifstream err(dir / "stderr.txt");
    std::string line, rest;
    std::getline(err, line);
    CHECK(line.find("floor.bin") != std::string::npos);
    CHECK_FALSE(std::getline(err, rest));
}

TEST_CASE("mcnr run renders BoxAnimated's frames and its objects move", "[gltf][run]") {
    const fs::path dir = scratch("run");
    // The Khronos file with render settings in its scene's extras (40x30), as Blender writes
    // a scene's custom properties.
    nlohmann::json box;
    std::ifstream(asset("BoxAnimated.gltf")) >> box;
    box["scenes"][0]["extras"] = {{"mcnr", {{"settings", {{"width", 40}, {"height", 30}}}}}};
    std::ofstream(dir / "BoxAnimated.gltf") << box.dump();
    REQUIRE(loadScene((dir / "BoxAnimated.gltf").string()).settings.width == 40);
    REQUIRE(runMcnr("run " + (dir / "BoxAnimated.gltf").string() + " -o " + (dir / "out").string() +
                    " --frames 20-23 --spp 1 --no-reference --quiet") == 0);
    const fs::path out = dir / "out";
    const Sequence seq = readSequence((out / "noisy" / "sequence.json").string());
    REQUIRE(seq.frames.size() == 113);
    // The inner box (object 2) rises with node 0's translation between frames 20 and 23.
    const float y20 = seq.frames[20].model[2][3][1], y23 = seq.frames[23].model[2][3][1];
    CHECK(y23 - y20 == Approx(2.52f * 3.0f / 30.0f / 1.25f).margin(1e-4));
    // And the pictures change where it is: the ids of some pixels differ.
    const Frame a = readFrameExr(framePath((out / "noisy").string(), 20, "exr"));
    const Frame b = readFrameExr(framePath((out / "noisy").string(), 23, "exr"));
    REQUIRE(a.width == 40);
    int changed = 0;
    for (size_t p = 0; p < a.pixelCount(); ++p) changed += a.id[p] != b.id[p];
    CHECK(changed > 3);
    CHECK(fs::exists(framePath((out / "final").string(), 23, "png")));
}

TEST_CASE("the Blender export renders with its camera, light, wood and motion", "[gltf][blender]") {
    // scenes/blender/make_scene.py: Blender's z-up (x, y, z) is glTF's (x, z, -y).
    Scene s = loadScene(test::sourcePath("scenes/blender/tumbling-box.gltf"));
    REQUIRE(s.objects.size() == 3);
    CHECK(s.settings.frameCount == 61);  // 2 s at 30 fps
    const Object& box = s.objects[1];
    CHECK(box.name == "box");
    checkMatrix(box.modelAt(0.0f), translate(-1.5f, 0.5f, 0.0f));
    checkMatrix(box.modelAt(2.0f), translate(1.5f, 0.5f, -0.5f) * rotate(90, {0, 1, 0}));
    CHECK(s.objects[2].material.hasWood);  // the material's custom property "mcnr"
    CHECK(s.objects[2].material.wood.ringFrequency == 9.0f);
    REQUIRE(s.lights.size() == 1);
    CHECK(s.lights[0].radius == 0.25f);  // the light's custom property "radius"
    const glm::vec3 eye0(s.camera.cameraToWorld(0.0f)[3]), eye2(s.camera.cameraToWorld(2.0f)[3]);
    CHECK(eye0.z == Approx(9.0f).margin(1e-4));
    CHECK(eye2.z == Approx(7.0f).margin(1e-4));

    s.settings.width = 40;
    s.settings.height = 30;
    Renderer r(s);
    const Frame f0 = r.renderFrame(0), f60 = r.renderFrame(60);
    int lit = 0, moved = 0;
    std::set<uint32_t> ids;
    for (size_t p = 0; p < f0.pixelCount(); ++p) {
        ids.insert(f0.id[p]);
        lit += f0.field(Field::Shadow)[p].x > 0.1f;
        moved += f0.id[p] != f60.id[p];
    }
    CHECK(ids == std::set<uint32_t>{0, 1, 2, 3});  // floor, box and ball in view
    CHECK(lit > int(f0.pixelCount()) / 3);
    CHECK(moved > 30);
}

TEST_CASE("a JSON scene places a glTF file with its own transform, animation and material",
          "[gltf][scene]") {
    const Scene s = test::sceneFromJson(R"({
      "objects": [{"name": "boxes", "type": "gltf", "file": ")" +
                                        asset("BoxAnimated.gltf") + R"(",
                   "transform": {"translation": [0, 0, -2]},
                   "animation": [{"time": 0, "axis_angle": [0, 1, 0, 0]},
                                 {"time": 2, "axis_angle": [0, 1, 0, 90]}],
                   "material": {"wood": {"ring_frequency": 10}}}]})");
    REQUIRE(s.objects.size() == 2);
    CHECK(s.objects[1].name == "boxes/node2");
    CHECK(s.objects[1].material.hasWood);
    // JSON animation * JSON transform * the file's node matrices.
    checkMatrix(s.objects[1].modelAt(0.625f),
                rotate(28.125f, {0, 1, 0}) * translate(0, 0, -2) * translate(0, 1.26f, 0));
    CHECK(s.files.size() == 1);  // the glTF itself (its buffers are embedded)
}

TEST_CASE("baseColorTexture is looked up at the hit's UV through OpenImageIO", "[gltf][texture]") {
    const fs::path dir = scratch("texture");
    // Left half (u < 1/2) red, right half blue, 8x8 texels; clamped at the edges.
    OIIO::ImageBuf checker(OIIO::ImageSpec(8, 8, 3, OIIO::TypeDesc::UINT8));
    OIIO::ImageBufAlgo::fill(checker, {1.0f, 0.0f, 0.0f}, OIIO::ROI(0, 4, 0, 8));
    OIIO::ImageBufAlgo::fill(checker, {0.0f, 0.0f, 1.0f}, OIIO::ROI(4, 8, 0, 8));
    REQUIRE(checker.write((dir / "checker.png").string()));
    writeFloor(dir, "", "", "", R"({"pbrMetallicRoughness": {"baseColorFactor": [0.5, 1, 1, 1],
        "baseColorTexture": {"index": 0}, "metallicFactor": 0}})");
    Scene s = loadScene((dir / "floor.gltf").string());
    s.settings.width = 40;
    s.settings.height = 30;
    Renderer r(s);
    const Frame f = r.renderFrame(0);
    // The camera looks down -y with +x to the right of the image: u = (x + 1) / 2.
    const glm::vec3 left = f.field(Field::Albedo)[15 * 40 + 8];
    const glm::vec3 right = f.field(Field::Albedo)[15 * 40 + 31];
    CHECK(left.x == Approx(0.5f).margin(0.02));  // factor 0.5 times sRGB 1 = 1
    CHECK(left.z == Approx(0.0f).margin(0.02));
    CHECK(right.x == Approx(0.0f).margin(0.02));
    CHECK(right.z == Approx(1.0f).margin(0.02));

    // A missing image is an error naming it.
    fs::remove(dir / "checker.png");
    try {
        loadScene((dir / "floor.gltf").string());
        FAIL("no error for a missing image");
    } catch (const SceneError& e) {
        CHECK(std::string(e.what()).find("image 0 \"checker.png\": file not found") !=
              std::string::npos);
    }
}
