// The EXR frame reader on arbitrary bytes: a frame or one std::exception (what `denoise` and
// `compare` turn into exit status 2), nothing else.
// A frame is two files, frame_NNNN.exr and its bookkeeping frame_NNNN.mcnr.exr
// (docs/exr-layout.md). An input is the two concatenated (`cat frame_0001.exr
// frame_0001.mcnr.exr`, as the seeds in corpus/exr/ are), split where the OpenEXR magic number
// comes again; without a second one, the bookkeeping file is empty.
#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>

#include "tools/frame_io.h"

namespace {
bool writeFile(const std::string& path, const uint8_t* begin, const uint8_t* end) {
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return false;
    std::fwrite(begin, 1, size_t(end - begin), f);
    return std::fclose(f) == 0;
}
}  // namespace

// No worker threads in OpenImageIO or OpenEXR: the seeds' 4x3 frames gain nothing from them, and
// what an input allocates and frees then does not depend on their scheduling (with -detect_leaks=1,
// libFuzzer reruns an input that allocated more than it freed, and counts the rerun).
extern "C" int LLVMFuzzerInitialize(int*, char***) {
    OIIO::attribute("threads", 1);
    OIIO::attribute("exr_threads", -1);  // -1: OpenEXR's pool with no threads
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    // readFrameExr takes a path, as the commands call it: the bytes go to files of this
    // process's own, in memory where there is a tmpfs. In /tmp on this machine's disk each
    // input waited for its writes (5,000 voluntary context switches per 3,000 inputs, 130
    // inputs/s; 160 and 375/s in /dev/shm).
    static const std::string path =
        (std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : "/tmp") +
        ("/mcnr_fuzz_" + std::to_string(getpid()) + ".exr");
    static const std::string bookkeeping = mcnr::bookkeepingPath(path);
    static const int removeAtExit = std::atexit([] {
        std::remove(path.c_str());
        std::remove(bookkeeping.c_str());
    });
    (void)removeAtExit;
    static constexpr uint8_t kMagic[] = {0x76, 0x2f, 0x31, 0x01};
    const uint8_t* end = data + size;
    const uint8_t* split =
        std::search(data + std::min<size_t>(size, 1), end, std::begin(kMagic), std::end(kMagic));
    if (!writeFile(path, data, split) || !writeFile(bookkeeping, split, end)) return 0;
    try {
        mcnr::checkFrameExr(path);
        mcnr::readFrameExr(path);
    } catch (const std::exception&) {
    }
    return 0;
}
