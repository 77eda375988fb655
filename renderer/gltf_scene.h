// Loading glTF 2.0 files (.gltf, .glb) through tinygltf into the scene model: triangle meshes
// on the node hierarchy of the file's scene (one object per mesh-bearing node and material, a
// mesh shared by nodes instanced, not copied), node animation, the first perspective camera,
// pbrMetallicRoughness materials and KHR_lights_punctual lights (docs/gltf.md). Problems are
// SceneErrors naming the file and what is wrong; what is approximated or ignored is said once on
// stderr as a warning.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "renderer/scene.h"

namespace mcnr {

// Whether a path names a glTF file (.gltf or .glb, in any case).
bool isGltfPath(const std::string& path);

// What a glTF file holds, in the scene model.
struct GltfContent {
    std::vector<Object> objects;
    std::vector<SphereLight> lights;  // KHR_lights_punctual; radius from extras or defaulted
    std::optional<Camera> camera;     // the first perspective camera of the scene
    bool animated = false;
    float animationEnd = 0.0f;       // seconds: the last key of any animation
    std::vector<std::string> files;  // the buffers and images it read
    // The scene's extras.mcnr.settings (render settings in the JSON schema) as JSON text, and
    // where it is; empty when there are none.
    std::string settingsJson, settingsPath;
};

GltfContent loadGltf(const std::string& path);

// A whole scene from a glTF file: its content, a camera framing the bounds when the file has
// none, default lights when it has none, and the frame count from the animations' range; the
// scene's extras.mcnr.settings override the settings.
Scene loadGltfScene(const std::string& path);

// The world bounds of objects at a time (min, max); empty objects give a unit box.
std::pair<glm::vec3, glm::vec3> sceneBounds(const std::vector<Object>& objects, float time);

}  // namespace mcnr
