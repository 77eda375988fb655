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
    std::string scenePath;             // empty: the default scene (paper-wood)
    std::vector<std::string> defines;  // -D key.path=value, applied to the scene's JSON
    std::string frames;                // a frame list (parseFrameList); empty: all
    std::optional<int> spp, lightSamples;
    std::optional<uint64_t> seed;
    int threads = 0;  // 0: all cores
    bool quiet = false;

    // The scene, -D, --light-samples, --seed, --threads and --quiet.
    void addTo(CLI::App& app);
    CLI::Option* addFramesTo(CLI::App& app, const std::string& help =
                                                "Frames to render, e.g. 3,5,10-20 "
                                                "(default: all)");
    void addSppTo(CLI::App& app);
};

// -o,--output with the one default rule of every subcommand: mcnr-<subcommand> in the working
// directory.
void addOutputOption(CLI::App& app, std::string& outDir);
// For --seed: digits only (CLI11 would wrap -1 round to 2^64 - 1).
CLI::Validator nonNegativeInteger();
// For --frames: something, not an empty string (which would mean every frame).
CLI::Validator nonEmpty(const std::string& expected);
// --threads: 0 (all cores) or more.
void checkThreads(int threads);

// A limit on the worker threads for as long as it lives; none for threads <= 0.
std::unique_ptr<tbb::global_control> limitThreads(int threads);

// scenes/paper-wood.json, found next to the working directory or the source tree.
std::string defaultScenePath();

// Loads the scene, applies -D and the overrides and checks --frames (all frames when empty);
// throws InputError or SceneError before anything is written.
Scene loadSceneWithOverrides(const RenderOptions& options, std::vector<int>& frames);
// The same for the subcommands that denoise, whose window needs consecutive frames.
Scene loadSceneWithOverrides(const RenderOptions& options, FrameRange& range);
// The frames as one range; InputError naming `why` when they are not consecutive.
FrameRange consecutiveFrames(const std::vector<int>& frames, const std::string& why);

// One line that says what a job does, for its log: the scene, resolution, spp, frames and
// output folder, e.g. "scenes/paper-wood.json, 320x243, 1 spp, frames 0-29 (30), into mcnr-run/".
std::string describeJob(const Scene& scene, const std::vector<int>& frames,
                        const std::string& outDir, const std::string& spp = {});
// "0-4,10" for {0, 1, 2, 3, 4, 10}.
std::string frameListText(const std::vector<int>& frames);

// Checks before anything is written that the command's frames fit in memory: `framesHeld`
// frames of the scene's size at once (what the command keeps: its window, references), plus
// one EXR being written. Also caps sequence.json, which holds a matrix per frame for the
// camera, the viewport, each object and each light. Throws InputError saying how much.
void checkSceneFits(const Scene& scene, int framesHeld);

// Names what a render of `frame` depends on: the scene file and its meshes (their bytes), the
// settings after overrides (adaptive sampling included) and the renderer's version, as 16 hex
// digits. Equal keys mean the same pixels, so a file with the same key can be reused. Empty
// when the scene has no file.
std::string renderKey(const Scene& scene, int frame);
// The keys of frames first .. first + count - 1, the files read once.
std::vector<std::string> renderKeys(const Scene& scene, int first, int count);

// The one frame grammar of every subcommand: "3,15,27", "0-4,10" or "3,5,10-20"; sorted,
// without repeats, each within [0, frameCount). Errors name `option`.
std::vector<int> parseFrameList(const std::string& list, int frameCount,
                                const std::string& scenePath,
                                const std::string& option = "--frames");

}  // namespace mcnr
