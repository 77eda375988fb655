#include "gltf_scene.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "renderer/scene_json.h"
#include "renderer/texture.h"

namespace mcnr {
namespace {

namespace fs = std::filesystem;

// tinygltf's messages are several lines; ours are one.
std::string oneLine(std::string text) {
    for (char& c : text)
        if (c == '\n' || c == '\r') c = ' ';
    while (!text.empty() && text.back() == ' ') text.pop_back();
    std::string out;
    for (char c : text)
        if (!(c == ' ' && !out.empty() && out.back() == ' ')) out += c;
    return out;
}

// Images are not decoded when the file loads: textures are read through OpenImageIO.
bool keepImageUndecoded(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                        const unsigned char*, int, void*) {
    return true;
}

// The loader's state: the file, its parsed model, and what it has said so far.
class GltfReader {
  public:
    explicit GltfReader(const std::string& path) : path_(path) {}

    GltfContent read();

  private:
    [[noreturn]] void fail(const std::string& what) const { throw SceneError(path_ + ": " + what); }
    void warn(const std::string& what) {
        if (warned_.insert(what).second)
            std::fprintf(stderr, "mcnr: warning: %s: %s\n", path_.c_str(), what.c_str());
    }

    void parse();
    void readAnimations();
    void visit(int node, std::vector<NodeTransform>& chain, std::vector<int>& path);
    void addMeshObjects(int nodeIndex, const std::vector<NodeTransform>& chain);
    void addLight(int nodeIndex, const tinygltf::Node& node,
                  const std::vector<NodeTransform>& chain);
    NodeTransform nodeTransform(int node) const;
    Material material(int index);
    std::shared_ptr<const ImageTexture> texture(const tinygltf::TextureInfo& info, int material);

    // Accessor data as floats, `components` per element (normalised integers are mapped to
    // [0, 1] or [-1, 1] as glTF says).
    std::vector<float> floats(int accessor, int components, const std::string& what) const;
    std::vector<uint32_t> indices(int accessor, const std::string& what) const;
    const unsigned char* elementData(const tinygltf::Accessor& a, size_t& stride,
                                     const std::string& what) const;

