// Loading scenes from JSON. Every problem is reported as one SceneError line naming the file,
// the JSON path (and line:column where the parser knows it) and what was expected.
#pragma once

#include <istream>
#include <nlohmann/json_fwd.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "renderer/scene.h"

namespace mcnr {

class SceneError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// A JSON scene, or a glTF one (.gltf, .glb: gltf_scene.h). `overrides` are "key.path=value"
// (like Mitsuba's -D): each sets the JSON value at that path (object keys and array indices
// joined by dots, e.g. settings.width=640 or objects.0.radius=2) before the scene is read, so
// the scene's own checks apply to it. The value is JSON (a number, true, [1, 2, 3]) or else a
// plain string. A path whose parent is not in the scene, or -D on a glTF scene, is a
// SceneError.
Scene loadScene(const std::string& path, const std::vector<std::string>& overrides = {});
Scene parseScene(const std::string& text, const std::string& pathForMessages,
                 const std::vector<std::string>& overrides = {});

// A material in the JSON schema (scenes/README.md) whose keys override `base`; `path` is where
// it is, for messages (glTF material extras use it).
Material readMaterialJson(const nlohmann::json& j, Material base, const std::string& file,
                          const std::string& path);

// Settings in the JSON schema whose keys override `base` (a glTF scene's extras use it).
RenderSettings readSettingsJson(const nlohmann::json& j, RenderSettings base,
                                const std::string& file, const std::string& path);

// Reads a Wavefront .obj (v and f records; polygons are fanned into triangles).
MeshShape loadObj(const std::string& path);
// The same from a stream; `path` is for messages.
MeshShape parseObj(std::istream& in, const std::string& path);

}  // namespace mcnr
