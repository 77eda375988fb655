#pragma once

#include <CLI/CLI.hpp>

namespace mcnr {
// `mcnr run`: render, denoise in process, supersample where prediction failed, render
// references, and measure.
void addRunCommand(CLI::App& app, int& exitCode);
}  // namespace mcnr
