// What the denoiser's benchmarks share (mcnr_bench_denoise: bench_denoise.cpp and
// bench_push_floor.cpp).
#pragma once

#include <vector>

namespace mcnr::bench {

// Seconds per pixel of a render of paper-wood at the paper's sampling (320x243, frame 15),
// timed now on the threads the caller allows: what per_render divides by. This machine's speed
// drifts by up to 2x within minutes, and a ratio to a render timed moments before drifts far
// less than either.
double renderSecondsPerPixel();
// The median of `values` (reordered).
double medianOf(std::vector<double>& values);

}  // namespace mcnr::bench
