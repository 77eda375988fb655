// What --resume needs: the key of every file a run writes for a frame (what its pixels depend
// on), and whether a frame's files are complete. Files are renamed into place when written, so
// one that exists is whole; a run killed between a frame's files leaves that frame incomplete.
#pragma once

#include <string>

#include "denoise/options.h"
#include "denoise/supersample.h"
#include "renderer/scene.h"

namespace mcnr {

struct RunFrameKeys {
    std::string noisy;     // renderKey: the scene, its settings and the frame
    std::string denoised;  // + the denoiser's options (the window is whole: see chunk.h)
    std::string final;     // + the supersampling options
};

// Empty keys when the scene has no file (nothing is then ever complete).
RunFrameKeys runFrameKeys(const Scene& scene, int frame, const DenoiseOptions& denoise,
                          const SupersampleOptions& supersample);

// DIR/frame_NNNN.exr carries `key` as its mcnr:render_key and DIR/frame_NNNN.png exists.
bool frameComplete(const std::string& dir, int frame, const std::string& key);

}  // namespace mcnr
