#pragma once

#include <CLI/CLI.hpp>

#include "denoise/denoiser.h"
#include "tools/frame_io.h"

namespace mcnr {

// The denoiser's options on a command line (shared by `mcnr denoise` and `render --denoise`).
void addDenoiseOptions(CLI::App& app, DenoiseOptions& options);
// --exr-colour half|float: how the colour of denoised and final frames is written.
void addColourDepthOption(CLI::App& app, ColourDepth& colour);

// `mcnr denoise DIR -o OUT`: denoises what `mcnr render` wrote.
void addDenoiseCommand(CLI::App& app, int& exitCode);

}  // namespace mcnr
