// Loading scenes from JSON. Every problem is reported as one SceneError line naming the file,
// the JSON path (and line:column where the parser knows it) and what was expected.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <stdexcept>
#include <string>

#include "renderer/scene.h"

namespace mcnr {

class SceneError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// A JSON scene, or a glTF one (.gltf, .glb: gltf_scene.h).
Scene loadScene(const std::string& path);
Scene parseScene(const std::string& text, const std::string& pathForMessages);

// A material in the JSON schema (scenes/README.md) whose keys override `base`; `path` is where
// it is, for messages (glTF material extras use it).
Material readMaterialJson(const nlohmann::json& j, Material base, const std::string& file,
                          const std::string& path);

// Settings in the JSON schema whose keys override `base` (a glTF scene's extras use it).
RenderSettings readSettingsJson(const nlohmann::json& j, RenderSettings base,
                                const std::string& file, const std::string& path);

// Reads a Wavefront .obj (v and f records; polygons are fanned into triangles).
MeshShape loadObj(const std::string& path);

}  // namespace mcnr
