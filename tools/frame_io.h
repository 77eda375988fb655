// Frames as files: one multi-channel OpenEXR per frame through OpenImageIO (flat dotted
// channel names, as Mitsuba 3 writes them), a tone-mapped PNG of the beauty, and
// sequence.json with every frame's transforms. Files are written under a temporary name
// and renamed when complete.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "denoise/denoiser.h"
#include "denoise/frame.h"
#include "renderer/integrator.h"
#include "renderer/scene.h"

namespace mcnr {

// The EXR's channels, in the order written: R G B, albedo.R ... spot.B, id, Z, N.X N.Y N.Z,
// then the predictability record: occluders.0-3, mirrored.0-3, lights.
std::vector<std::string> frameChannelNames();

// Extra per-pixel integer channels (the denoiser's acceptance counts), written as uint32.
struct ExtraChannel {
    std::string name;
    std::vector<uint32_t> values;
    bool isFloat = false;  // the values are a float's bits, written as a float channel
};

// String attributes of a frame file, each stored as mcnr:NAME: what `mcnr run`'s metrics need
// of a frame written by another process (rays, seconds; see run_summary.h).
using FileAttributes = std::map<std::string, std::string>;
// The attributes that record what a frame cost: the rays traced and the seconds taken (for the
// metrics of a later process; see run_summary.h).
FileAttributes costAttributes(uint64_t rays, double seconds);

// A frame with sample counts (a reference) also gets an `spp` channel, and one with a beauty
// variance `variance.R`, `variance.G`, `variance.B` (float). A non-empty renderKey
// (see renderKey in render_options.h) is stored as the attribute mcnr:render_key.
void writeFrameExr(const std::string& path, const Frame& frame,
                   std::vector<ExtraChannel> extra = {}, const std::string& renderKey = {},
                   const FileAttributes& attributes = {});
// The mcnr:render_key of an EXR; empty when the file is missing, unreadable or has none.
std::string readRenderKey(const std::string& path);
// Every mcnr:NAME string attribute of an EXR (the render key as render_key), header only; empty
// when the file is missing or unreadable.
FileAttributes readFileAttributes(const std::string& path);

// Frame `frame` of the renderer's scene: read from DIR/frame_NNNN.exr when that file's
// render key matches (the same scene, settings and seed), else rendered and written there
// (the EXR with its key, its cost and `attributes`, and the PNG). An empty `dir` only renders.
// `reused` says which.
Frame reuseOrRender(Renderer& renderer, int frame, const std::string& dir, bool& reused,
                    FrameStats* stats = nullptr, const TileProgress& progress = {},
                    FileAttributes attributes = {});
// Reads every channel back (transforms are not in the EXR: see readSequence). Throws
// std::runtime_error naming the file and the missing channel.
Frame readFrameExr(const std::string& path);

void writeBeautyPng(const std::string& path, const Frame& frame);
// An 8-bit PNG of `channels` interleaved channels, written atomically.
void writePng(const std::string& path, int width, int height, int channels,
              const std::vector<uint8_t>& pixels);

// A denoised frame: the frame's channels plus, per field, <field>.accepted,
// <field>.dropped.id, <field>.dropped.offscreen, <field>.dropped.sv, <field>.dropped.unpredictable.
void writeDenoisedExr(const std::string& path, const DenoisedFrame& frame,
                      const std::string& renderKey = {});
std::vector<std::string> acceptanceChannelNames();

// The accepted counts as a strip of grey panels, one per field (albedo | emission | shadow |
// reflection | spot); white = all `window` frames averaged, black = none.
void writeAcceptancePng(const std::string& path, const DenoisedFrame& frame, int window);

// Checks that an EXR has every channel readFrameExr needs, without reading its pixels, and
// returns its size.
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

// Writes `path` through a temporary file in the same folder, renamed when `write` returns.
void writeAtomically(const std::string& path, const std::function<void(const std::string&)>& write);
// `text` as the file `path`, atomically; throws std::runtime_error when it cannot be written.
void writeTextFile(const std::string& path, const std::string& text);

}  // namespace mcnr
