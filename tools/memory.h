// Frames are large (about 10 MB at 320x243, 270 MB at 1920x1080) and short-lived. glibc hands
// such blocks back to the system on free and page-faults them in again on the next frame,
// which on a virtual machine costs more than the denoising. Keeping freed memory in the heap
// for reuse avoids that. Called once at the start of the executables.
//
// And before a command allocates its frames it checks that they fit: a scene of 100000x100000
// pixels is bad input (exit status 2, one line saying how much is needed), not a bad_alloc
// after sequence.json and empty folders were written.
#pragma once

#include <malloc.h>

#include <cstdint>
#include <string>

namespace mcnr {
inline void keepFreedMemory() {
    mallopt(M_MMAP_THRESHOLD, 1 << 30);  // large blocks from the heap, not fresh mappings
    mallopt(M_TRIM_THRESHOLD, -1);       // never give the heap's top back
    // One arena for every thread: a worker thread's own arena grows in 64 MB heaps, so a
    // 1080p plane (100-500 MB) allocated there was a fresh mapping again, page-faulted in and
    // unmapped on every frame. Measured at 1920x1080, n = 9, 2 threads: a denoiser push
    // 1399-1528 -> 1307-1312 ms (medians); `mcnr run` of 6 frames: denoise 19.7 -> 17.3 s,
    // peak resident 7.09 -> 6.62 GiB; at 320x243 no change (48.3-49.4 against 47.8-48.3 ms).
    mallopt(M_ARENA_MAX, 1);
}

// What the kernel says can be allocated without swapping: MemAvailable in /proc/meminfo
// (free memory plus reclaimable caches), else sysconf's available pages.
uint64_t availableMemoryBytes();

// EXRs are written a band of this many rows at a time (frame_io.cpp): a few of OpenEXR's
// blocks (16 scanlines for zip), so its threads compress them in parallel, and the band's
// interleaved copy stays small (about 30 MB at 1920 wide).
inline constexpr int kExrBandRows = 64;

// Bytes a Frame of this many pixels holds (every per-pixel vector, adaptive extras included),
// and what writing a frame of this width as an EXR adds (a band of rows interleaved).
uint64_t frameBytes(uint64_t pixels);
uint64_t exrWriteBytes(uint64_t width);

// Frames' worth held at once (in units of frameBytes): the denoiser's window of prepared
// frames (each a frame plus its filtered shadow and packed fields) and the frames being
// denoised and written. Measured: `render --denoise --window 5` at 640x480 peaks at 621 MiB
// resident (/usr/bin/time -v), the estimate is 665 MiB.
inline int denoiseFramesHeld(int window) {
    return 2 * window + 3;
}
// `mcnr run`'s pipeline: the window (its waiting and denoised frames compact, docs/memory.md),
// the frame being denoised, supersampled and written, the spatial stage's bands, and one frame
// per job queued for a writer thread (--write-queue) and the one being written. Measured at
// 1920x1080, n = 9, 12 frames, every folder written inline (session 20): 1.98 GiB resident,
// 7.1 frames of frameBytes; the estimate is 9. (With the writer thread and a queue of one it
// was 2.85 GiB.) The references and the summary come after it and hold fewer (five images).
inline int runFramesHeld(int window, int writeQueue) {
    return (3 * window + 1) / 5 + 4 + (writeQueue > 0 ? writeQueue + 1 : 0);
}

// Throws InputError "<what>: needs N GiB (...), the machine has M GiB available" when `bytes`
// exceed what is available.
void checkMemory(uint64_t bytes, const std::string& what, const std::string& breakdown);

// "1.5 GiB", "320 MiB"
std::string formatBytes(uint64_t bytes);
}  // namespace mcnr
