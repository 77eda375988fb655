#include "cryptomatte.h"

#include <bit>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>

namespace mcnr {

uint32_t murmurHash3_32(std::string_view key, uint32_t seed) {
    const auto* data = reinterpret_cast<const uint8_t*>(key.data());
    const size_t len = key.size();
    constexpr uint32_t c1 = 0xcc9e2d51, c2 = 0x1b873593;
    auto mix = [](uint32_t k) { return std::rotl(k * c1, 15) * c2; };
    uint32_t h = seed;
    const size_t blocks = len / 4;
    for (size_t i = 0; i < blocks; ++i) {
        uint32_t k;
        std::memcpy(&k, data + 4 * i, 4);  // little-endian, as on x86
        h = std::rotl(h ^ mix(k), 13) * 5 + 0xe6546b64;
    }
    const uint8_t* tail = data + 4 * blocks;
    uint32_t k = 0;
    switch (len & 3) {
        case 3:
            k ^= uint32_t(tail[2]) << 16;
            [[fallthrough]];
        case 2:
            k ^= uint32_t(tail[1]) << 8;
            [[fallthrough]];
        case 1:
            h ^= mix(k ^ tail[0]);
    }
    h ^= uint32_t(len);
    h ^= h >> 16;
    h *= 0x85ebca6b;
    h ^= h >> 13;
    h *= 0xc2b2ae35;
    h ^= h >> 16;
    return h;
}

uint32_t cryptomatteHashBits(std::string_view name) {
    uint32_t h = murmurHash3_32(name);
    const uint32_t exponent = (h >> 23) & 0xff;
    if (exponent == 0 || exponent == 0xff) h ^= 1u << 23;
    return h;
}

float cryptomatteId(std::string_view name) {
    return std::bit_cast<float>(cryptomatteHashBits(name));
}

namespace {
std::string hex8(uint32_t bits) {
    char s[9];
    std::snprintf(s, sizeof s, "%08x", bits);
    return s;
}
}  // namespace

std::string cryptomatteKey(std::string_view layerName) {
    return hex8(cryptomatteHashBits(layerName)).substr(0, 7);
}

std::string cryptomatteManifest(const std::vector<std::string>& names) {
    nlohmann::ordered_json m = nlohmann::ordered_json::object();
    for (const std::string& n : names) m[n] = hex8(cryptomatteHashBits(n));
    return m.dump();
}

}  // namespace mcnr
