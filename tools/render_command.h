#pragma once

#include <CLI/CLI.hpp>

namespace mcnr {
// `mcnr render`: renders frames to DIR/frame_NNNN.exr/.png and DIR/sequence.json.
void addRenderCommand(CLI::App& app, int& exitCode);
}  // namespace mcnr
