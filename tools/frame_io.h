// Frames as files: one multi-channel OpenEXR per frame through OpenImageIO (flat dotted
// channel names, as Mitsuba 3 writes them), a tone-mapped PNG of the beauty, and
// sequence.json with every frame's transforms. Files are written under a temporary name
// and renamed when complete.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "denoise/frame.h"
#include "renderer/scene.h"

namespace mcnr {

// The EXR's channels, in the order written: R G B, albedo.R ... spot.B, id, Z, N.X N.Y N.Z,
// then the predictability record: occluders.0-3, mirrored.0-3, lights.
std::vector<std::string> frameChannelNames();

void writeFrameExr(const std::string& path, const Frame& frame);
// Reads every channel back (transforms are not in the EXR: see readSequence). Throws
// std::runtime_error naming the file and the missing channel.
Frame readFrameExr(const std::string& path);

void writeBeautyPng(const std::string& path, const Frame& frame);

// DIR/frame_NNNN.exr and .png
std::string framePath(const std::string& dir, int frame, const char* extension);

struct Sequence {
    std::string scene;
    int width = 0, height = 0;
    float framesPerSecond = 30.0f;
    std::vector<std::string> objectNames;  // index = object id - 1
    std::vector<std::string> lightNames;
    std::vector<FrameTransforms> frames;   // every frame of the scene, rendered or not
};

void writeSequence(const std::string& path, const Sequence& sequence);
Sequence readSequence(const std::string& path);

// Writes `path` through a temporary file in the same folder, renamed when `write` returns.
void writeAtomically(const std::string& path, const std::function<void(const std::string&)>& write);

}  // namespace mcnr
