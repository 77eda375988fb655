#include "scene_json.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <initializer_list>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "renderer/gltf_scene.h"

namespace mcnr {
namespace {

using nlohmann::json;

constexpr double kFloatMax = std::numeric_limits<float>::max();
constexpr double kFloatMin = std::numeric_limits<float>::min();
// Positions, sizes and radii: Embree rejects rays and primitives beyond 1.8e18, and a scale of
// up to kMaxScale must keep a mesh within that.
constexpr double kMaxCoordinate = 1e12, kMaxScale = 1e6;
// Every frame's time (frame / fps, up to 2^20 frames) must be a finite float.
constexpr double kMinFps = 1e-6, kMaxFps = 1e6;

std::string shortNumber(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", v);
    return text;
}

std::string typeName(const json& j) {
    if (j.is_number()) return "a number " + j.dump();
    if (j.is_string()) return "a string " + j.dump();
    if (j.is_boolean()) return std::string("a boolean ") + j.dump();
    if (j.is_array()) return "an array of " + std::to_string(j.size());
    if (j.is_object()) return "an object";
    return "null";
}

// A JSON value with its path, so every error can say where it is.
class Node {
  public:
    Node(const json& value, std::string path, const std::string& file)
        : value_(value), path_(std::move(path)), file_(file) {}

    [[noreturn]] void fail(const std::string& expected) const {
        throw SceneError(file_ + ": " + (path_.empty() ? "/" : path_) + ": expected " + expected +
                         ", found " + typeName(value_));
    }
    [[noreturn]] void failValue(const std::string& message) const {
        throw SceneError(file_ + ": " + (path_.empty() ? "/" : path_) + ": " + message);
    }

    const json& value() const { return value_; }
    const std::string& path() const { return path_; }

    // An object whose keys must all be in `allowed`.
    void requireObject(std::initializer_list<const char*> allowed) const {
        if (!value_.is_object()) fail("an object");
        const std::set<std::string> keys(allowed.begin(), allowed.end());
        for (auto it = value_.begin(); it != value_.end(); ++it) {
            if (!keys.count(it.key())) {
                std::string list;
                for (const char* k : allowed) list += (list.empty() ? "" : ", ") + std::string(k);
                throw SceneError(file_ + ": " + path_ + "/" + it.key() +
                                 ": unknown key (expected one of: " + list + ")");
            }
        }
    }
    // std::string, not const char*: a key may hold a null character ("a\u0000b").
    bool has(const std::string& key) const { return value_.contains(key); }
    Node operator[](const std::string& key) const {
        return Node(value_.at(key), path_ + "/" + key, file_);
    }
    Node operator[](size_t i) const {
        return Node(value_.at(i), path_ + "/" + std::to_string(i), file_);
    }
    size_t arraySize() const {
        if (!value_.is_array()) fail("an array");
        return value_.size();
    }

