// The scene model: render settings, camera, objects with materials, spherical lights, and
// their animation. Loaded from JSON (scene_json.h); schema in scenes/README.md.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "renderer/animation.h"
#include "renderer/node_animation.h"

namespace mcnr {

// Adaptive sampling for references: each pixel takes camera samples until the standard error
// of its beauty's mean (luminance) is below relError of the mean, within [minSpp, maxSpp].
struct AdaptiveSampling {
    float relError = 0.01f;
    int minSpp = 16;
    int maxSpp = 4096;
};

struct RenderSettings {
    int width = 320;
    int height = 243;
    int frameCount = 30;
    float framesPerSecond = 30.0f;
    int samplesPerPixel = 1;  // camera samples, jittered inside the pixel
    int lightSamples = 2;     // shadow rays per light per camera sample
    int maxMirrorDepth = 3;   // mirror bounces traced
    uint64_t seed = 0;
    glm::vec3 ambient{0.0f};                   // Ia
    glm::vec3 background{0.0f};                // radiance of rays that leave the scene
    std::optional<AdaptiveSampling> adaptive;  // set: samplesPerPixel is ignored
};

struct Camera {
    glm::vec3 position{0.0f, 0.0f, 5.0f};
    glm::vec3 lookAt{0.0f};
    glm::vec3 up{0.0f, 1.0f, 0.0f};
    float verticalFovDegrees = 45.0f;
    Animation animation;  // applied on top of the look-at frame
    // Set (glTF): the camera's node chain replaces the look-at frame (looking down its -z,
    // +y up, scale removed).
    std::shared_ptr<const NodeChain> nodes;

    glm::mat4 cameraToWorld(float time) const;
};

// Procedural wood, evaluated in object space: rings around `axis` through the origin,
// perturbed by Perlin turbulence, with fine grain along the axis.
struct WoodTexture {
    float ringFrequency = 8.0f;  // rings per unit radius
    float turbulence = 0.1f;     // ring displacement, in units of radius
    float noiseScale = 2.0f;     // spatial frequency of the turbulence
    float grain = 0.15f;         // strength of the fine grain
    glm::vec3 lightColor{0.85f, 0.62f, 0.38f};
    glm::vec3 darkColor{0.45f, 0.26f, 0.12f};
    glm::vec3 axis{0.0f, 0.0f, 1.0f};
    glm::vec3 center{0.0f};  // a point on the ring axis (object space)
};

class ImageTexture;  // renderer/texture.h

struct Material {
    glm::vec3 baseColor{0.8f};
    // Set: the albedo is baseColor times the texture at the hit's UV (not with wood).
    std::shared_ptr<const ImageTexture> baseColorTexture;
    bool hasWood = false;
    WoodTexture wood;
    float mirror = 0.0f;  // reflectivity of the true specular (mirror) term
    glm::vec3 specularColor{0.0f};
    float roughness = 0.3f;  // GGX alpha = roughness^2
    float ior = 1.5f;        // Fresnel index of refraction
    glm::vec3 emission{0.0f};
};

struct SphereShape {
    float radius = 1.0f;
};
// A unit quad in the xz plane facing +y, size.x by size.y, centred at the origin.
struct QuadShape {
    glm::vec2 size{1.0f};
};
struct BoxShape {
    glm::vec3 size{1.0f};
};
struct MeshShape {
    std::string path;  // Wavefront .obj, resolved against the scene file's folder
    std::vector<glm::vec3> positions;
    std::vector<glm::uvec3> triangles;
};
// Triangles in model space shared by every object that instances them (glTF meshes): one
// Embree geometry however many objects use it.
struct TriangleMesh {
    std::vector<glm::vec3> positions;
    std::vector<glm::uvec3> triangles;
    std::vector<glm::vec2> texcoords;  // per vertex, or empty
};
struct SharedMeshShape {
    std::shared_ptr<const TriangleMesh> mesh;
};
using Shape = std::variant<SphereShape, QuadShape, BoxShape, MeshShape, SharedMeshShape>;

struct Object {
    std::string name;
    Shape shape;
    Material material;
    glm::mat4 placement{1.0f};  // static transform, applied before the animation
    Animation animation;
    std::shared_ptr<const NodeChain> nodes;  // glTF: applied first, as the file animates it
    bool deforming = false;  // skinned or morphed: its pixels are not rbm-predictable

    glm::mat4 modelAt(float time) const {
        const glm::mat4 m = animation.matrixAt(time) * placement;
        return nodes ? m * nodes->matrixAt(time) : m;
    }
};

struct SphereLight {
    std::string name;
    glm::vec3 center{0.0f};  // in the light's local frame
    float radius = 0.1f;
    glm::vec3 color{1.0f};
    float intensity = 1.0f;  // emitted radiance = color * intensity
    Animation animation;
    std::shared_ptr<const NodeChain> nodes;  // glTF: applied first, as the file animates it

    glm::vec3 radiance() const { return color * intensity; }
    glm::mat4 matrixAt(float time) const {
        const glm::mat4 m = animation.matrixAt(time);
        return nodes ? m * nodes->matrixAt(time) : m;
    }
};

struct Scene {
    std::string path;                // the file it came from, for messages
    std::vector<std::string> files;  // the other files it read (glTF buffers and images)
    RenderSettings settings;
    Camera camera;
    std::vector<Object> objects;  // object id = index + 1 (0 is the background)
    std::vector<SphereLight> lights;

    float timeOfFrame(int frame) const { return float(frame) / settings.framesPerSecond; }
};

// A light's centre and radius in world space at a time.
struct WorldSphereLight {
    glm::vec3 center;
    float radius;
    glm::vec3 radiance;
};
WorldSphereLight placeLight(const SphereLight& light, float time);

}  // namespace mcnr
