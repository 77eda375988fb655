// The spatial stage written plainly (one field and one pixel at a time), as the reference the
// vectorised denoise/spatial_filter.cpp is tested against.
#pragma once

#include "denoise/denoiser.h"
#include "denoise/spatial_filter.h"

namespace mcnr::reference {

void filterSpatially(const Frame& noisy, DenoisedFrame& out, int window,
                     const SpatialFilterOptions& options);

}  // namespace mcnr::reference
