// Small scenes for tests, built from JSON text so they go through the real loader.
#pragma once

#include <string>
#include <vector>

#include "denoise/isa.h"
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

// The kernel builds this processor runs (denoise/isa.h): tests of a vectorised kernel compare
// each with the plain reference, forcing one at a time with an IsaForced.
inline std::vector<Isa> processorIsas() {
    std::vector<Isa> out;
    for (const Isa isa : {Isa::Plain, Isa::Avx2, Isa::Avx512})
        if (processorRuns(isa)) out.push_back(isa);
    return out;
}
inline const char* isaName(Isa isa) {
    return isa == Isa::Avx512 ? "avx512" : isa == Isa::Avx2 ? "avx2" : "plain";
}
struct IsaForced {
    explicit IsaForced(Isa isa) { forceIsa(isa); }
    ~IsaForced() { forceIsa(std::nullopt); }
    IsaForced(const IsaForced&) = delete;
    IsaForced& operator=(const IsaForced&) = delete;
};

}  // namespace mcnr::test