    std::string path_;
    tinygltf::Model model_;
    GltfContent content_;
    std::set<std::string> warned_;
    std::map<int, NodeTransform> animatedNodes_;  // node -> its transform with key tracks
    std::map<std::pair<int, int>, std::shared_ptr<const TriangleMesh>> meshes_;  // (mesh, mat)
    std::map<int, Material> materials_;
    std::set<std::string> objectNames_;
    struct PendingLight {  // lights are sized once the scene's bounds are known
        SphereLight light;
        bool directional;
        bool radiusGiven;
        float intensity;  // the file's: candela, or lux for a directional light
    };
    std::vector<PendingLight> pendingLights_;
};

void GltfReader::parse() {
    std::error_code ec;
    if (!fs::is_regular_file(path_, ec)) fail("cannot open the glTF file");
    tinygltf::TinyGLTF loader;
    loader.SetStoreOriginalJSONForExtrasAndExtensions(true);
    loader.SetImageLoader(keepImageUndecoded, nullptr);
    std::string err, warn;
    std::string ext = fs::path(path_).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    const bool ok = ext == ".glb" ? loader.LoadBinaryFromFile(&model_, &err, &warn, path_)
                                  : loader.LoadASCIIFromFile(&model_, &err, &warn, path_);
    if (!ok) fail("cannot load the glTF file: " + oneLine(err.empty() ? warn : err));
    // tinygltf only warns about missing images; a texture that cannot be read is an error
    // where a material uses it (texture()).
    const fs::path folder = fs::path(path_).parent_path();
    for (const tinygltf::Buffer& b : model_.buffers)
        if (!b.uri.empty() && b.uri.rfind("data:", 0) != 0)
            content_.files.push_back((folder / b.uri).string());
}

NodeTransform GltfReader::nodeTransform(int index) const {
    const tinygltf::Node& n = model_.nodes[size_t(index)];
    NodeTransform t;
    if (n.matrix.size() == 16) {
        glm::mat4 m;
        for (int i = 0; i < 16; ++i) glm::value_ptr(m)[i] = float(n.matrix[size_t(i)]);
        t.matrix = m;
    }
    if (n.translation.size() == 3)
        t.translation = {float(n.translation[0]), float(n.translation[1]), float(n.translation[2])};
    if (n.rotation.size() == 4)
        t.rotation = glm::normalize(glm::quat(float(n.rotation[3]), float(n.rotation[0]),
                                              float(n.rotation[1]), float(n.rotation[2])));
    if (n.scale.size() == 3) t.scale = {float(n.scale[0]), float(n.scale[1]), float(n.scale[2])};
    const auto animated = animatedNodes_.find(index);
    if (animated != animatedNodes_.end()) {
        t.translationKeys = animated->second.translationKeys;
        t.rotationKeys = animated->second.rotationKeys;
        t.scaleKeys = animated->second.scaleKeys;
        if (t.matrix && t.isAnimated()) t.matrix.reset();  // glTF forbids it; the keys win
    }
    return t;
}

const unsigned char* GltfReader::elementData(const tinygltf::Accessor& a, size_t& stride,
                                             const std::string& what) const {
    if (a.sparse.isSparse) fail(what + ": sparse accessors are not supported");
    if (a.bufferView < 0 || size_t(a.bufferView) >= model_.bufferViews.size())
        fail(what + ": the accessor has no buffer view");
    const tinygltf::BufferView& v = model_.bufferViews[size_t(a.bufferView)];
    if (v.buffer < 0 || size_t(v.buffer) >= model_.buffers.size())
        fail(what + ": buffer view " + std::to_string(a.bufferView) + " names no buffer");
    const tinygltf::Buffer& b = model_.buffers[size_t(v.buffer)];
    const int componentSize = tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType));
    const int components = tinygltf::GetNumComponentsInType(uint32_t(a.type));
    if (componentSize <= 0 || components <= 0) fail(what + ": unknown accessor type");
    const size_t element = size_t(componentSize) * size_t(components);
    stride = v.byteStride ? v.byteStride : element;
    const size_t start = v.byteOffset + a.byteOffset;
    const size_t end = a.count ? start + stride * (a.count - 1) + element : start;
    if (end > v.byteOffset + v.byteLength || end > b.data.size())
        fail(what + ": accessor reads bytes " + std::to_string(start) + "-" + std::to_string(end) +
             " of buffer " + std::to_string(v.buffer) + ", which has " +
             std::to_string(b.data.size()) + " (truncated?)");
    return b.data.data() + start;
}

std::vector<float> GltfReader::floats(int index, int components, const std::string& what) const {
    if (index < 0 || size_t(index) >= model_.accessors.size())
        fail(what + ": accessor " + std::to_string(index) + " does not exist");
    const tinygltf::Accessor& a = model_.accessors[size_t(index)];
    const int have = tinygltf::GetNumComponentsInType(uint32_t(a.type));
    if (have != components)
        fail(what + ": expected " + std::to_string(components) + " components per element, found " +
             std::to_string(have));
    size_t stride = 0;
    const unsigned char* data = elementData(a, stride, what);
    std::vector<float> out(a.count * size_t(components));
    const int size = tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType));
    for (size_t i = 0; i < a.count; ++i)
        for (int c = 0; c < components; ++c) {
            const unsigned char* p = data + i * stride + size_t(c * size);
            float v = 0.0f;
            switch (a.componentType) {
                case TINYGLTF_COMPONENT_TYPE_FLOAT:
                    std::memcpy(&v, p, 4);
                    break;
                case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
                    v = float(*p) / (a.normalized ? 255.0f : 1.0f);
                    break;
                case TINYGLTF_COMPONENT_TYPE_BYTE:
                    v = a.normalized ? std::max(float(int8_t(*p)) / 127.0f, -1.0f)
                                     : float(int8_t(*p));
                    break;
                case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
                    uint16_t u;
                    std::memcpy(&u, p, 2);
                    v = float(u) / (a.normalized ? 65535.0f : 1.0f);
                    break;
                }
                case TINYGLTF_COMPONENT_TYPE_SHORT: {
                    int16_t s;
                    std::memcpy(&s, p, 2);
                    v = a.normalized ? std::max(float(s) / 32767.0f, -1.0f) : float(s);
                    break;
                }
                default:
                    fail(what + ": expected float or normalised integer components");
            }
            if (!std::isfinite(v)) fail(what + ": element " + std::to_string(i) + " is not finite");
            out[i * size_t(components) + size_t(c)] = v;
        }
    return out;
}

