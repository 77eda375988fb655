// Frames are large (about 10 MB at 320x243, 270 MB at 1920x1080) and short-lived. glibc hands
// such blocks back to the system on free and page-faults them in again on the next frame,
// which on a virtual machine costs more than the denoising. Keeping freed memory in the heap
// for reuse avoids that. Called once at the start of the executables.
#pragma once

#include <malloc.h>

namespace mcnr {
inline void keepFreedMemory() {
    mallopt(M_MMAP_THRESHOLD, 1 << 30);  // large blocks from the heap, not fresh mappings
    mallopt(M_TRIM_THRESHOLD, -1);       // never give the heap's top back
}
}  // namespace mcnr
