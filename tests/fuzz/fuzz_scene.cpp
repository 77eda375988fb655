// The scene parser on arbitrary bytes: a scene or one SceneError, nothing else.
#include <cstddef>
#include <cstdint>
#include <string>

#include "renderer/scene_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    try {
        // A relative mesh path resolves against a folder that does not exist.
        mcnr::parseScene(std::string(reinterpret_cast<const char*>(data), size),
                         "/nonexistent-mcnr-fuzz/scene.json");
    } catch (const mcnr::SceneError&) {
    }
    return 0;
}