std::vector<uint32_t> GltfReader::indices(int index, const std::string& what) const {
    if (index < 0 || size_t(index) >= model_.accessors.size())
        fail(what + ": accessor " + std::to_string(index) + " does not exist");
    const tinygltf::Accessor& a = model_.accessors[size_t(index)];
    if (a.type != TINYGLTF_TYPE_SCALAR) fail(what + ": expected scalar indices");
    size_t stride = 0;
    const unsigned char* data = elementData(a, stride, what);
    std::vector<uint32_t> out(a.count);
    for (size_t i = 0; i < a.count; ++i) {
        const unsigned char* p = data + i * stride;
        switch (a.componentType) {
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
                out[i] = *p;
                break;
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
                uint16_t u;
                std::memcpy(&u, p, 2);
                out[i] = u;
                break;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
                std::memcpy(&out[i], p, 4);
                break;
            default:
                fail(what + ": expected unsigned byte, short or int indices");
        }
    }
    return out;
}

void GltfReader::readAnimations() {
    std::set<std::pair<int, std::string>> targeted;
    for (size_t ai = 0; ai < model_.animations.size(); ++ai) {
        const tinygltf::Animation& anim = model_.animations[ai];
        for (size_t ci = 0; ci < anim.channels.size(); ++ci) {
            const tinygltf::AnimationChannel& ch = anim.channels[ci];
            const std::string where =
                "animation " + std::to_string(ai) + " channel " + std::to_string(ci);
            if (ch.target_node < 0 || size_t(ch.target_node) >= model_.nodes.size())
                fail(where + ": target node " + std::to_string(ch.target_node) + " does not exist");
            if (ch.sampler < 0 || size_t(ch.sampler) >= anim.samplers.size())
                fail(where + ": sampler " + std::to_string(ch.sampler) + " does not exist");
            const tinygltf::AnimationSampler& sampler = anim.samplers[size_t(ch.sampler)];
            KeyTrack track;
            track.times = floats(sampler.input, 1, where + " input");
            if (track.times.empty()) fail(where + ": the sampler has no keys");
            for (size_t k = 1; k < track.times.size(); ++k)
                if (!(track.times[k] > track.times[k - 1]))
                    fail(where + ": key times must increase, found " +
                         std::to_string(track.times[k - 1]) + " then " +
                         std::to_string(track.times[k]));
            content_.animated = true;
            content_.animationEnd = std::max(content_.animationEnd, track.times.back());
            if (ch.target_path == "weights") continue;  // morph weights: the object deforms
            const bool rotation = ch.target_path == "rotation";
            if (!rotation && ch.target_path != "translation" && ch.target_path != "scale") {
                warn(where + ": path \"" + ch.target_path + "\" ignored");
                continue;
            }
            if (sampler.interpolation == "STEP")
                track.interpolation = Interpolation::Step;
            else if (sampler.interpolation == "CUBICSPLINE")
                track.interpolation = Interpolation::CubicSpline;
            else if (sampler.interpolation != "LINEAR" && !sampler.interpolation.empty())
                fail(where + ": unknown interpolation \"" + sampler.interpolation + "\"");
            const int components = rotation ? 4 : 3;
            const std::vector<float> v = floats(sampler.output, components, where + " output");
            const size_t perKey = track.interpolation == Interpolation::CubicSpline ? 3 : 1;
            if (v.size() != track.times.size() * perKey * size_t(components))
                fail(where + ": expected " + std::to_string(track.times.size() * perKey) +
                     " output values for " + std::to_string(track.times.size()) + " keys, found " +
                     std::to_string(v.size() / size_t(components)));
            for (size_t i = 0; i < v.size(); i += size_t(components))
                track.values.emplace_back(v[i], v[i + 1], v[i + 2], rotation ? v[i + 3] : 0.0f);
            if (!targeted.insert({ch.target_node, ch.target_path}).second)
                warn("node " + std::to_string(ch.target_node) + " " + ch.target_path +
                     " animated more than once: the last channel is used");
            NodeTransform& t = animatedNodes_[ch.target_node];
            (rotation                    ? t.rotationKeys
             : ch.target_path == "scale" ? t.scaleKeys
                                         : t.translationKeys) = track;
        }
    }
}

