// Counter-based sampling: every random number is a hash of (seed, frame, pixel, sample,
// dimension), as in pbrt-v4's per-pixel-sample seeding, so pixels do not depend on how the
// work is scheduled, how many threads there are or which frames are rendered.
#pragma once

#include <cstdint>
#include <glm/vec2.hpp>

namespace mcnr {

// SplitMix64's finaliser: a bijective mixer with full avalanche.
constexpr uint64_t mixBits(uint64_t v) {
    v ^= v >> 30;
    v *= 0xbf58476d1ce4e5b9ull;
    v ^= v >> 27;
    v *= 0x94d049bb133111ebull;
    v ^= v >> 31;
    return v;
}

constexpr uint64_t hashCombine(uint64_t h, uint64_t v) {
    return mixBits(h ^ (v + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2)));
}

class Sampler {
  public:
    // What the samplers of one frame share, hashed once.
    struct FrameKey {
        FrameKey(uint64_t seed, uint32_t frame) : key(hashCombine(mixBits(seed), frame)) {}
        uint64_t key;
    };

    Sampler(uint64_t seed, uint32_t frame, uint64_t pixel, uint32_t sampleIndex)
        : Sampler(FrameKey(seed, frame), pixel, sampleIndex) {}
    Sampler(FrameKey frame, uint64_t pixel, uint32_t sampleIndex)
        : key_(hashCombine(hashCombine(frame.key, pixel), sampleIndex)) {}

    // Uniform in [0, 1): 24 random bits, so the result is never rounded up to 1.
    float get1D() { return at(++dimension_); }
    glm::vec2 get2D() {
        const float u = get1D();
        return {u, get1D()};
    }
    uint32_t dimension() const { return dimension_; }

    // The number get1D returns for a dimension (the first is 1), without moving on: for loops
    // that draw many dimensions at once, then skip() them.
    float at(uint32_t dimension) const { return atScaled(kDimensionStep * dimension); }
    // The same for a dimension given as dimension * kDimensionStep (mod 2^64): loops over
    // consecutive dimensions then add kDimensionStep where at() would multiply.
    static constexpr uint64_t kDimensionStep = 0x632be59bd9b4e019ull;
    float atScaled(uint64_t scaledDimension) const {
        const uint64_t h = mixBits(key_ ^ scaledDimension);
        // Through int32 (exact: 24 bits), which vectorises where uint64 -> float does not.
        return float(int32_t(h >> 40)) * 0x1p-24f;
    }
    void skip(uint32_t dimensions) { dimension_ += dimensions; }

  private:
    uint64_t key_;
    uint32_t dimension_ = 0;
};

}  // namespace mcnr
