#pragma once

#include <CLI/CLI.hpp>

namespace mcnr {
// `mcnr bench`: the spp sweep of brute force against mcnr (tools/bench.h).
void addBenchCommand(CLI::App& app, int& exitCode);
}  // namespace mcnr
