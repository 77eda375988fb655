// The commands' output folder: made (with its parents) once everything else has been checked,
// or one InputError line naming it and why (a path through a file, a read-only disk), instead
// of a raw filesystem exception with exit status 1.
#pragma once

#include <string>

namespace mcnr {

void createOutputFolder(const std::string& path);

}  // namespace mcnr