    // Numbers are checked after conversion to the float the renderer uses: 1e308 is not
    // "finite" there, and 1e-300 is not positive.
    float number(double limit = kFloatMax) const {
        if (!value_.is_number()) fail("a number");
        const double v = value_.get<double>();
        if (!(std::fabs(v) <= limit))
            fail(limit == kFloatMax ? "a number that fits a float (|x| <= 3.4e38)"
                                    : "a number within +-" + shortNumber(limit));
        return float(v);
    }
    float positive(double min = kFloatMin, double max = kFloatMax) const {
        if (!value_.is_number() || !(value_.get<double>() > 0.0)) fail("a positive number");
        const double v = value_.get<double>();
        if (!(v >= min && v <= max))
            fail("a positive number in [" + shortNumber(min) + ", " + shortNumber(max) + "]");
        return float(v);
    }
    float nonNegative(double max = kFloatMax) const {
        const float v = number(max);
        if (v < 0.0f) fail("a number >= 0");
        return v;
    }
    int positiveInt() const {
        if (!value_.is_number_integer() || value_.get<int64_t>() <= 0 ||
            value_.get<int64_t>() > (1 << 20))
            fail("a positive integer");
        return value_.get<int>();
    }
    int nonNegativeInt() const {
        if (!value_.is_number_integer() || value_.get<int64_t>() < 0 ||
            value_.get<int64_t>() > (1 << 20))
            fail("an integer >= 0");
        return value_.get<int>();
    }
    std::string string() const {
        if (!value_.is_string()) fail("a string");
        return value_.get<std::string>();
    }
    template <int N>
    glm::vec<N, float> vec(double limit = kFloatMax) const {
        if (!value_.is_array() || value_.size() != N)
            fail("an array of " + std::to_string(N) + " numbers");
        glm::vec<N, float> v;
        for (int i = 0; i < N; ++i) v[i] = (*this)[size_t(i)].number(limit);
        return v;
    }
    // A position or a size in scene units.
    template <int N>
    glm::vec<N, float> coordinates() const {
        return vec<N>(kMaxCoordinate);
    }
    glm::vec3 color() const {
        const glm::vec3 c = vec<3>();
        if (c.x < 0 || c.y < 0 || c.z < 0) fail("a colour with no negative component");
        return c;
    }

