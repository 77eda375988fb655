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

namespace mcnr {

void RenderOptions::addTo(CLI::App& app) {
    app.add_option("scene", scenePath,
                   "Scene file (JSON, or glTF .gltf/.glb); default scenes/paper-wood.json");
    app.add_option("--frames", frames, "Frames to render: A-B or A (default: all)");
    app.add_option("--spp", spp, "Camera samples per pixel (overrides the scene)");
    app.add_option("--light-samples", lightSamples, "Shadow rays per light per camera sample");
    app.add_option("--seed", seed, "Random seed (overrides the scene)");
    app.add_option("--threads", threads, "Worker threads (default: all cores)");
    app.add_flag("--quiet", quiet, "No progress bar");
}

std::unique_ptr<tbb::global_control> limitThreads(int threads) {
    if (threads <= 0) return nullptr;
    return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                 size_t(threads));
}

std::string defaultScenePath() {
    const std::filesystem::path local = "scenes/paper-wood.json";
    if (std::filesystem::exists(local)) return local.string();
    return (std::filesystem::path(MCNR_SOURCE_DIR) / local).string();
}

Scene loadSceneWithOverrides(const RenderOptions& o, FrameRange& range) {
    Scene scene = loadScene(o.scenePath.empty() ? defaultScenePath() : o.scenePath);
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
    if (o.threads < 0)
        throw InputError("--threads: expected a positive integer, found " +
                         std::to_string(o.threads));

    range = {0, s.frameCount - 1};
    if (!o.frames.empty()) {
        std::smatch m;
        static const std::regex pattern(R"(^(\d+)(?:-(\d+))?$)");
        if (!std::regex_match(o.frames, m, pattern))
            throw InputError("--frames: expected A-B or A (frame numbers), found \"" + o.frames +
                             "\"");
        auto number = [&](const std::string& digits) {
            int v = 0;
            const auto [end, err] =
                std::from_chars(digits.data(), digits.data() + digits.size(), v);
            if (err != std::errc() || end != digits.data() + digits.size())
                throw InputError("--frames: expected frame numbers that fit an int, found \"" +
                                 o.frames + "\"");
            return v;
        };
        range.first = number(m[1]);
        range.last = m[2].matched ? number(m[2]) : range.first;
        if (range.first > range.last || range.last >= s.frameCount)
            throw InputError("--frames: expected a range within 0-" +
                             std::to_string(s.frameCount - 1) + " of " + scene.path + ", found " +
                             o.frames);
    }
    return scene;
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

std::string renderKey(const Scene& scene, int frame) {
    if (scene.path.empty()) return {};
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
    std::snprintf(text, sizeof text, "%d %d %d %a %d %d %d %llu %a %a %a %a %a %a | %d", s.width,
                  s.height, s.frameCount, double(s.framesPerSecond), s.samplesPerPixel,
                  s.lightSamples, s.maxMirrorDepth, (unsigned long long)s.seed, double(s.ambient.x),
                  double(s.ambient.y), double(s.ambient.z), double(s.background.x),
                  double(s.background.y), double(s.background.z), frame);
    key.add(text);
    if (s.adaptive) {
        std::snprintf(text, sizeof text, "adaptive %a %d %d", double(s.adaptive->relError),
                      s.adaptive->minSpp, s.adaptive->maxSpp);
        key.add(text);
    }
    std::snprintf(text, sizeof text, "%016llx", (unsigned long long)key.h);
    return text;
}

std::vector<int> parseFrameList(const std::string& list, int frameCount,
                                const std::string& scenePath) {
    std::vector<int> frames;
    std::stringstream ss(list);
    std::string item;
    static const std::regex pattern(R"(^(\d+)(?:-(\d+))?$)");
    auto number = [&](const std::string& digits) {
        int v = 0;
        const auto [end, err] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
        if (err != std::errc() || end != digits.data() + digits.size())
            throw InputError("--frames: expected frame numbers that fit an int, found \"" + list +
                             "\"");
        return v;
    };
    while (std::getline(ss, item, ',')) {
        std::smatch m;
        if (!std::regex_match(item, m, pattern))
            throw InputError("--frames: expected a list like 3,15,27 or 0-4, found \"" + list +
                             "\"");
        const int first = number(m[1]), last = m[2].matched ? number(m[2]) : first;
        if (first > last || last >= frameCount)
            throw InputError("--frames: expected frames within 0-" +
                             std::to_string(frameCount - 1) + " of " + scenePath + ", found " +
                             item);
        for (int f = first; f <= last; ++f) frames.push_back(f);
    }
    if (frames.empty()) throw InputError("--frames: expected at least one frame");
    std::sort(frames.begin(), frames.end());
    frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
    return frames;
}

}  // namespace mcnr