std::shared_ptr<const ImageTexture> GltfReader::texture(const tinygltf::TextureInfo& info,
                                                        int materialIndex) {
    const std::string where = "material " + std::to_string(materialIndex) + " baseColorTexture";
    if (info.index < 0 || size_t(info.index) >= model_.textures.size())
        fail(where + ": texture " + std::to_string(info.index) + " does not exist");
    const tinygltf::Texture& t = model_.textures[size_t(info.index)];
    if (t.source < 0 || size_t(t.source) >= model_.images.size())
        fail(where + ": texture " + std::to_string(info.index) + " has no image");
    const tinygltf::Image& image = model_.images[size_t(t.source)];
    if (image.uri.empty() || image.uri.rfind("data:", 0) == 0) {
        warn("image " + std::to_string(t.source) +
             " is embedded: only image files are read as textures; its material uses "
             "baseColorFactor alone");
        return nullptr;
    }
    const fs::path file = fs::path(path_).parent_path() / image.uri;
    std::error_code ec;
    if (!fs::is_regular_file(file, ec))
        fail("image " + std::to_string(t.source) + " \"" + image.uri + "\": file not found (" +
             file.string() + ")");
    std::string why;
    if (!imageReadable(file.string(), why))
        fail("image " + std::to_string(t.source) + " \"" + image.uri + "\": " + oneLine(why));
    content_.files.push_back(file.string());
    auto wrap = [](int mode) {
        if (mode == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE) return TextureWrap::Clamp;
        if (mode == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT) return TextureWrap::Mirror;
        return TextureWrap::Repeat;
    };
    TextureWrap s = TextureWrap::Repeat, tw = TextureWrap::Repeat;
    if (t.sampler >= 0 && size_t(t.sampler) < model_.samplers.size()) {
        s = wrap(model_.samplers[size_t(t.sampler)].wrapS);
        tw = wrap(model_.samplers[size_t(t.sampler)].wrapT);
    }
    if (info.texCoord != 0)
        warn(where + ": TEXCOORD_" + std::to_string(info.texCoord) +
             " requested; TEXCOORD_0 is used");
    return std::make_shared<ImageTexture>(file.string(), s, tw);
}

Material GltfReader::material(int index) {
    Material m;  // a primitive without a material gets the renderer's default grey
    if (index < 0) return m;
    if (size_t(index) >= model_.materials.size())
        fail("material " + std::to_string(index) + " does not exist");
    const auto cached = materials_.find(index);
    if (cached != materials_.end()) return cached->second;
    const tinygltf::Material& g = model_.materials[size_t(index)];
    const tinygltf::PbrMetallicRoughness& pbr = g.pbrMetallicRoughness;
    glm::vec3 base(1.0f);
    if (pbr.baseColorFactor.size() >= 3)
        base = {float(pbr.baseColorFactor[0]), float(pbr.baseColorFactor[1]),
                float(pbr.baseColorFactor[2])};
    const float metallic = std::clamp(float(pbr.metallicFactor), 0.0f, 1.0f);
    const float roughness = std::clamp(float(pbr.roughnessFactor), 0.0f, 1.0f);
    // The sharp part of a metal's reflection is the mirror; the rest of its light, and all of a
    // dielectric's, is diffuse with the base colour, with a spot of F0 = 0.04 (dielectric) up to
    // the base colour (metal).
    m.mirror = metallic * (1.0f - roughness) * (1.0f - roughness);
    m.baseColor = base * (1.0f - m.mirror);
    m.specularColor = glm::mix(glm::vec3(0.04f), base, metallic);
    m.roughness = std::max(roughness, 0.05f);  // GGX needs a little roughness
    if (g.emissiveFactor.size() == 3)
        m.emission = {float(g.emissiveFactor[0]), float(g.emissiveFactor[1]),
                      float(g.emissiveFactor[2])};
    if (pbr.baseColorTexture.index >= 0) m.baseColorTexture = texture(pbr.baseColorTexture, index);
    if (pbr.metallicRoughnessTexture.index >= 0 || g.normalTexture.index >= 0 ||
        g.occlusionTexture.index >= 0 || g.emissiveTexture.index >= 0)
        warn("material " + std::to_string(index) +
             ": only baseColorTexture is read (metallic-roughness, normal, occlusion and "
             "emissive textures ignored)");
    if (g.alphaMode == "BLEND" || g.alphaMode == "MASK")
        warn("material " + std::to_string(index) + ": alphaMode " + g.alphaMode +
             " ignored (opaque)");
    // extras.mcnr: a material in mcnr's JSON schema (e.g. {"wood": {...}}) over the above.
    if (!g.extras_json_string.empty()) {
        const nlohmann::json extras = nlohmann::json::parse(g.extras_json_string, nullptr, false);
        if (extras.is_object() && extras.contains("mcnr"))
            m = readMaterialJson(extras.at("mcnr"), m, path_,
                                 "/materials/" + std::to_string(index) + "/extras/mcnr");
    }
    materials_[index] = m;
    return m;
}