  private:
    const json& value_;
    std::string path_;
    const std::string& file_;
};

void readTransformFields(const Node& n, RigidTransform& t) {
    if (n.has("translation")) t.translation = n["translation"].coordinates<3>();
    if (n.has("rotation") && n.has("axis_angle"))
        n.failValue("give either rotation (quaternion) or axis_angle, not both");
    if (n.has("rotation")) {
        const glm::vec4 q = n["rotation"].coordinates<4>();  // x, y, z, w as in glTF
        if (glm::length(q) < 1e-6f) n["rotation"].fail("a non-zero quaternion [x, y, z, w]");
        t.rotation = glm::normalize(glm::quat(q.w, q.x, q.y, q.z));
    }
    if (n.has("axis_angle")) {
        const glm::vec4 aa = n["axis_angle"].coordinates<4>();  // axis x, y, z, angle in degrees
        const glm::vec3 axis(aa);
        if (glm::length(axis) < 1e-6f)
            n["axis_angle"].fail("a non-zero axis and an angle in degrees");
        t.rotation = glm::angleAxis(glm::radians(aa.w), glm::normalize(axis));
    }
    if (n.has("scale")) t.scale = n["scale"].positive(1.0 / kMaxScale, kMaxScale);
}

RigidTransform readTransform(const Node& n) {
    n.requireObject({"translation", "rotation", "axis_angle", "scale"});
    RigidTransform t;
    readTransformFields(n, t);
    return t;
}

Animation readAnimation(const Node& n) {
    std::vector<AnimationKey> keys;
    const size_t count = n.arraySize();
    if (count == 0) n.fail("at least one key");
    std::set<float> times;
    for (size_t i = 0; i < count; ++i) {
        const Node k = n[i];
        k.requireObject({"time", "translation", "rotation", "axis_angle", "scale"});
        if (!k.has("time")) k.failValue("missing key \"time\" (seconds)");
        AnimationKey key;
        key.time = k["time"].number();
        if (!times.insert(key.time).second)
            k["time"].fail("a time no other key of this animation has");
        readTransformFields(k, key.transform);
        keys.push_back(key);
    }
    return Animation(std::move(keys));
}

void readSettings(const Node& s, RenderSettings& rs) {
    s.requireObject({"width", "height", "frames", "fps", "spp", "light_samples", "max_mirror_depth",
                     "seed", "ambient", "background"});
    if (s.has("width")) rs.width = s["width"].positiveInt();
    if (s.has("height")) rs.height = s["height"].positiveInt();
    if (s.has("frames")) rs.frameCount = s["frames"].positiveInt();
    if (s.has("fps")) rs.framesPerSecond = s["fps"].positive(kMinFps, kMaxFps);
    if (s.has("spp")) rs.samplesPerPixel = s["spp"].positiveInt();
    if (s.has("light_samples")) rs.lightSamples = s["light_samples"].positiveInt();
    if (s.has("max_mirror_depth")) rs.maxMirrorDepth = s["max_mirror_depth"].nonNegativeInt();
    if (s.has("seed")) {
        const Node seed = s["seed"];
        if (!seed.value().is_number_unsigned()) seed.fail("an integer >= 0");
        rs.seed = seed.value().get<uint64_t>();
    }
    if (s.has("ambient")) rs.ambient = s["ambient"].color();
    if (s.has("background")) rs.background = s["background"].color();
}

// The keys given override those of `m`.
Material readMaterial(const Node& n, Material m = {}) {
    n.requireObject({"color", "wood", "mirror", "specular", "roughness", "ior", "emission"});
    if (n.has("color")) m.baseColor = n["color"].color();
    if (n.has("wood")) {
        const Node w = n["wood"];
        w.requireObject(
            {"ring_frequency", "turbulence", "noise_scale", "grain", "colors", "axis", "center"});
        m.hasWood = true;
        WoodTexture& t = m.wood;
        if (w.has("ring_frequency")) t.ringFrequency = w["ring_frequency"].positive();
        if (w.has("turbulence")) t.turbulence = w["turbulence"].nonNegative();
        if (w.has("noise_scale")) t.noiseScale = w["noise_scale"].positive();
        if (w.has("grain")) t.grain = w["grain"].nonNegative();
        if (w.has("colors")) {
            const Node c = w["colors"];
            if (c.arraySize() != 2) c.fail("an array of two colours [light, dark]");
            t.lightColor = c[size_t(0)].color();
            t.darkColor = c[size_t(1)].color();
        }
        if (w.has("axis")) {
            t.axis = w["axis"].coordinates<3>();
            if (glm::length(t.axis) < 1e-6f) w["axis"].fail("a non-zero axis");
            t.axis = glm::normalize(t.axis);
        }
        if (w.has("center")) t.center = w["center"].coordinates<3>();
    }
    if (n.has("mirror")) {
        m.mirror = n["mirror"].nonNegative();
        if (m.mirror > 1.0f) n["mirror"].fail("a reflectivity in [0, 1]");
    }
    if (n.has("specular")) m.specularColor = n["specular"].color();
    if (n.has("roughness")) {
        m.roughness = n["roughness"].positive();
        if (m.roughness > 1.0f) n["roughness"].fail("a roughness in (0, 1]");
    }
    if (n.has("ior")) {
        m.ior = n["ior"].positive();
        if (m.ior < 1.0f) n["ior"].fail("an index of refraction >= 1");
    }
    if (n.has("emission")) m.emission = n["emission"].color();
    return m;
}

Shape readShape(const Node& o, const std::string& type, const std::filesystem::path& folder) {
    if (type == "sphere") {
        SphereShape s;
        if (o.has("radius")) s.radius = o["radius"].positive(kFloatMin, kMaxCoordinate);
        return s;
    }
    if (type == "quad") {
        QuadShape q;
        if (o.has("size")) {
            q.size = o["size"].coordinates<2>();
            if (q.size.x <= 0 || q.size.y <= 0) o["size"].fail("two positive sizes");
        }
        return q;
    }
    if (type == "box") {
        BoxShape b;
        if (o.has("size")) {
            b.size = o["size"].coordinates<3>();
            if (b.size.x <= 0 || b.size.y <= 0 || b.size.z <= 0)
                o["size"].fail("three positive sizes");
        }
        return b;
    }
    if (type == "mesh") {
        if (!o.has("file")) o.failValue("missing key \"file\" (a Wavefront .obj path) for a mesh");
        const std::filesystem::path file = folder / o["file"].string();
        try {
            MeshShape m = loadObj(file.string());
            m.path = file.string();
            return m;
        } catch (const SceneError& e) {
            throw SceneError(std::string(e.what()) + " (from " + o.path() + "/file)");
        }
    }
    o["type"].fail("one of \"sphere\", \"quad\", \"box\", \"mesh\", \"gltf\"");
}

void checkShapeKeys(const Node& o, const std::string& type) {
    const bool isSphere = type == "sphere", hasFile = type == "mesh" || type == "gltf";
    if (o.has("radius") && !isSphere) o["radius"].failValue("only a sphere has a radius");
    if (o.has("size") && (isSphere || hasFile)) o["size"].failValue("a " + type + " has no size");
    if (o.has("file") && !hasFile) o["file"].failValue("only a mesh or a gltf has a file");
}

// A glTF file placed as objects: each of its objects under this one's transform and animation
// (after the file's own), named "name/object", with this one's material when it gives one. The
// file's camera and lights are not used: the JSON scene has its own.
void addGltfObjects(const Node& o, const Object& placed, const std::filesystem::path& folder,
                    Scene& scene) {
    if (!o.has("file")) o.failValue("missing key \"file\" (a .gltf or .glb path) for a gltf");
    const std::filesystem::path file = folder / o["file"].string();
    GltfContent content;
    try {
        content = loadGltf(file.string());
    } catch (const SceneError& e) {
        throw SceneError(std::string(e.what()) + " (from " + o.path() + "/file)");
    }
    for (Object& g : content.objects) {
        g.name = placed.name + "/" + g.name;
        if (o.has("material")) g.material = placed.material;
        g.placement = placed.placement;
        g.animation = placed.animation;
        scene.objects.push_back(std::move(g));
    }
    scene.files.push_back(file.string());
    scene.files.insert(scene.files.end(), content.files.begin(), content.files.end());
}

}  // namespace

Material readMaterialJson(const nlohmann::json& j, Material base, const std::string& file,
                          const std::string& path) {
    return readMaterial(Node(j, path, file), std::move(base));
}

RenderSettings readSettingsJson(const nlohmann::json& j, RenderSettings base,
                                const std::string& file, const std::string& path) {
    readSettings(Node(j, path, file), base);
    return base;
}

MeshShape loadObj(const std::string& path) {
    std::error_code ec;
    // Not a FIFO, a device or a folder: a read must end.
    if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
        throw SceneError(path + ": expected a .obj file, found something else (a folder?)");
    std::ifstream in(path);
    if (!in) throw SceneError(path + ": cannot open the .obj file");
    return parseObj(in, path);
}

MeshShape parseObj(std::istream& in, const std::string& path) {
    MeshShape mesh;
    std::string line;
    int lineNo = 0;
    while (std::getline(in, line)) {
        ++lineNo;
        std::istringstream ls(line);
        std::string tag;
        ls >> tag;
        if (tag == "v") {
            glm::vec3 p;
            if (!(ls >> p.x >> p.y >> p.z))
                throw SceneError(path + ":" + std::to_string(lineNo) +
                                 ": expected three numbers after v");
            for (int c = 0; c < 3; ++c)
                if (!(std::fabs(p[c]) <= float(kMaxCoordinate)))
                    throw SceneError(path + ":" + std::to_string(lineNo) +
                                     ": expected coordinates within +-" +
                                     shortNumber(kMaxCoordinate) + ", found " + shortNumber(p[c]));
            mesh.positions.push_back(p);
        } else if (tag == "f") {
            std::vector<uint32_t> face;
            std::string vert;
            while (ls >> vert) {
                // "i", "i/t", "i//n" or "i/t/n"; negative indices count from the end.
                long idx = 0;
                try {
                    idx = std::stol(vert.substr(0, vert.find('/')));
                } catch (...) {
                    throw SceneError(path + ":" + std::to_string(lineNo) + ": bad face vertex \"" +
                                     vert + "\"");
                }
                const long n = long(mesh.positions.size());
                const long resolved = idx > 0 ? idx - 1 : n + idx;
                if (idx == 0 || resolved < 0 || resolved >= n)
                    throw SceneError(path + ":" + std::to_string(lineNo) + ": face index " + vert +
                                     " out of range (have " + std::to_string(n) + " vertices)");
                face.push_back(uint32_t(resolved));
            }
            if (face.size() < 3)
                throw SceneError(path + ":" + std::to_string(lineNo) +
                                 ": a face needs at least 3 vertices");
            for (size_t i = 1; i + 1 < face.size(); ++i)
                mesh.triangles.push_back({face[0], face[i], face[i + 1]});
        }
    }
    if (mesh.triangles.empty()) throw SceneError(path + ": expected at least one face, found none");
    return mesh;
}

namespace {
// Sets the value that "-D a.b.c=value" names in `root`. Objects on the way must exist (the
// last key may be new, so an optional setting can be given); arrays take an index below their
// size.
void applyOverride(json& root, const std::string& definition, const std::string& file) {
    const size_t eq = definition.find('=');
    const std::string where = "-D " + definition + ": ";
    if (eq == std::string::npos || eq == 0)
        throw SceneError(where + "expected key.path=value (e.g. settings.width=640)");
    const std::string keyPath = definition.substr(0, eq), text = definition.substr(eq + 1);
    json value = json::parse(text, nullptr, false);
    if (value.is_discarded()) value = text;  // not JSON: a plain string
    std::vector<std::string> keys;
    std::stringstream ss(keyPath);
    for (std::string key; std::getline(ss, key, '.');) keys.push_back(key);
    if (keys.empty() || keyPath.back() == '.' ||
        std::any_of(keys.begin(), keys.end(), [](const std::string& k) { return k.empty(); }))
        throw SceneError(where + "expected keys joined by dots, found \"" + keyPath + "\"");
    json* node = &root;
    std::string path;
    for (size_t k = 0; k < keys.size(); ++k) {
        const std::string& key = keys[k];
        const bool last = k + 1 == keys.size();
        if (node->is_array()) {
            size_t index = 0;
            const auto [end, err] = std::from_chars(key.data(), key.data() + key.size(), index);
            if (err != std::errc() || end != key.data() + key.size() || index >= node->size())
                throw SceneError(where + file + ": " + (path.empty() ? "/" : path) +
                                 " is an array of " + std::to_string(node->size()) +
                                 ", found index \"" + key + "\"");
            node = &(*node)[index];
        } else if (node->is_object()) {
            if (!last && !node->contains(key))
                throw SceneError(where + file + ": no key " + path + "/" + key + " in the scene");
            node = &(*node)[key];
        } else {
            throw SceneError(where + file + ": " + path + " is " + typeName(*node) +
                             ", not an object or array");
        }
        path += "/" + key;
    }
    *node = std::move(value);
}
}  // namespace

Scene parseScene(const std::string& text, const std::string& file,
                 const std::vector<std::string>& overrides) {
    json root;
    try {
        root = json::parse(text);
    } catch (const json::parse_error& e) {
        // Turn the byte offset into line:column.
        size_t line = 1, col = 1;
        for (size_t i = 0; i + 1 < e.byte && i < text.size(); ++i) {
            if (text[i] == '\n') {
                ++line;
                col = 1;
            } else {
                ++col;
            }
        }
        std::string what = e.what();
        const size_t p = what.find("syntax error");
        throw SceneError(file + ":" + std::to_string(line) + ":" + std::to_string(col) +
                         ": malformed JSON: " + (p == std::string::npos ? what : what.substr(p)));
    } catch (const json::exception& e) {  // e.g. a number too large for a double
        throw SceneError(file + ": malformed JSON: " + e.what());
    }
    for (const std::string& definition : overrides) applyOverride(root, definition, file);

    Scene scene;
    scene.path = file;
    const std::filesystem::path folder = std::filesystem::path(file).parent_path();
    const Node r(root, "", file);
    r.requireObject({"settings", "camera", "materials", "objects", "lights", "description"});

    if (r.has("settings")) readSettings(r["settings"], scene.settings);

    if (r.has("camera")) {
        const Node c = r["camera"];
        c.requireObject({"position", "look_at", "up", "fov", "animation"});
        Camera& cam = scene.camera;
        if (c.has("position")) cam.position = c["position"].coordinates<3>();
        if (c.has("look_at")) cam.lookAt = c["look_at"].coordinates<3>();
        if (c.has("up")) cam.up = c["up"].coordinates<3>();
        if (c.has("fov")) {
            cam.verticalFovDegrees = c["fov"].positive();
            if (cam.verticalFovDegrees >= 179.0f)
                c["fov"].fail("a vertical field of view below 179 degrees");
        }
        if (glm::length(cam.lookAt - cam.position) < 1e-6f) c.failValue("look_at equals position");
        if (glm::length(glm::cross(cam.lookAt - cam.position, cam.up)) < 1e-6f)
            c.failValue("up is parallel to the viewing direction");
        if (c.has("animation")) cam.animation = readAnimation(c["animation"]);
    }

    std::map<std::string, Material> materials;
    if (r.has("materials")) {
        const Node ms = r["materials"];
        if (!ms.value().is_object()) ms.fail("an object of named materials");
        for (auto it = ms.value().begin(); it != ms.value().end(); ++it)
            materials[it.key()] = readMaterial(ms[it.key()]);
    }

    if (r.has("objects")) {
        const Node objs = r["objects"];
        std::set<std::string> names;
        for (size_t i = 0, n = objs.arraySize(); i < n; ++i) {
            const Node o = objs[i];
            o.requireObject(
                {"name", "type", "radius", "size", "file", "material", "transform", "animation"});
            if (!o.has("type")) o.failValue("missing key \"type\"");
            const std::string type = o["type"].string();
            checkShapeKeys(o, type);
            Object obj;
            obj.name = o.has("name") ? o["name"].string() : type + std::to_string(i);
            if (!names.insert(obj.name).second) o["name"].fail("a name no other object has");
            if (type != "gltf") obj.shape = readShape(o, type, folder);
            if (o.has("material")) {
                const Node m = o["material"];
                if (m.value().is_string()) {
                    const auto found = materials.find(m.string());
                    if (found == materials.end()) m.fail("the name of a material in /materials");
                    obj.material = found->second;
                } else {
                    obj.material = readMaterial(m);
                }
            }
            if (o.has("transform")) obj.placement = readTransform(o["transform"]).matrix();
            if (o.has("animation")) obj.animation = readAnimation(o["animation"]);
            if (type == "gltf") {
                addGltfObjects(o, obj, folder, scene);
                continue;
            }
            scene.objects.push_back(std::move(obj));
        }
    }

    if (r.has("lights")) {
        const Node ls = r["lights"];
        for (size_t i = 0, n = ls.arraySize(); i < n; ++i) {
            const Node l = ls[i];
            l.requireObject({"name", "center", "radius", "color", "intensity", "animation"});
            SphereLight light;
            light.name = l.has("name") ? l["name"].string() : "light" + std::to_string(i);
            if (l.has("center")) light.center = l["center"].coordinates<3>();
            if (l.has("radius")) light.radius = l["radius"].positive(kFloatMin, kMaxCoordinate);
            if (l.has("color")) light.color = l["color"].color();
            if (l.has("intensity")) light.intensity = l["intensity"].nonNegative();
            if (l.has("animation")) light.animation = readAnimation(l["animation"]);
            scene.lights.push_back(std::move(light));
        }
    }
    return scene;
}

Scene loadScene(const std::string& path, const std::vector<std::string>& overrides) {
    if (isGltfPath(path)) {
        if (!overrides.empty())
            throw SceneError("-D " + overrides.front() + ": " + path +
                             ": -D applies to JSON scenes (a glTF scene's settings are in its "
                             "extras.mcnr)");
        return loadGltfScene(path);
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) throw SceneError(path + ": cannot open the scene file");
    std::stringstream ss;
    ss << in.rdbuf();
    return parseScene(ss.str(), path, overrides);
}

}  // namespace mcnr
