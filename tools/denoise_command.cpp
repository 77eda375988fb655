#include "denoise_command.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <regex>
#include <sstream>

#include "tools/frame_io.h"
#include "tools/memory.h"
#include "tools/output_dir.h"
#include "tools/output_folder.h"
#include "tools/progress.h"
#include "tools/render_options.h"

namespace mcnr {
namespace {

struct DenoiseCommand {
    std::string inDir, outDir;
    DenoiseOptions options;
    ColourDepth colour = ColourDepth::Half;
    int threads = 0;
    bool quiet = false;
};

// The index of the field named `name` (kFieldNames), for the options that list fields.
int fieldNamed(const std::string& option, const std::string& name, const std::string& item) {
    const auto it = std::find(kFieldNames.begin(), kFieldNames.end(), name);
    if (it == kFieldNames.end()) {
        std::string names;
        for (const char* n : kFieldNames) names += std::string(names.empty() ? "" : ",") + n;
        throw CLI::ValidationError(
            option, "expected field names from " + names + ", found \"" + item + "\"");
    }
    return int(it - kFieldNames.begin());
}

// frame_NNNN.exr in `dir`, by frame number; they must be consecutive.
std::vector<std::pair<int, std::string>> listFrames(const std::string& dir) {
    std::vector<std::pair<int, std::string>> frames;
    static const std::regex pattern(R"(^frame_(\d{4,})\.exr$)");
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
        std::smatch m;
        const std::string name = e.path().filename().string();
        if (!std::regex_match(name, m, pattern)) continue;
        int index = 0;
        const std::string digits = m[1];
        const auto [end, err] =
            std::from_chars(digits.data(), digits.data() + digits.size(), index);
        if (err != std::errc() || end != digits.data() + digits.size())
            throw InputError(e.path().string() + ": expected a frame number that fits an int");
        frames.emplace_back(index, e.path().string());
    }
    if (ec) throw InputError(dir + ": cannot read the folder: " + ec.message());
    std::sort(frames.begin(), frames.end());
    if (frames.empty()) throw InputError(dir + ": expected frame_NNNN.exr files, found none");
    for (size_t i = 1; i < frames.size(); ++i)
        if (frames[i].first != frames[i - 1].first + 1)
            throw InputError(dir + ": expected consecutive frames, found frame " +
                             std::to_string(frames[i - 1].first) + " then " +
                             std::to_string(frames[i].first));
    return frames;
}

// Every frame is decoded once before anything is written: a truncated or corrupt file is bad
// input, not an exit after half the sequence was denoised. Its render key must be the one
// sequence.json has for that frame (frames of another scene, seed or settings), and its
// shading values finite.
void checkFrame(const std::string& path, int index, const Sequence& seq,
                const std::string& seqPath) {
    Frame f;
    try {
        f = readFrameExr(path);
    } catch (const std::exception& e) {
        throw InputError(e.what());
    }
    if (f.width != seq.width || f.height != seq.height)
        throw InputError(path + ": expected " + std::to_string(seq.width) + "x" +
                         std::to_string(seq.height) + " as in " + seqPath + ", found " +
                         std::to_string(f.width) + "x" + std::to_string(f.height));
    const std::string& expected = seq.renderKeys.empty() ? "" : seq.renderKeys[size_t(index)];
    const std::string found = readRenderKey(path);
    if (found != expected)
        throw InputError(path + ": expected render key " +
                         (expected.empty() ? "(none)" : expected) + " as in " + seqPath +
                         ", found " + (found.empty() ? "none" : found) +
                         " (a frame of another scene, seed or settings)");
    for (size_t i = 0; i < f.pixelCount(); ++i)
        for (int k = -1; k < kFieldCount; ++k) {
            const glm::vec3& v = k < 0 ? f.beauty[i] : f.fields[size_t(k)][i];
            if (!(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z)))
                throw InputError(path + ": expected finite values, found " + std::to_string(v.x) +
                                 " at pixel (" + std::to_string(i % size_t(f.width)) + ", " +
                                 std::to_string(i / size_t(f.width)) + ") in " +
                                 (k < 0 ? "the beauty" : kFieldNames[size_t(k)]));
        }
}

