// The frames a piece of a sequence needs. A denoised frame's window reaches n/2 frames to either
// side (clipped to the sequence), so a chunk A..B renders the halo around it as well and writes
// only A..B: its denoised and final frames are then those of one run over the whole sequence.
#pragma once

#include <vector>

#include "tools/render_options.h"

namespace mcnr {

// The frames whose noisy images frame `frame`'s window of `window` frames needs.
FrameRange windowOf(int frame, int window, int frameCount);

// What to push through the denoiser so that each of `frames` (sorted) gets its whole window:
// the windows, merged where they overlap or touch, in order.
std::vector<FrameRange> rangesToRender(const std::vector<int>& frames, int window, int frameCount);

}  // namespace mcnr
