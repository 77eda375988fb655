#pragma once

#include <CLI/CLI.hpp>

namespace mcnr {
// `mcnr compare A.exr B.exr`: SNR and PSNR of A against the reference B, per field, split into
// predictable and not predictable pixels when A carries the denoiser's acceptance channels.
void addCompareCommand(CLI::App& app, int& exitCode);
}  // namespace mcnr