int run(const DenoiseCommand& cmd) {
    // Check everything before writing anything.
    try {
        cmd.options.validate();
    } catch (const std::invalid_argument& e) {
        throw InputError(e.what());
    }
    checkThreads(cmd.threads);
    std::error_code ec;
    if (std::filesystem::exists(cmd.outDir, ec) &&
        std::filesystem::equivalent(cmd.inDir, cmd.outDir, ec))
        throw InputError(cmd.outDir + ": expected an output folder other than the input " +
                         cmd.inDir + " (denoising in place would overwrite the noisy frames)");
    const std::string seqPath = (std::filesystem::path(cmd.inDir) / "sequence.json").string();
    Sequence seq;
    try {
        seq = readSequence(seqPath);
    } catch (const std::exception& e) {
        throw InputError(e.what());
    }
    const auto frames = listFrames(cmd.inDir);
    const uint64_t pixels = uint64_t(seq.width) * uint64_t(seq.height);
    checkMemory(frameBytes(pixels) * uint64_t(denoiseFramesHeld(cmd.options.window)) +
                    exrWriteBytes(uint64_t(seq.width)),
                seqPath + ": " + std::to_string(seq.width) + "x" + std::to_string(seq.height),
                std::to_string(denoiseFramesHeld(cmd.options.window)) + " frames of " +
                    formatBytes(frameBytes(pixels)) + " for a window of " +
                    std::to_string(cmd.options.window));
    const auto threads = limitThreads(cmd.threads);
    for (const auto& [index, path] : frames) {
        if (index >= int(seq.frames.size()))
            throw InputError(path + ": frame " + std::to_string(index) + " is not in " + seqPath +
                             " (" + std::to_string(seq.frames.size()) + " frames)");
        checkFrame(path, index, seq, seqPath);
    }
    createOutputFolder(cmd.outDir);
    const OutputLock lock(cmd.outDir);

    Denoiser denoiser(cmd.options);
    const ExrHeader header = exrHeaderFor(seq, cmd.colour);
    ProgressBar bar("denoise", int(frames.size()), cmd.quiet);
    int done = 0;
    auto write = [&](const std::vector<DenoisedFrame>& ready) {
        for (const DenoisedFrame& d : ready) {
            writeDenoisedExr(framePath(cmd.outDir, d.frame.index, "exr"), d, header);
            writeBeautyPng(framePath(cmd.outDir, d.frame.index, "png"), d.frame);
            writeAcceptancePng(framePath(cmd.outDir, d.frame.index, "accepted.png"), d,
                               cmd.options.window);
            bar.frameProgress(++done, 0.0);
        }
    };
    for (const auto& [index, path] : frames) {
        // Checked above; a file that changed since is still bad input.
        Frame f;
        try {
            f = readFrameExr(path);
        } catch (const std::exception& e) {
            throw InputError(e.what());
        }
        f.index = index;
        f.transforms = seq.frames[size_t(index)];
        write(denoiser.push(std::move(f)));
    }
    // One at a time: each is written (and freed) before the next is denoised.
    for (std::vector<DenoisedFrame> next; !(next = denoiser.finish(1)).empty();) write(next);
    bar.done();
    return 0;
}

}  // namespace

