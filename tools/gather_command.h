#pragma once

#include <CLI/CLI.hpp>

namespace mcnr {
// `mcnr gather -o OUT CHUNK...`: the frames of several `mcnr run --frames A-B` folders in one,
// with metrics.csv, the MP4 and report.html over them all.
void addGatherCommand(CLI::App& app, int& exitCode);
}  // namespace mcnr
