// Cryptomatte (Friedman and Jones, "Fully automatic ID mattes with support for motion blur and
// transparency", and Psyop's published specification): object names hashed with
// MurmurHash3_x86_32, the hash stored as the bits of a float32 id, and a JSON manifest from
// names to hashes in the EXR header.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace mcnr {

// MurmurHash3_x86_32 (Austin Appleby's reference) of the bytes of `key`.
uint32_t murmurHash3_32(std::string_view key, uint32_t seed = 0);

// The specification's uint32_to_float32: the hash with bit 23 flipped when its exponent bits
// are all 0 or all 1, so that the float it is reinterpreted as is neither denormal, inf nor NaN.
uint32_t cryptomatteHashBits(std::string_view name);
float cryptomatteId(std::string_view name);

// The 7 hex digits that name a layer's metadata: cryptomatte/<key>/name, /hash, /conversion,
// /manifest (the first 7 of the layer name's hash bits, as the reference implementations do).
std::string cryptomatteKey(std::string_view layerName);

// {"name":"8 hex digits of the hash bits",...}, names JSON-escaped.
std::string cryptomatteManifest(const std::vector<std::string>& names);

}  // namespace mcnr
