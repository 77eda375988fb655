#include "denoise_command.h"

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <regex>

#include "tools/frame_io.h"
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

int run(const DenoiseCommand& cmd) {
    // Check everything before writing anything.
    try {
        cmd.options.validate();
    } catch (const std::invalid_argument& e) {
        throw InputError(e.what());
    }
    const std::string seqPath = (std::filesystem::path(cmd.inDir) / "sequence.json").string();
    Sequence seq;
    try {
        seq = readSequence(seqPath);
    } catch (const std::exception& e) {
        throw InputError(e.what());
    }
    const auto frames = listFrames(cmd.inDir);
    for (const auto& [index, path] : frames) {
        if (index >= int(seq.frames.size()))
            throw InputError(path + ": frame " + std::to_string(index) + " is not in " + seqPath +
                             " (" + std::to_string(seq.frames.size()) + " frames)");
        glm::ivec2 size;
        try {
            size = checkFrameExr(path);
        } catch (const std::exception& e) {
            throw InputError(e.what());
        }
        if (size.x != seq.width || size.y != seq.height)
            throw InputError(path + ": expected " + std::to_string(seq.width) + "x" +
                             std::to_string(seq.height) + " as in " + seqPath + ", found " +
                             std::to_string(size.x) + "x" + std::to_string(size.y));
    }
    const auto threads = limitThreads(cmd.threads);
    std::filesystem::create_directories(cmd.outDir);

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
        // Headers were checked above; a file whose pixels cannot be decoded is still bad input.
        // The frames denoised before it are complete files.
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
    write(denoiser.finish());
    bar.done();
    return 0;
}

}  // namespace

void addDenoiseOptions(CLI::App& app, DenoiseOptions& o) {
    app.add_option("--window", o.window, "Frames in the sliding window, odd (default 9)");
    app.add_option("--kernel-a", o.kernelA, "a of the Keys cubic kernel (default -0.75)");
    app.add_option("--sv-threshold", o.svThreshold,
                   "Singular-value threshold of the sharpness test (default 1.3)");
    app.add_option("--shadow-ratio", o.shadow.ratio,
                   "Intensity ratio of the shadow filter (default 2.0)");
    app.add_option("--shadow-radius", o.shadow.radius,
                   "Shadow filter neighbourhood radius (default 1: 3x3)");
}

void addColourDepthOption(CLI::App& app, ColourDepth& colour) {
    const std::map<std::string, ColourDepth> depths = {{"half", ColourDepth::Half},
                                                       {"float", ColourDepth::Float}};
    app.add_option("--exr-colour", colour,
                   "Colour of the denoised and final EXRs: half (default) or float")
        ->transform(CLI::CheckedTransformer(depths, CLI::ignore_case));
}

void addDenoiseCommand(CLI::App& app, int& exitCode) {
    auto cmd = std::make_shared<DenoiseCommand>();
    CLI::App* sub = app.add_subcommand("denoise", "Denoise frames written by `mcnr render`");
    sub->add_option("dir", cmd->inDir, "Folder with frame_NNNN.exr and sequence.json")->required();
    sub->add_option("-o,--output", cmd->outDir, "Output folder")->required();
    addDenoiseOptions(*sub, cmd->options);
    addColourDepthOption(*sub, cmd->colour);
    sub->add_option("--threads", cmd->threads, "Worker threads (default: all cores)");
    sub->add_flag("--quiet", cmd->quiet, "No progress bar");
    sub->callback([cmd, &exitCode] { exitCode = run(*cmd); });
}

}  // namespace mcnr