void GltfReader::addMeshObjects(int nodeIndex, const std::vector<NodeTransform>& chain) {
    const tinygltf::Node& node = model_.nodes[size_t(nodeIndex)];
    if (size_t(node.mesh) >= model_.meshes.size())
        fail("node " + std::to_string(nodeIndex) + ": mesh " + std::to_string(node.mesh) +
             " does not exist");
    const tinygltf::Mesh& mesh = model_.meshes[size_t(node.mesh)];
    const std::string nodeName =
        "node " + std::to_string(nodeIndex) + (node.name.empty() ? "" : " \"" + node.name + "\"");
    bool morphed = false;
    for (const tinygltf::Primitive& p : mesh.primitives) morphed |= !p.targets.empty();
    const bool skinned = node.skin >= 0;
    if (skinned)
        warn(nodeName +
             ": skin ignored, the mesh is loaded in its static pose and left to "
             "supersampling (not rigid)");
    if (morphed)
        warn(nodeName +
             ": morph targets at their default weights, not animated; left to "
             "supersampling (not rigid)");
    const std::vector<double>& weights = node.weights.empty() ? mesh.weights : node.weights;

    // One object per material its primitives use.
    std::map<int, std::vector<size_t>> byMaterial;
    for (size_t p = 0; p < mesh.primitives.size(); ++p)
        byMaterial[mesh.primitives[p].material].push_back(p);
    for (const auto& [materialIndex, primitives] : byMaterial) {
        std::shared_ptr<const TriangleMesh>& shared = meshes_[{node.mesh, materialIndex}];
        // A morphed mesh may have the node's own weights: not shared.
        std::shared_ptr<const TriangleMesh> triangles = morphed ? nullptr : shared;
        if (!triangles) {
            auto built = std::make_shared<TriangleMesh>();
            bool anyTexcoords = false;
            for (size_t p : primitives) {
                const tinygltf::Primitive& prim = mesh.primitives[p];
                const std::string where =
                    "mesh " + std::to_string(node.mesh) + " primitive " + std::to_string(p);
                if (prim.mode != TINYGLTF_MODE_TRIANGLES &&
                    prim.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
                    prim.mode != TINYGLTF_MODE_TRIANGLE_FAN && prim.mode != -1) {
                    warn(where + ": points and lines are not rendered");
                    continue;
                }
                const auto pos = prim.attributes.find("POSITION");
                if (pos == prim.attributes.end()) fail(where + ": no POSITION attribute");
                std::vector<float> xyz = floats(pos->second, 3, where + " POSITION");
                for (size_t t = 0; t < prim.targets.size() && t < weights.size(); ++t) {
                    const auto target = prim.targets[t].find("POSITION");
                    if (target == prim.targets[t].end() || weights[t] == 0.0) continue;
                    const std::vector<float> d =
                        floats(target->second, 3, where + " target " + std::to_string(t));
                    if (d.size() != xyz.size())
                        fail(where + ": target " + std::to_string(t) +
                             " has a different vertex count");
                    for (size_t i = 0; i < xyz.size(); ++i) xyz[i] += float(weights[t]) * d[i];
                }
                const size_t vertices = xyz.size() / 3;
                std::vector<uint32_t> idx;
                if (prim.indices >= 0) {
                    idx = indices(prim.indices, where + " indices");
                    for (uint32_t i : idx)
                        if (i >= vertices)
                            fail(where + ": index " + std::to_string(i) + " out of range (" +
                                 std::to_string(vertices) + " vertices)");
                } else {
                    for (uint32_t i = 0; i < vertices; ++i) idx.push_back(i);
                }
                const uint32_t base = uint32_t(built->positions.size());
                for (size_t i = 0; i < vertices; ++i)
                    built->positions.emplace_back(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
                const auto uv = prim.attributes.find("TEXCOORD_0");
                std::vector<float> st;
                if (uv != prim.attributes.end()) st = floats(uv->second, 2, where + " TEXCOORD_0");
                anyTexcoords |= !st.empty();
                built->texcoords.resize(built->positions.size() - vertices, glm::vec2(0.0f));
                for (size_t i = 0; i < vertices; ++i)
                    built->texcoords.push_back(st.size() == 2 * vertices
                                                   ? glm::vec2(st[2 * i], st[2 * i + 1])
                                                   : glm::vec2(0.0f));
                auto add = [&](uint32_t a, uint32_t b, uint32_t c) {
                    if (a != b && b != c && a != c)
                        built->triangles.emplace_back(base + a, base + b, base + c);
                };
                if (prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
                    for (size_t i = 2; i < idx.size(); ++i)
                        i % 2 ? add(idx[i - 1], idx[i - 2], idx[i])
                              : add(idx[i - 2], idx[i - 1], idx[i]);
                } else if (prim.mode == TINYGLTF_MODE_TRIANGLE_FAN) {
                    for (size_t i = 2; i < idx.size(); ++i) add(idx[0], idx[i - 1], idx[i]);
                } else {
                    if (idx.size() % 3)
                        fail(where + ": " + std::to_string(idx.size()) +
                             " indices, not a multiple of 3");
                    for (size_t i = 0; i + 2 < idx.size(); i += 3)
                        add(idx[i], idx[i + 1], idx[i + 2]);
                }
            }
            if (!anyTexcoords) built->texcoords.clear();
            if (built->triangles.empty()) continue;
            triangles = built;
            if (!morphed) shared = triangles;
        }
        Object o;
        o.name = node.name.empty() ? "node" + std::to_string(nodeIndex) : node.name;
        if (byMaterial.size() > 1)
            o.name +=
                "/" + (materialIndex >= 0 && !model_.materials[size_t(materialIndex)].name.empty()
                           ? model_.materials[size_t(materialIndex)].name
                           : "material" + std::to_string(materialIndex));
        if (!objectNames_.insert(o.name).second) {
            o.name += "#" + std::to_string(nodeIndex);
            objectNames_.insert(o.name);
        }
        o.shape = SharedMeshShape{triangles};
        o.material = material(materialIndex);
        o.nodes = std::make_shared<NodeChain>(NodeChain{chain});
        o.deforming = skinned || morphed;
        content_.objects.push_back(std::move(o));
    }
}

void GltfReader::addLight(int nodeIndex, const tinygltf::Node& node,
                          const std::vector<NodeTransform>& chain) {
    const auto ext = node.extensions.find("KHR_lights_punctual");
    if (ext == node.extensions.end() || !ext->second.Has("light")) return;
    const int index = ext->second.Get("light").GetNumberAsInt();
    if (index < 0 || size_t(index) >= model_.lights.size())
        fail("node " + std::to_string(nodeIndex) + ": KHR_lights_punctual light " +
             std::to_string(index) + " does not exist");
    const tinygltf::Light& l = model_.lights[size_t(index)];
    PendingLight p;
    p.light.name = l.name.empty() ? "light" + std::to_string(index) : l.name;
    if (l.color.size() == 3)
        p.light.color = {float(l.color[0]), float(l.color[1]), float(l.color[2])};
    p.intensity = float(std::max(0.0, l.intensity));
    p.directional = l.type == "directional";
    if (l.type == "spot")
        warn("light " + std::to_string(index) + ": spot cone ignored, lit as a point light");
    else if (!p.directional && l.type != "point")
        fail("light " + std::to_string(index) + ": unknown type \"" + l.type + "\"");
    p.radiusGiven = l.extras.Has("radius") && l.extras.Get("radius").IsNumber();
    if (p.radiusGiven) {
        p.light.radius = float(l.extras.Get("radius").GetNumberAsDouble());
        if (!(p.light.radius > 0.0f))
            fail("light " + std::to_string(index) + ": extras.radius: expected a positive number");
    }
    p.light.nodes = std::make_shared<NodeChain>(NodeChain{chain});
    pendingLights_.push_back(std::move(p));
}

void GltfReader::visit(int index, std::vector<NodeTransform>& chain, std::vector<int>& path) {
    if (index < 0 || size_t(index) >= model_.nodes.size())
        fail("node " + std::to_string(index) + " does not exist");
    if (std::find(path.begin(), path.end(), index) != path.end())
        fail("node " + std::to_string(index) + " is its own ancestor");
    const tinygltf::Node& node = model_.nodes[size_t(index)];
    chain.push_back(nodeTransform(index));
    path.push_back(index);
    if (node.mesh >= 0) addMeshObjects(index, chain);
    if (node.camera >= 0) {
        if (size_t(node.camera) >= model_.cameras.size())
            fail("node " + std::to_string(index) + ": camera " + std::to_string(node.camera) +
                 " does not exist");
        const tinygltf::Camera& c = model_.cameras[size_t(node.camera)];
        if (c.type != "perspective") {
            warn("camera " + std::to_string(node.camera) + " (" + c.type + ") ignored");
        } else if (!content_.camera) {
            Camera cam;
            cam.verticalFovDegrees = float(glm::degrees(c.perspective.yfov));
            if (!(cam.verticalFovDegrees > 0.0f && cam.verticalFovDegrees < 179.0f))
                fail("camera " + std::to_string(node.camera) +
                     ": expected a yfov in (0, 179) degrees");
            cam.nodes = std::make_shared<NodeChain>(NodeChain{chain});
            content_.camera = cam;
        } else {
            warn("camera " + std::to_string(node.camera) + " ignored: the first is used");
        }
    }
    addLight(index, node, chain);
    for (int child : node.children) visit(child, chain, path);
    chain.pop_back();
    path.pop_back();
}

GltfContent GltfReader::read() {
    parse();
    readAnimations();
    std::vector<int> roots;
    if (!model_.scenes.empty()) {
        const size_t s = model_.defaultScene >= 0 ? size_t(model_.defaultScene) : 0;
        if (s >= model_.scenes.size()) fail("scene " + std::to_string(s) + " does not exist");
        roots = model_.scenes[s].nodes;
        const std::string& extras = model_.scenes[s].extras_json_string;
        if (!extras.empty()) {
            const nlohmann::json j = nlohmann::json::parse(extras, nullptr, false);
            if (j.is_object() && j.contains("mcnr") && j["mcnr"].is_object() &&
                j["mcnr"].contains("settings")) {
                content_.settingsJson = j["mcnr"]["settings"].dump();
                content_.settingsPath = "/scenes/" + std::to_string(s) + "/extras/mcnr/settings";
            }
        }
    } else {  // no scene: every node that is no other's child
        std::set<int> children;
        for (const tinygltf::Node& n : model_.nodes)
            children.insert(n.children.begin(), n.children.end());
        for (int i = 0; i < int(model_.nodes.size()); ++i)
            if (!children.count(i)) roots.push_back(i);
    }
    std::vector<NodeTransform> chain;
    std::vector<int> path;
    for (int r : roots) visit(r, chain, path);
    if (content_.objects.empty()) fail("the scene has no triangle meshes");

    // Lights without a radius get a small fraction of the scene's size; a directional light
    // becomes a distant sphere (along its node's +z) giving its illuminance (lux).
    const auto [lo, hi] = sceneBounds(content_.objects, 0.0f);
    const float size = std::max(glm::length(hi - lo), 1e-3f);
    for (PendingLight& p : pendingLights_) {
        SphereLight& l = p.light;
        if (p.directional) {
            const float distance = 20.0f * size;
            l.center = {0.0f, 0.0f, distance};
            if (!p.radiusGiven) l.radius = 0.01f * distance;
            const float solidAngle = float(M_PI) * (l.radius / distance) * (l.radius / distance);
            l.intensity = p.intensity / solidAngle;
        } else {
            if (!p.radiusGiven) l.radius = 0.01f * size;
            // A sphere of radiance L has intensity L pi r^2 in every direction.
            l.intensity = p.intensity / (float(M_PI) * l.radius * l.radius);
        }
        content_.lights.push_back(std::move(l));
    }
    return std::move(content_);
}

}  // namespace

