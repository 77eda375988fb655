#pragma once

#include <CLI/CLI.hpp>

#include "denoise/denoiser.h"

namespace mcnr {

// The denoiser's options on a command line (shared by `mcnr denoise` and `render --denoise`).
void addDenoiseOptions(CLI::App& app, DenoiseOptions& options);

// `mcnr denoise DIR -o OUT`: denoises what `mcnr render` wrote.
void addDenoiseCommand(CLI::App& app, int& exitCode);

}  // namespace mcnr
