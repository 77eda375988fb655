#include "chunk.h"

#include <algorithm>

namespace mcnr {

FrameRange windowOf(int frame, int window, int frameCount) {
    const int half = window / 2;
    return {std::max(0, frame - half), std::min(frameCount - 1, frame + half)};
}

std::vector<FrameRange> rangesToRender(const std::vector<int>& frames, int window, int frameCount) {
    std::vector<FrameRange> ranges;
    for (int f : frames) {
        const FrameRange w = windowOf(f, window, frameCount);
        if (!ranges.empty() && w.first <= ranges.back().last + 1)
            ranges.back().last = std::max(ranges.back().last, w.last);
        else
            ranges.push_back(w);
    }
    return ranges;
}

}  // namespace mcnr
