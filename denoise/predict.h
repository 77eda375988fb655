// One predictor sample (paper §3): where a current pixel's surface point lands in another
// frame of the window (eq. 3), the warped Keys kernel there (eq. 5-7) with the
// transformation-number test over every tap, and the singular-value test (eq. 8-14).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "denoise/frame.h"
#include "denoise/motion.h"
#include "denoise/options.h"

namespace mcnr {

// The fields of one pixel packed so a kernel tap reads one cache line: albedo, emission,
// shadow (spatially filtered), reflection, spot, and a zero that pads them to 16 floats.
inline constexpr int kPackedFloats = 3 * kFieldCount;
static_assert(kPackedFloats == 15, "predict() sums the packed floats as one 16-float vector");
struct alignas(64) PackedFields {
    std::array<float, 16> v{};
    float operator[](int i) const { return v[size_t(i)]; }
    float& operator[](int i) { return v[size_t(i)]; }
};

// Per-pixel flags of a prepared frame: whether its id sets hold anything to test.
inline constexpr uint8_t kHasOccluders = 1, kHasMirrored = 2;

// Pixels with a non-finite field carry this tap id, so no kernel ever uses them.
inline constexpr uint32_t kUnusableId = 0xfffffffeu;

// A frame as the window holds it: what its predictors read is prepared once.
struct PreparedFrame {
    Frame frame;
    Image3 filteredShadow;
    std::vector<PackedFields> packed;
    std::vector<uint32_t> tapIds;   // the pixel's id, or kUnusableId
    std::vector<uint8_t> setFlags;  // kHasOccluders | kHasMirrored
};
PreparedFrame prepareFrame(Frame frame, const ShadowFilterOptions& shadow);

// The surface point at a pixel centre and at its two pixel-length neighbours (s1, s2 of
// eq. 6) on the surface's tangent plane, in the current frame's world. The background is a
// direction (w = 0): only the camera's rotation moves it.
struct PixelPoint {
    bool valid = false;
    glm::vec4 X{0.0f}, X1{0.0f}, X2{0.0f};
};
PixelPoint pixelPoint(const PreparedFrame& current, const CameraUnprojection& camera, int x, int y);

enum class PredictStatus : uint8_t { Accepted, Offscreen, Singular, IdMismatch };

// Per-tap bits of a predictor pixel q for one pair of frames, for a tap whose id test passed
// (the point's id is then q's id): the lights that lit q, its shadow occluders and the objects
// in its mirror all move with q's object between the two frames.
inline constexpr uint32_t kTapLightsMove = 1, kTapOccludersMove = 2, kTapMirroredMove = 4;
inline constexpr uint32_t kTapMoveBits = 7;
// A tap key: q's id above the three bits, so one load serves the id test and the bits. Pixels
// no point can match (unusable, or an id the pair does not know) carry this id part.
inline constexpr uint32_t kTapKeyShift = 3, kNoTapId = 0xffffffffu >> kTapKeyShift;
inline constexpr uint32_t tapKeyOf(uint32_t id) {
    return id << kTapKeyShift;
}

// Predicting the current frame from one other frame of the window: the pair's motion and the
// per-pixel tap keys above, worked out once for the pair rather than per kernel tap.
struct PairPredictor {
    const PreparedFrame* predictor = nullptr;
    PairMotion motion;
    // By predictor pixel, with kTapKeyPadding more at the end so a row of 8 taps may be read
    // past the last pixel (their weights are zero).
    static constexpr size_t kTapKeyPadding = 8;
    std::vector<uint32_t> tapKeys;

    PairPredictor(const PreparedFrame& current, const PreparedFrame& predictor);
};

// The pairs' world-to-screen maps by object id, a group of kPairLanes pairs at a time with one
// pair per vector lane, so sumPredictions() places a pixel in all of a group's frames at once.
inline constexpr size_t kPairLanes = 8;
struct PairLanes {
    struct Matrices {
        alignas(32) float screen[16][kPairLanes];  // [column * 4 + row][lane]
        uint32_t lanes = 0;                        // bit k: pair k of the group knows the id
    };
    size_t ids = 0;                  // ids known to any pair
    std::vector<Matrices> matrices;  // [group * ids + id]

    explicit PairLanes(std::span<const PairPredictor> pairs);
    const Matrices* find(size_t group, uint32_t id) const {
        return id < ids ? &matrices[group * ids + id] : nullptr;
    }
};

struct Prediction {
    PredictStatus status = PredictStatus::Offscreen;
    PackedFields values{};
    bool lightsMove =
        true;  // every tap's lights (those that lit the point in frame j) move with the object
    bool occludersMove = true;  // every tap's shadow occluders move with the object
    bool mirroredMove = true;   // every tap's mirrored objects move with the object
};

Prediction predict(const PixelPoint& point, uint32_t id, const PairPredictor& pair,
                   const DenoiseOptions& options);

// The temporal filter's sums at one pixel of the current frame (paper §3): every predictor
// of the window tried, and per field the pixel's own value (the shadow spatially filtered)
// plus the accepted predictions of the fields that are rbm-predictable from that frame
// (docs/algorithm.md §2), with the reasons the others were dropped.
struct PixelSums {
    std::array<glm::vec3, kFieldCount> sum{};
    std::array<int, kFieldCount> count{};          // values summed, the pixel's own included
    std::array<int, kFieldCount> unpredictable{};  // accepted, but the field moves otherwise
    int offscreen = 0, idMismatch = 0, singular = 0;
};
// Every pair's prediction of one pixel as sumPredictions() makes them, the pixel placed in up
// to kPairLanes frames at once on vector lanes; each equals predict()'s, bit for bit (tests).
// `lanes` is PairLanes(pairs); `out` has a Prediction per pair.
void predictPixel(const PreparedFrame& current, const PixelPoint& point, size_t pixel,
                  std::span<const PairPredictor> pairs, const PairLanes& lanes,
                  const DenoiseOptions& options, std::span<Prediction> out);

// `lanes` is PairLanes(pairs). With AVX-512 where the processor has it, otherwise
// sumPredictionsWithoutAvx512(), which gives the same bits (tests).
void sumPredictions(const PreparedFrame& current, const PixelPoint& point, size_t pixel,
                    std::span<const PairPredictor> pairs, const PairLanes& lanes,
                    const DenoiseOptions& options, PixelSums& out);
void sumPredictionsWithoutAvx512(const PreparedFrame& current, const PixelPoint& point,
                                 size_t pixel, std::span<const PairPredictor> pairs,
                                 const PairLanes& lanes, const DenoiseOptions& options,
                                 PixelSums& out);

// Every pixel of `current` predicted from `predictor` (for tests and inspection).
struct PredictedFrame {
    std::vector<PredictStatus> status;
    std::array<Image3, kFieldCount> fields;
};
PredictedFrame predictFrame(const PreparedFrame& current, const PreparedFrame& predictor,
                            const DenoiseOptions& options);

}  // namespace mcnr
