#include "memory.h"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "denoise/frame.h"
#include "tools/render_options.h"

namespace mcnr {

uint64_t availableMemoryBytes() {
    std::ifstream in("/proc/meminfo");
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream ls(line);
        std::string key;
        uint64_t kib = 0;
        if (ls >> key >> kib && key == "MemAvailable:") return kib * 1024;
    }
    const long pages = sysconf(_SC_AVPHYS_PAGES), pageSize = sysconf(_SC_PAGESIZE);
    return pages > 0 && pageSize > 0 ? uint64_t(pages) * uint64_t(pageSize) : UINT64_MAX;
}

uint64_t frameBytes(uint64_t pixels) {
    constexpr uint64_t perPixel = sizeof(glm::vec3) * (1 + kFieldCount + 1 + 1) +  // beauty,
                                                                                   // fields, N,
                                                                                   // variance
                                  sizeof(uint32_t) * 3 + sizeof(float) +  // id, mask, spp; Z
                                  sizeof(IdSet) * 2;
    return pixels * perPixel;
}

uint64_t exrWriteBytes(uint64_t width) {
    // The written channels plus the denoiser's acceptance channels, at most 4 bytes each.
    return width * kExrBandRows * 4 *
           (3 * (1 + kFieldCount) + 5 + 2 * IdSet::kCapacity + 1 + 4 + 6 * kFieldCount);
}

std::string formatBytes(uint64_t bytes) {
    char text[32];
    if (bytes >= (uint64_t(1) << 30))
        std::snprintf(text, sizeof text, "%.1f GiB", double(bytes) / double(uint64_t(1) << 30));
    else
        std::snprintf(text, sizeof text, "%.0f MiB", double(bytes) / double(1 << 20));
    return text;
}

void checkMemory(uint64_t bytes, const std::string& what, const std::string& breakdown) {
    const uint64_t available = availableMemoryBytes();
    if (bytes > available)
        throw InputError(what + ": needs about " + formatBytes(bytes) + " (" + breakdown +
                         "), the machine has " + formatBytes(available) + " available");
}

}  // namespace mcnr
