#include "render_options.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>
#include <string_view>

#include "renderer/scene_json.h"
#include "tools/memory.h"

namespace mcnr {
namespace {
// sequence.json's cap: a million matrices, a file of about BYTES_PER_MATRIX each.
constexpr uint64_t kMaxSequenceMatrices = uint64_t(1) << 20;
constexpr uint64_t kSequenceBytesPerMatrix = 300;
}  // namespace

void RenderOptions::addTo(CLI::App& app) {
    app.add_option("scene", scenePath,
                   "Scene file (JSON, or glTF .gltf/.glb); default scenes/paper-wood.json")
        ->type_name("SCENE");
    app.add_option("-D,--define", defines,
                   "Set a scene value before the scene is read, e.g. -D settings.width=640 "
                   "(repeatable)")
        ->type_name("KEY=VALUE")
        ->allow_extra_args(false);
    app.add_option("--light-samples", lightSamples,
                   "Shadow rays per light per camera sample (default: the scene's)")
        ->type_name("N");
    app.add_option("--seed", seed, "Random seed (default: the scene's)")
        ->type_name("N")
        ->check(nonNegativeInteger());
    app.add_option("--threads", threads, "Worker threads (default: all cores)")->type_name("N");
    app.add_flag("--quiet", quiet, "No progress or summary");
}

CLI::Option* RenderOptions::addFramesTo(CLI::App& app, const std::string& help) {
    return app.add_option("--frames", frames, help)
        ->type_name("LIST")
        ->check(nonEmpty("a list of frames (e.g. 3,5,10-20)"));
}

void RenderOptions::addSppTo(CLI::App& app) {
    app.add_option("--spp", spp, "Camera samples per pixel (default: the scene's)")->type_name("N");
}

void addOutputOption(CLI::App& app, std::string& outDir) {
    outDir = "mcnr-" + app.get_name();
    app.add_option("-o,--output", outDir, "Output folder (default " + outDir + ")")
        ->type_name("DIR");
}

CLI::Validator nonNegativeInteger() {
    return CLI::Validator(
        [](const std::string& v) {
            const bool digits = !v.empty() && v.find_first_not_of("0123456789") == v.npos;
            return digits ? std::string() : "expected an integer >= 0, found " + v;
        },
        "UINT");
}

CLI::Validator nonEmpty(const std::string& expected) {
    return CLI::Validator(
        [expected](const std::string& v) {
            return v.empty() ? "expected " + expected + ", found an empty string" : std::string();
        },
        "");
}

void checkThreads(int threads) {
    if (threads < 0)
        throw InputError("--threads: expected a positive integer (0: all cores), found " +
                         std::to_string(threads));
}

std::unique_ptr<tbb::global_control> limitThreads(int threads) {
    if (threads <= 0) return nullptr;
    return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                 size_t(threads));
}

std::string defaultScenePath() {
    const std::filesystem::path scene = "scenes/paper-wood.json";
    // The working directory, the source tree, then where `cmake --install` put the scenes.
    for (const std::filesystem::path& dir :
         {std::filesystem::path("."), std::filesystem::path(MCNR_SOURCE_DIR),
          std::filesystem::path(MCNR_DATA_DIR)})
        if (std::filesystem::exists(dir / scene)) return (dir / scene).lexically_normal().string();
    return scene.string();
}

Scene loadSceneWithOverrides(const RenderOptions& o, std::vector<int>& frames) {
    Scene scene = loadScene(o.scenePath.empty() ? defaultScenePath() : o.scenePath, o.defines);
    RenderSettings& s = scene.settings;
    if (o.spp) {
        if (*o.spp <= 0)
            throw InputError("--spp: expected a positive integer, found " + std::to_string(*o.spp));
        s.samplesPerPixel = *o.spp;
    }
    if (o.lightSamples) {
        if (*o.lightSamples <= 0)
            throw InputError("--light-samples: expected a positive integer, found " +
                             std::to_string(*o.lightSamples));
        s.lightSamples = *o.lightSamples;
    }
    if (o.seed) s.seed = *o.seed;
    checkThreads(o.threads);
    frames.clear();
    if (o.frames.empty())
        for (int f = 0; f < s.frameCount; ++f) frames.push_back(f);
    else
        frames = parseFrameList(o.frames, s.frameCount, scene.path);
    return scene;
}

Scene loadSceneWithOverrides(const RenderOptions& o, FrameRange& range) {
    std::vector<int> frames;
    Scene scene = loadSceneWithOverrides(o, frames);
    range = consecutiveFrames(frames, "--frames");
    return scene;
}

FrameRange consecutiveFrames(const std::vector<int>& frames, const std::string& why) {
    if (frames.empty()) return {0, -1};
    if (frames.back() - frames.front() + 1 != int(frames.size()))
        throw InputError(why + ": expected consecutive frames (the denoiser's window), found " +
                         frameListText(frames));
    return {frames.front(), frames.back()};
}

std::string frameListText(const std::vector<int>& frames) {
    std::string text;
    for (size_t i = 0; i < frames.size();) {
        size_t j = i;
        while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1) ++j;
        text += (text.empty() ? "" : ",") + std::to_string(frames[i]);
        if (j > i) text += "-" + std::to_string(frames[j]);
        i = j + 1;
    }
    return text;
}

