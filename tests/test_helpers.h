// Small scenes for tests, built from JSON text so they go through the real loader.
#pragma once

#include <string>

#include "renderer/scene_json.h"

namespace mcnr::test {

inline Scene sceneFromJson(const std::string& text) {
    return parseScene(text, "test.json");
}

inline std::string sourcePath(const std::string& relative) {
    return std::string(MCNR_SOURCE_DIR) + "/" + relative;
}

// paper-wood at a small size, for tests that need the real scene but not its full cost.
inline Scene smallPaperScene(const char* name, int width, int height) {
    Scene s = loadScene(sourcePath(std::string("scenes/") + name));
    s.settings.width = width;
    s.settings.height = height;
    return s;
}

}  // namespace mcnr::test
