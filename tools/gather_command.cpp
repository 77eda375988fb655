#include "gather_command.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <regex>
#include <sstream>

#include "tools/frame_io.h"
#include "tools/output_dir.h"
#include "tools/render_options.h"
#include "tools/run_summary.h"

namespace mcnr {
namespace {
namespace fs = std::filesystem;

struct GatherCommand {
    std::vector<std::string> chunks;
    std::string outDir;
    bool quiet = false;
};

struct Chunk {
    std::string dir;
    std::vector<int> frames;      // those in final/, sorted
    std::vector<int> references;  // those in metrics.csv
};

std::string readText(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot open (expected the output folder of mcnr run)");
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

std::vector<int> framesIn(const fs::path& folder) {
    static const std::regex name(R"(^frame_(\d{4,})\.exr$)");
    std::vector<int> frames;
    std::error_code ec;
    for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) {
        std::smatch m;
        const std::string file = e.path().filename().string();
        if (std::regex_match(file, m, name)) frames.push_back(std::stoi(m[1]));
    }
    std::sort(frames.begin(), frames.end());
    return frames;
}

// The frames of metrics.csv's rows (one "all" row per reference frame).
std::vector<int> referencesIn(const std::string& csvPath) {
    std::stringstream csv(readText(csvPath));
    std::string line;
    std::vector<int> frames;
    while (std::getline(csv, line))
        if (line.find(",all,") != std::string::npos) frames.push_back(std::stoi(line));
    return frames;
}

void requireFile(const fs::path& p) {
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) throw InputError(p.string() + ": missing");
}

bool exists(const std::string& p) {
    std::error_code ec;
    return fs::is_regular_file(p, ec);
}

// A frame's files in DIR: its EXR, the EXR's bookkeeping file and the PNG.
std::vector<std::string> frameFiles(const std::string& dir, int f) {
    const std::string exr = framePath(dir, f, "exr");
    return {exr, bookkeepingPath(exr), framePath(dir, f, "png")};
}

// Every file of frame f in STAGE of the chunk; a stage that `run --write` left out may hold
// none of the frame (final, and a reference frame's stages, always hold it).
void requireFrame(const std::string& chunk, const char* stage, int f, bool always) {
    const std::string dir = (fs::path(chunk) / stage).string();
    if (!always && !exists(framePath(dir, f, "exr"))) return;
    for (const std::string& file : frameFiles(dir, f)) requireFile(file);
}

// The options part of a final frame's key (after the 16 hex digits of its render key).
std::string optionsOfKey(const std::string& key) {
    return key.size() > 16 ? key.substr(16) : std::string();
}

Chunk readChunk(const std::string& dir) {
    Chunk c{dir, framesIn(fs::path(dir) / "final"),
            referencesIn((fs::path(dir) / "metrics.csv").string())};
    if (c.frames.empty()) throw InputError(dir + "/final: expected frames, found none");
    for (int f : c.frames)
        for (const char* stage : {"noisy", "denoised", "final"})
            requireFrame(dir, stage, f, stage == std::string("final"));
    for (int f : c.references) {
        if (!std::binary_search(c.frames.begin(), c.frames.end(), f))
            throw InputError(dir + "/metrics.csv: reference frame " + std::to_string(f) +
                             " is not among the chunk's frames");
        for (const char* stage : {"noisy", "denoised", "reference"})
            requireFrame(dir, stage, f, true);
    }
    return c;
}

// `to` as a hard link to `from` (a copy across file systems), replacing it atomically.
void place(const std::string& from, const std::string& to) {
    writeAtomically(to, [&](const std::string& tmp) {
        std::error_code ec;
        fs::create_hard_link(from, tmp, ec);
        if (ec) fs::copy_file(from, tmp);
    });
}

// Frame f's files from the chunk's STAGE into OUT's, those that are there (checked by
// readChunk); the bookkeeping file before the EXR, as the writer orders them.
void placeFrame(const std::string& chunk, const std::string& out, const char* stage, int f) {
    const std::string from = (fs::path(chunk) / stage).string(),
                      to = (fs::path(out) / stage).string();
    const std::vector<std::string> source = frameFiles(from, f), target = frameFiles(to, f);
    for (size_t k : {1, 0, 2})
        if (exists(source[k])) place(source[k], target[k]);
}

// The chunk's brute force at equal rays of reference frame f, when it has one (chunks written
// before there was one have none: the report then leaves it out).
void placeBruteForce(const std::string& chunk, const std::string& out, int f) {
    if (!exists(framePath(bruteForceDir(chunk), f, "exr"))) return;
    fs::create_directories(bruteForceDir(out));
    placeFrame(chunk, out, "brute", f);
}

int run(const GatherCommand& cmd) {
    const std::string sequencePath = "noisy/sequence.json";
    const std::string sequenceText = readText((fs::path(cmd.chunks[0]) / sequencePath).string());
    std::vector<Chunk> chunks;
    std::map<int, size_t> owner;  // frame -> chunk
    std::string options;
    for (const std::string& dir : cmd.chunks) {
        if (readText((fs::path(dir) / sequencePath).string()) != sequenceText)
            throw InputError(dir + "/" + sequencePath + ": expected the same sequence as " +
                             cmd.chunks[0] + " (the same scene and settings)");
        chunks.push_back(readChunk(dir));
        for (int f : chunks.back().frames) {
            if (owner.count(f))
                throw InputError("frame " + std::to_string(f) + ": in both " +
                                 chunks[owner[f]].dir + " and " + dir);
            owner[f] = chunks.size() - 1;
            const std::string o = optionsOfKey(
                readRenderKey(framePath((fs::path(dir) / "final").string(), f, "exr")));
            if (options.empty()) options = o;
            if (o != options)
                throw InputError(dir + "/final: frame " + std::to_string(f) +
                                 " was made with other denoising or supersampling options than "
                                 "the first chunk's");
        }
    }
    const FrameRange range{owner.begin()->first, owner.rbegin()->first};
    for (int f = range.first; f <= range.last; ++f)
        if (!owner.count(f))
            throw InputError("frame " + std::to_string(f) + ": in none of the chunks (they hold " +
                             std::to_string(range.first) + "-" + std::to_string(range.last) + ")");
    Sequence sequence;
    try {
        sequence = readSequence((fs::path(cmd.chunks[0]) / sequencePath).string());
    } catch (const std::runtime_error& e) {
        throw InputError(e.what());
    }

    const fs::path out(cmd.outDir);
    const OutputLock lock(out.string());
    for (const char* sub : {"noisy", "denoised", "final", "reference"})
        fs::create_directories(out / sub);
    place((fs::path(cmd.chunks[0]) / sequencePath).string(), (out / sequencePath).string());
    std::vector<int> references;
    std::string held;
    for (const Chunk& c : chunks) {
        for (int f : c.frames)
            for (const char* stage : {"noisy", "denoised", "final"})
                placeFrame(c.dir, out.string(), stage, f);
        for (int f : c.references) {
            placeFrame(c.dir, out.string(), "reference", f);
            placeBruteForce(c.dir, out.string(), f);
        }
        references.insert(references.end(), c.references.begin(), c.references.end());
        held += (held.empty() ? "" : ", ") + c.dir + " (" + std::to_string(c.frames.front()) + "-" +
                std::to_string(c.frames.back()) + ")";
    }
    std::sort(references.begin(), references.end());
    Report head;
    head.scene = sequence.scene;
    head.summary = {"scene: " + sequence.scene, "gathered from " + held};
    const RunSummary summary =
        writeRunSummary(out.string(), range, references, sequence.framesPerSecond, std::move(head));
    if (!cmd.quiet) {
        std::fprintf(stderr, "gathered frames %d-%d from %zu chunks\n", range.first, range.last,
                     chunks.size());
        for (const std::string& line : summary.lines) std::fprintf(stderr, "%s\n", line.c_str());
        std::fputs(summary.csv.c_str(), stderr);
    }
    return 0;
}

}  // namespace

void addGatherCommand(CLI::App& app, int& exitCode) {
    auto cmd = std::make_shared<GatherCommand>();
    CLI::App* sub = app.add_subcommand(
        "gather",
        "Gather the output folders of `mcnr run --frames A-B` chunks into one, with "
        "the metrics and the report over all their frames");
    sub->add_option("chunks", cmd->chunks, "The chunks' output folders")
        ->required()
        ->type_name("DIR...");
    addOutputOption(*sub, cmd->outDir);
    sub->add_flag("--quiet", cmd->quiet, "No summary");
    sub->footer(
        "Example:\n  mcnr run scenes/paper-wood.json --frames 0-14 -o a && mcnr run "
        "scenes/paper-wood.json --frames 15-29 -o b && mcnr gather a b -o all\n"
        "  writes all/noisy, denoised, final, reference, metrics.csv and report.html over "
        "frames 0-29");
    sub->callback([cmd, &exitCode] { exitCode = run(*cmd); });
}

}  // namespace mcnr
