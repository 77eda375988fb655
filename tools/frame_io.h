// Frames as files: one multi-channel OpenEXR per frame through OpenImageIO (flat dotted
// channel names, as Mitsuba 3 writes them), a tone-mapped PNG of the beauty, and
// sequence.json with every frame's transforms. Files are written under a temporary name
// and renamed when complete.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "denoise/denoiser.h"
#include "denoise/frame.h"
#include "renderer/integrator.h"
#include "renderer/scene.h"

namespace mcnr {

// A frame is two OpenEXR files (docs/exr-layout.md):
// - frame_NNNN.exr, for compositors: R G B A, the fields (albedo.R ... spot.B), N.X N.Y N.Z, Z
//   (kBackgroundDepth on the background), IndexOB.X (the object id as a float) and the
//   Cryptomatte layer CryptoObject00.R/G/B/A with its manifest; half or float colour;
// - frame_NNNN.mcnr.exr, the denoiser's bookkeeping: id, occluders.0-3, mirrored.0-3, lights
//   (uint32), then any extra channels (a reference's spp and variance, the denoised frame's
//   acceptance counts).
std::vector<std::string> frameChannelNames();
std::vector<std::string> bookkeepingChannelNames();
// frame_NNNN.exr -> frame_NNNN.mcnr.exr
std::string bookkeepingPath(const std::string& framePath);

// The depth written where no object was hit (the Frame holds +inf there): Cycles' value, finite
// so that difference tools and compositors do not meet inf. Read back as +inf.
inline constexpr float kBackgroundDepth = 1e10f;
// The largest finite half: colour written as half is clamped to +-kHalfMax rather than
// overflow to inf.
inline constexpr float kHalfMax = 65504.0f;

enum class ColourDepth { Half, Float };

// String attributes of a frame file, each stored as mcnr:NAME: what `mcnr run`'s metrics need
// of a frame written by another process (rays, seconds; see run_summary.h).
using FileAttributes = std::map<std::string, std::string>;
// The attributes that record what a frame cost: the rays traced and the seconds taken (for the
// metrics of a later process; see run_summary.h).
FileAttributes costAttributes(uint64_t rays, double seconds);

// What a frame's files say about themselves besides the Frame's pixels.
struct ExrHeader {
    ColourDepth colour = ColourDepth::Float;  // R G B A and the fields; the rest is always float
    std::string renderKey;                 // see renderKey in render_options.h; empty: not written
    std::string scene;                     // the scene file
    std::vector<std::string> objectNames;  // index = object id - 1, for the Cryptomatte manifest
    std::optional<glm::vec3> background;   // the scene's background radiance
    int samplesPerPixel = 0;               // 0: the mean of sampleCount, or not written
    double renderSeconds = -1.0;           // < 0: not written
    FileAttributes attributes;             // written as mcnr:NAME in the frame file
};
// The header of a frame rendered by `renderer`: the scene, names and spp, with the render key
// the caller computed (renderKey reads the scene's files, so it is not redone per file).
ExrHeader exrHeaderFor(const Renderer& renderer, std::string renderKey, ColourDepth colour,
                       double renderSeconds = -1.0);

// The values of a run of pixels, [first, first + words.size()), as 4-byte words: a uint32, or a
// float's bits. Files are written a band of rows at a time, so no channel is copied whole.
using ChannelFill = std::function<void(size_t first, std::span<uint32_t> words)>;

// An extra per-pixel channel of the bookkeeping file (the denoiser's acceptance counts), uint32.
struct ExtraChannel {
    std::string name;
    ChannelFill fill;
    bool isFloat = false;  // the words are a float's bits, written as a float channel
};

// A frame with sample counts (a reference) also gets an `spp` channel, and one with a beauty
// variance `variance.R`, `variance.G`, `variance.B` (float), in the bookkeeping file.
void writeFrameExr(const std::string& path, const Frame& frame, const ExrHeader& header = {},
                   std::vector<ExtraChannel> extra = {});
// The mcnr:render_key of a frame; empty when either file is missing, unreadable, has none or
// they differ.
std::string readRenderKey(const std::string& path);
// Every mcnr:NAME string attribute of a frame file (the render key as render_key), header only;
// empty when the file is missing or unreadable.
FileAttributes readFileAttributes(const std::string& path);

// Frame `frame` of the renderer's scene: read from DIR/frame_NNNN.exr when that file's
// render key matches (the same scene, settings and seed), else rendered and written there
// (the EXR with its key, its cost and `attributes`, and the PNG). An empty `dir` only renders.
// `reused` says which.
Frame reuseOrRender(Renderer& renderer, int frame, const std::string& dir, bool& reused,
                    FrameStats* stats = nullptr, const TileProgress& progress = {},
                    FileAttributes attributes = {});
// Reads both files back (transforms are not in them: see readSequence): the Frame that was
// written, bit for bit when its colour was written as float. Throws std::runtime_error naming
// the file and the missing channel.
Frame readFrameExr(const std::string& path);

void writeBeautyPng(const std::string& path, const Frame& frame);
// An 8-bit PNG of `channels` interleaved channels, written atomically.
void writePng(const std::string& path, int width, int height, int channels,
              const std::vector<uint8_t>& pixels);

// A denoised frame: the frame's channels plus, per field in the bookkeeping file,
// <field>.accepted, <field>.dropped.id, <field>.dropped.offscreen, <field>.dropped.sv,
// <field>.dropped.unpredictable.
void writeDenoisedExr(const std::string& path, const DenoisedFrame& frame,
                      const ExrHeader& header = {});
std::vector<std::string> acceptanceChannelNames();

// The accepted counts as a strip of grey panels, one per field (albedo | emission | shadow |
// reflection | spot); white = all `window` frames averaged, black = none.
void writeAcceptancePng(const std::string& path, const DenoisedFrame& frame, int window);

// Checks that a frame's two files have every channel readFrameExr needs, without reading their
// pixels, and returns the size.
glm::ivec2 checkFrameExr(const std::string& path);

// DIR/frame_NNNN.exr and .png
std::string framePath(const std::string& dir, int frame, const char* extension);

struct Sequence {
    std::string scene;
    int width = 0, height = 0;
    float framesPerSecond = 30.0f;
    std::vector<std::string> objectNames;  // index = object id - 1
    std::vector<std::string> lightNames;
    std::vector<FrameTransforms> frames;  // every frame of the scene, rendered or not
    // Per frame, the render key its noisy EXR carries (renderKey in render_options.h); empty
    // in files written before there were keys.
    std::vector<std::string> renderKeys;
};

// Every frame's transforms and the names, as a renderer of the scene sees them.
Sequence sequenceOf(const Renderer& renderer);

void writeSequence(const std::string& path, const Sequence& sequence);
Sequence readSequence(const std::string& path);

// The header of a frame denoised from files: sequence.json's scene and object names.
ExrHeader exrHeaderFor(const Sequence& sequence, ColourDepth colour);

// Writes `path` through a temporary file in the same folder, renamed when `write` returns.
void writeAtomically(const std::string& path, const std::function<void(const std::string&)>& write);
// `text` as the file `path`, atomically; throws std::runtime_error when it cannot be written.
void writeTextFile(const std::string& path, const std::string& text);

}  // namespace mcnr
