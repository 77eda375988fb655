// The options every rendering subcommand shares: the scene, the frame range and the
// overrides of the scene's sampling settings.
#pragma once

#include <tbb/global_control.h>

#include <CLI/CLI.hpp>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "renderer/scene.h"

namespace mcnr {

// Bad input on the command line or in a file: one line, exit status 2.
class InputError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

struct FrameRange {
    int first = 0, last = -1;  // inclusive
    int count() const { return last - first + 1; }
};

struct RenderOptions {
    std::string scenePath;  // empty: the default scene (paper-wood)
    std::string frames;     // "A-B" or "A"; empty: all
    std::optional<int> spp, lightSamples;
    std::optional<uint64_t> seed;
    int threads = 0;  // 0: all cores
    bool quiet = false;

    void addTo(CLI::App& app);
};

// A limit on the worker threads for as long as it lives; none for threads <= 0.
std::unique_ptr<tbb::global_control> limitThreads(int threads);

// scenes/paper-wood.json, found next to the working directory or the source tree.
std::string defaultScenePath();

// Loads the scene, applies the overrides and checks the frame range; throws InputError or
// SceneError before anything is written.
Scene loadSceneWithOverrides(const RenderOptions& options, FrameRange& range);

// Names what a render of `frame` depends on: the scene file and its meshes (their bytes), the
// settings after overrides (adaptive sampling included) and the renderer's version, as 16 hex
// digits. Equal keys mean the same pixels, so a file with the same key can be reused. Empty
// when the scene has no file.
std::string renderKey(const Scene& scene, int frame);

// "3,15,27" or "0-4,10": sorted, without repeats, each within [0, frameCount).
std::vector<int> parseFrameList(const std::string& list, int frameCount,
                                const std::string& scenePath);

}  // namespace mcnr
