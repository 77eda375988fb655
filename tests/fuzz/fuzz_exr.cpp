// The EXR frame reader on arbitrary bytes: a frame or one std::exception (what `denoise` and
// `compare` turn into exit status 2), nothing else.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>

#include "tools/frame_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    // readFrameExr takes a path, as the commands call it: the bytes go to a file of this
    // process's own.
    static const std::string path = "/tmp/mcnr_fuzz_" + std::to_string(getpid()) + ".exr";
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return 0;
    std::fwrite(data, 1, size, f);
    std::fclose(f);
    try {
        mcnr::checkFrameExr(path);
        mcnr::readFrameExr(path);
    } catch (const std::exception&) {
    }
    return 0;
}