bool isGltfPath(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    return ext == ".gltf" || ext == ".glb";
}

GltfContent loadGltf(const std::string& path) {
    return GltfReader(path).read();
}

std::pair<glm::vec3, glm::vec3> sceneBounds(const std::vector<Object>& objects, float time) {
    glm::vec3 lo(std::numeric_limits<float>::infinity()), hi(-lo);
    for (const Object& o : objects) {
        const auto* shared = std::get_if<SharedMeshShape>(&o.shape);
        if (!shared) continue;
        const glm::mat4 m = o.modelAt(time);
        for (const glm::vec3& p : shared->mesh->positions) {
            const glm::vec3 w(m * glm::vec4(p, 1.0f));
            lo = glm::min(lo, w);
            hi = glm::max(hi, w);
        }
    }
    if (!(lo.x <= hi.x)) return {glm::vec3(-0.5f), glm::vec3(0.5f)};
    return {lo, hi};
}

Scene loadGltfScene(const std::string& path) {
    GltfContent content = loadGltf(path);
    Scene scene;
    scene.path = path;
    scene.files = std::move(content.files);
    RenderSettings& s = scene.settings;
    bool framesGiven = false;
    if (!content.settingsJson.empty()) {
        const nlohmann::json j = nlohmann::json::parse(content.settingsJson);
        s = readSettingsJson(j, s, path, content.settingsPath);
        framesGiven = j.is_object() && j.contains("frames");
    }
    // At the settings' fps: frame 0 at t = 0, the last at or after the last key.
    if (content.animated && !framesGiven)
        s.frameCount = int(std::ceil(content.animationEnd * s.framesPerSecond - 1e-3f)) + 1;
    // The bounds over the whole animation (sampled), so that the default camera keeps
    // everything in view.
    auto [lo, hi] = sceneBounds(content.objects, 0.0f);
    for (int k = 1; content.animated && k <= 16; ++k) {
        const auto [l, h] = sceneBounds(content.objects, content.animationEnd * float(k) / 16.0f);
        lo = glm::min(lo, l);
        hi = glm::max(hi, h);
    }
    const glm::vec3 centre = 0.5f * (lo + hi);
    const float radius = std::max(0.5f * glm::length(hi - lo), 1e-3f);
    if (content.camera) {
        scene.camera = *content.camera;
    } else {
        // Looking at the bounds' centre from the front (+z, glTF's viewing convention) and a
        // little above, far enough that the bounding sphere fits the vertical field of view.
        Camera& c = scene.camera;
        c.lookAt = centre;
        const float distance = 1.1f * radius / std::sin(glm::radians(0.5f * c.verticalFovDegrees));
        c.position = centre + distance * glm::normalize(glm::vec3(0.0f, 0.35f, 1.0f));
        c.up = {0.0f, 1.0f, 0.0f};
    }
    scene.objects = std::move(content.objects);
    scene.lights = std::move(content.lights);
    if (scene.lights.empty()) {
        // A key and a fill light, so the scene renders lit: irradiance about 0.75 pi and
        // 0.25 pi at the centre (shadow fields 0.75 and 0.25 facing them).
        struct Default {
            const char* name;
            glm::vec3 direction;
            float irradiance;
        };
        for (const Default& d : {Default{"default-key", {0.6f, 1.0f, 0.8f}, 0.75f},
                                 Default{"default-fill", {-0.9f, 0.4f, 0.6f}, 0.25f}}) {
            SphereLight l;
            l.name = d.name;
            const float distance = 3.0f * radius;
            l.center = centre + distance * glm::normalize(d.direction);
            l.radius = 0.1f * radius;
            // E = I / d^2 and I = L pi r^2.
            l.intensity = d.irradiance * float(M_PI) * distance * distance /
                          (float(M_PI) * l.radius * l.radius);
            scene.lights.push_back(l);
        }
    }
    return scene;
}

}  // namespace mcnr