std::string describeJob(const Scene& scene, const std::vector<int>& frames,
                        const std::string& outDir, const std::string& spp) {
    const RenderSettings& s = scene.settings;
    const std::string samples = spp.empty() ? std::to_string(s.samplesPerPixel) + " spp" : spp;
    return scene.path + ", " + std::to_string(s.width) + "x" + std::to_string(s.height) + ", " +
           samples + ", frames " + frameListText(frames) + " (" + std::to_string(frames.size()) +
           "), into " + (std::filesystem::path(outDir) / "").string();
}

void checkSceneFits(const Scene& scene, int framesHeld) {
    const RenderSettings& s = scene.settings;
    const uint64_t pixels = uint64_t(s.width) * uint64_t(s.height);
    const uint64_t frame = frameBytes(pixels), exr = exrWriteBytes(uint64_t(s.width));
    checkMemory(frame * uint64_t(framesHeld) + exr,
                scene.path + ": " + std::to_string(s.width) + "x" + std::to_string(s.height),
                std::to_string(framesHeld) + " frames of " + formatBytes(frame) +
                    " held, and an EXR buffer of " + formatBytes(exr));
    const uint64_t perFrame = 3 + scene.objects.size() + scene.lights.size();
    const uint64_t matrices = uint64_t(s.frameCount) * perFrame;
    if (matrices > kMaxSequenceMatrices)
        throw InputError(scene.path + ": /settings/frames: expected at most " +
                         std::to_string(kMaxSequenceMatrices) +
                         " matrices in sequence.json (frames x (3 + objects + lights)), found " +
                         std::to_string(s.frameCount) + " x " + std::to_string(perFrame) + " = " +
                         std::to_string(matrices) + ", about " +
                         formatBytes(matrices * kSequenceBytesPerMatrix));
}

}  // namespace mcnr

namespace mcnr {

namespace {
// FNV-1a, 64 bits.
struct KeyHash {
    uint64_t h = 0xcbf29ce484222325ull;
    void add(std::string_view bytes) {
        for (unsigned char c : bytes) h = (h ^ c) * 0x100000001b3ull;
    }
    void addFile(const std::string& path) {
        std::ifstream in(path, std::ios::binary);
        const std::string bytes((std::istreambuf_iterator<char>(in)),
                                std::istreambuf_iterator<char>());
        add(path);
        add(bytes);
    }
};
}  // namespace

std::vector<std::string> renderKeys(const Scene& scene, int first, int count) {
    if (scene.path.empty()) return std::vector<std::string>(size_t(std::max(count, 0)));
    // Bump when a change to the renderer changes its pixels or what a reference file holds
    // (2: the variance channels; 3: normals by the inverse transpose of the model matrix).
    constexpr std::string_view kRendererVersion = "mcnr-renderer-3";
    KeyHash key;
    key.add(kRendererVersion);
    key.addFile(scene.path);
    for (const Object& o : scene.objects)
        if (const auto* mesh = std::get_if<MeshShape>(&o.shape)) key.addFile(mesh->path);
    for (const std::string& file : scene.files) key.addFile(file);
    const RenderSettings& s = scene.settings;
    char text[512];
    std::snprintf(text, sizeof text, "%d %d %d %a %d %d %d %llu %a %a %a %a %a %a", s.width,
                  s.height, s.frameCount, double(s.framesPerSecond), s.samplesPerPixel,
                  s.lightSamples, s.maxMirrorDepth, (unsigned long long)s.seed, double(s.ambient.x),
                  double(s.ambient.y), double(s.ambient.z), double(s.background.x),
                  double(s.background.y), double(s.background.z));
    key.add(text);
    if (s.adaptive) {
        std::snprintf(text, sizeof text, "adaptive %a %d %d", double(s.adaptive->relError),
                      s.adaptive->minSpp, s.adaptive->maxSpp);
        key.add(text);
    }
    // The files are read once; each frame only adds its number.
    std::vector<std::string> keys;
    for (int f = first; f < first + count; ++f) {
        KeyHash frameKey = key;
        frameKey.add(" | " + std::to_string(f));
        std::snprintf(text, sizeof text, "%016llx", (unsigned long long)frameKey.h);
        keys.push_back(text);
    }
    return keys;
}

std::string renderKey(const Scene& scene, int frame) {
    return renderKeys(scene, frame, 1).front();
}

std::vector<int> parseFrameList(const std::string& list, int frameCount,
                                const std::string& scenePath, const std::string& option) {
    std::vector<int> frames;
    std::stringstream ss(list);
    std::string item;
    static const std::regex pattern(R"(^(\d+)(?:-(\d+))?$)");
    auto number = [&](const std::string& digits) {
        int v = 0;
        const auto [end, err] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
        if (err != std::errc() || end != digits.data() + digits.size())
            throw InputError(option + ": expected frame numbers that fit an int, found \"" + list +
                             "\"");
        return v;
    };
    while (std::getline(ss, item, ',')) {
        std::smatch m;
        if (!std::regex_match(item, m, pattern))
            throw InputError(option + ": expected a list like 3,5,10-20, found \"" + list + "\"");
        const int first = number(m[1]), last = m[2].matched ? number(m[2]) : first;
        if (first > last || last >= frameCount)
            throw InputError(option + ": expected frames within 0-" +
                             std::to_string(frameCount - 1) + " of " + scenePath + ", found " +
                             item);
        for (int f = first; f <= last; ++f) frames.push_back(f);
    }
    if (frames.empty()) throw InputError(option + ": expected at least one frame");
    std::sort(frames.begin(), frames.end());
    frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
    return frames;
}

}  // namespace mcnr
