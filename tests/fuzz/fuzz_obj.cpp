// The Wavefront OBJ reader on arbitrary bytes: a mesh whose indices are all in range, or one
// SceneError.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "renderer/scene_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    try {
        const mcnr::MeshShape mesh = mcnr::parseObj(in, "fuzz.obj");
        for (const auto& t : mesh.triangles)
            for (int k = 0; k < 3; ++k)
                if (t[k] >= mesh.positions.size()) std::abort();
    } catch (const mcnr::SceneError&) {
    }
    return 0;
}
