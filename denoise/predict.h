// One predictor sample (paper §3): where a current pixel's surface point lands in another
// frame of the window (eq. 3), the warped Keys kernel there (eq. 5-7) with the
// transformation-number test over every tap, and the singular-value test (eq. 8-14).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "denoise/frame.h"
#include "denoise/motion.h"
#include "denoise/options.h"

namespace mcnr {

// The fields of one pixel packed so a kernel tap reads one cache line: albedo, emission,
// shadow (spatially filtered), reflection, spot, and the id the tap is tested against.
inline constexpr int kPackedFloats = 3 * kFieldCount;
static_assert(kPackedFloats == 15, "predict() sums the packed floats as 3 x 4 + 3");
struct alignas(64) PackedFields {
    std::array<float, kPackedFloats> v{};
    uint32_t tapId = 0;  // the pixel's id, or kUnusableId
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
inline constexpr uint8_t kTapLightsMove = 1, kTapOccludersMove = 2, kTapMirroredMove = 4;

// Predicting the current frame from one other frame of the window: the pair's motion and the
// per-pixel bits above, worked out once for the pair rather than per kernel tap.
struct PairPredictor {
    const PreparedFrame* predictor = nullptr;
    PairMotion motion;
    std::vector<uint8_t>
        tapMoves;  // by predictor pixel: kTapLightsMove | kTapOccludersMove | kTapMirroredMove

    PairPredictor(const PreparedFrame& current, const PreparedFrame& predictor);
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

// Every pixel of `current` predicted from `predictor` (for tests and inspection).
struct PredictedFrame {
    std::vector<PredictStatus> status;
    std::array<Image3, kFieldCount> fields;
};
PredictedFrame predictFrame(const PreparedFrame& current, const PreparedFrame& predictor,
                            const DenoiseOptions& options);

}  // namespace mcnr