void addDenoiseOptions(CLI::App& app, DenoiseOptions& o) {
    app.add_option("--window", o.window, "Frames in the sliding window, odd (default 9)")
        ->type_name("N");
    app.add_option("--kernel-a", o.kernelA, "a of the Keys cubic kernel (default -0.75)")
        ->type_name("A");
    app.add_option("--sv-threshold", o.svThreshold,
                   "Singular-value threshold of the sharpness test (default 1.3)")
        ->type_name("T");
    app.add_option("--shadow-ratio", o.shadow.ratio,
                   "Intensity ratio of the shadow filter (default 2.0)")
        ->type_name("R");
    char guard[32];
    std::snprintf(guard, sizeof guard, "%g", double(o.shadow.guard));
    app.add_option("--shadow-guard", o.shadow.guard,
                   "Shadow filter: with per-pixel variances, a pixel whose filtered shadow is "
                   "further from its own than this many times its noise keeps more of its own, "
                   "0: the paper's filter (default " +
                       std::string(guard) + ")")
        ->type_name("K");
    app.add_option("--blend-threshold", o.blendThreshold,
                   "Variance-aware blend: a prediction further from the pixel than this many times "
                   "the noise both carry is down-weighted, 0: the paper's plain mean (default 3)")
        ->type_name("K");
    app.add_option("--depth-tolerance", o.depthTolerance,
                   "Depth test: a tap this fraction of the depth (plus a pixel of slope) off the "
                   "predicted point drops the prediction (default 0.02)")
        ->type_name("F");
    char spotTurn[32];
    std::snprintf(spotTurn, sizeof spotTurn, "%g", double(o.spotTurnDegrees));
    app.add_option("--spot-turn", o.spotTurnDegrees,
                   "Average the spot field too where the eye and lights turn about the object by "
                   "at most this many degrees between frames, 0: only where they move as one "
                   "(default " +
                       std::string(spotTurn) + ")")
        ->type_name("DEGREES");
    char unwarpedTurn[32], unwarpedMagnification[32];
    std::snprintf(unwarpedTurn, sizeof unwarpedTurn, "%g", double(o.unwarpedTurnDegrees));
    std::snprintf(unwarpedMagnification, sizeof unwarpedMagnification, "%g",
                  double(o.unwarpedMagnification));
    app.add_option("--unwarped-turn", o.unwarpedTurnDegrees,
                   "The plain 4x4 kernel instead of the warped one where the motion magnifies by "
                   "at most --unwarped-magnification and turns by at most this many degrees "
                   "(default " +
                       std::string(unwarpedTurn) + ")")
        ->type_name("DEGREES");
    app.add_option("--unwarped-magnification", o.unwarpedMagnification,
                   "The plain 4x4 kernel where the motion magnifies by at most this factor and "
                   "turns by at most --unwarped-turn degrees (default " +
                       std::string(unwarpedMagnification) + ")")
        ->type_name("F");
    app.add_option("--shadow-radius", o.shadow.radius,
                   "Shadow filter neighbourhood radius (default 1: 3x3)")
        ->type_name("K");
    // The defaults are the options' own, so that the help cannot drift from them.
    app.add_option("--spatial-iterations", o.spatial.iterations,
                   "A-trous passes of the spatial stage after the temporal mean, 0: off "
                   "(default " +
                       std::to_string(o.spatial.iterations) + ")")
        ->type_name("N");
    std::string ownPasses;
    for (int k = 0; k < kFieldCount; ++k)
        if (o.spatial.fieldIterations[size_t(k)] >= 0)
            ownPasses += std::string(ownPasses.empty() ? "" : ",") + kFieldNames[size_t(k)] + "=" +
                         std::to_string(o.spatial.fieldIterations[size_t(k)]);
    app.add_option_function<std::string>(
           "--spatial-passes",
           [&o](const std::string& list) {
               o.spatial.fieldIterations.fill(-1);
               std::stringstream items(list);
               for (std::string item; std::getline(items, item, ',');) {
                   // "FIELD=N": without '=' the count is empty, which from_chars refuses.
                   const size_t eq = std::min(item.find('='), item.size());
                   const int k = fieldNamed("--spatial-passes", item.substr(0, eq), item);
                   const std::string count = item.substr(std::min(eq + 1, item.size()));
                   int passes = -1;
                   const char* to = count.data() + count.size();
                   const auto [end, err] = std::from_chars(count.data(), to, passes);
                   if (err != std::errc() || end != to || passes < 0)
                       throw CLI::ValidationError("--spatial-passes",
                                                  "expected FIELD=N items, N a count of passes, "
                                                  "found \"" +
                                                      item + "\"");
                   o.spatial.fieldIterations[size_t(k)] = passes;
               }
           },
           "Fields that take fewer a-trous passes than --spatial-iterations, FIELD=N "
           "comma-separated; the others take them all, \"\": every field (default " +
               ownPasses + ")")
        ->type_name("LIST");
    char sigma[32];
    std::snprintf(sigma, sizeof sigma, "%g", double(o.spatial.sigmaValue));
    app.add_option("--spatial-sigma-value", o.spatial.sigmaValue,
                   "Spatial stage: edge-stopping on the field value, in standard deviations "
                   "(default " +
                       std::string(sigma) + ")")
        ->type_name("S");
    app.add_option("--spatial-blend", o.spatial.blend,
                   "Spatial stage blend: error (least expected error) or window ((n - a) / (n - "
                   "1)) (default " +
                       std::string(o.spatial.blend == SpatialBlend::Window ? "window" : "error") +
                       ")")
        ->transform(CLI::CheckedTransformer(
                        std::map<std::string, SpatialBlend>{{"error", SpatialBlend::MinimumError},
                                                            {"window", SpatialBlend::Window}})
                        .description(""))
        ->type_name("BLEND");
    app.add_option_function<std::string>(
           "--spatial-fields",
           [&o](const std::string& list) {
               o.spatial.fields = 0;
               std::stringstream names(list);
               for (std::string name; std::getline(names, name, ',');)
                   o.spatial.fields |= 1u << unsigned(fieldNamed("--spatial-fields", name, name));
           },
           "Fields the spatial stage filters, comma-separated (default: all)")
        ->type_name("FIELDS");
}

void addColourDepthOption(CLI::App& app, ColourDepth& colour) {
    const std::map<std::string, ColourDepth> depths = {{"half", ColourDepth::Half},
                                                       {"float", ColourDepth::Float}};
    app.add_option("--exr-colour", colour,
                   "Colour of the denoised and final EXRs: half or float (default half)")
        ->transform(CLI::CheckedTransformer(depths, CLI::ignore_case).description(""))
        ->type_name("DEPTH");
}

void addDenoiseCommand(CLI::App& app, int& exitCode) {
    auto cmd = std::make_shared<DenoiseCommand>();
    CLI::App* sub = app.add_subcommand("denoise", "Denoise frames written by `mcnr render`");
    sub->add_option("dir", cmd->inDir, "Folder with frame_NNNN.exr and sequence.json")
        ->type_name("DIR")
        ->required();
    addOutputOption(*sub, cmd->outDir);
    addDenoiseOptions(*sub, cmd->options);
    addColourDepthOption(*sub, cmd->colour);
    sub->add_option("--threads", cmd->threads, "Worker threads (default: all cores)")
        ->type_name("N");
    sub->add_flag("--quiet", cmd->quiet, "No progress or summary");
    sub->footer(
        "Example:\n  mcnr render scenes/paper-wood.json --frames 0-9 -o wood && mcnr denoise wood "
        "-o wood-denoised\n"
        "  writes wood-denoised/frame_0000.exr ... with the acceptance channels, PNGs and "
        "frame_NNNN.accepted.png");
    sub->callback([cmd, &exitCode] { exitCode = run(*cmd); });
}

}  // namespace mcnr
