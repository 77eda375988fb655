#pragma once

#include <CLI/CLI.hpp>

namespace mcnr {
// `mcnr reference`: adaptively supersampled reference frames, with a per-pixel `spp` channel.
void addReferenceCommand(CLI::App& app, int& exitCode);
}  // namespace mcnr
