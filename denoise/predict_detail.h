// The prediction kernel's internals, shared by predict.cpp, denoiser.cpp and the tests; not
// part of the library's interface. Stages per (pixel, predictor frame): place (eq. 3, J and
// the singular-value test), weights (the plain 4x4 or the warped kernel), the id, purity and
// depth tests per tap, accumulate.
#pragma once

#include <bit>
#include <cstdint>
#include <glm/glm.hpp>
#include <span>
#include <vector>

#include "denoise/denoiser.h"
#include "denoise/motion.h"
#include "denoise/options.h"
#include "denoise/predict.h"

namespace mcnr::detail {

// The surface point at a pixel centre and at its two pixel-length neighbours (s1, s2 of
// eq. 6) on the surface's tangent plane, in the current frame's world. The background is a
// direction (w = 0): only the camera's rotation moves it.
struct PixelPoint {
    bool valid = false;
    glm::vec4 X{0.0f}, X1{0.0f}, X2{0.0f};
};
PixelPoint pixelPoint(const PreparedFrame& current, const CameraUnprojection& camera, int x, int y);

// A tap key, per predictor pixel and frame pair: the pixel's id above four bits. Three say
// whether the lights that lit it, its shadow occluders and its mirrored objects move with it
// between the two frames; one that all its camera samples saw its centre's object (pure).
inline constexpr uint32_t kKeyShift = 4;
inline constexpr uint32_t kLightsMove = 1, kOccludersMove = 2, kMirroredMove = 4, kMoveBits = 7;
inline constexpr uint32_t kPure = 8;

// Predicting the current frame from one other frame of the window: the pair's motion and the
// tap keys, worked out once for the pair rather than per tap.
struct PairPredictor {
    const PreparedFrame* predictor = nullptr;
    PairMotion motion;
    std::vector<uint32_t> keys;  // padded like PreparedFrame::taps
    // Per id of the current frame, whether the eye and whether every light move with it.
    std::vector<uint8_t> eyeMoves, allLightsMove;
    // Per id: the eye and every light, seen from the object, turn by at most
    // DenoiseOptions::spotTurnDegrees between the two frames, so the highlights barely move
    // on its surface and its spot field may be averaged, guarded by the variance-aware blend.
    std::vector<uint8_t> spotNearlyStill;
    // Every object moves with the eye between the two frames: the view is the same, so a
    // mixed tap sees the same silhouette as the pixel and may be averaged (temporal
    // antialiasing); otherwise a pure pixel refuses mixed taps.
    bool sameView = false;

    PairPredictor(const PreparedFrame& current, const PreparedFrame& predictor,
                  float spotTurnDegrees = 0.0f);
};

// A 4x4 of a predictor frame's taps whose 16 taps have one id, light mask, occluder and mirror
// sets and purity (so one key in every pair) is coded 1 + the spread of their depths over the
// least, in units of kBlockSpreadUnit, rounded up; 255 where that is more than 253 units or
// the least depth is 0 (no depth, or not finite); 0 where the taps differ or reach the apron.
inline constexpr float kBlockSpreadUnit = 1.0f / 4096.0f;
inline constexpr uint8_t kMixedBlock = 0, kUnknownSpread = 255;
// The code of the 4x4 whose first tap is at `q` of a frame's padded taps (the tests read it
// from PreparedFrame::blockCodes).
uint8_t blockCode(const PreparedFrame& frame, size_t q);

// A tap's depth: its bfloat16 (half::bfloatFromFloat) as a float.
inline float tapDepth(const TapValues& t) {
    return std::bit_cast<float>(uint32_t(t.v[kTapDepth]) << 16);
}

struct Prediction {
    PredictStatus status = PredictStatus::Offscreen;
    alignas(64) float values[kTapFloats] = {};  // the fields' 15 floats; the 16th unused
    uint32_t moves = kMoveBits;                 // the move bits every counted tap had
};

// One prediction of the point of a pixel with id `id`; `pure` says whether the pixel's own
// samples all saw its centre's object (a pure pixel takes no mixed tap).
Prediction predict(const PixelPoint& point, uint32_t id, bool pure, const PairPredictor& pair,
                   const DenoiseOptions& options);

// The tiles' size: kTileWidth x kTileWidth pixels, but at the frame's right and bottom edges.
inline constexpr int kTileWidth = 8;

// The temporal filter over one tile of the current frame (x0 <= x < x1, y0 <= y < y1): every
// pair's prediction of every pixel, tile by tile and pair by pair so that a pair's footprint
// of the tile stays in cache, blended per field into the pixel's own value (paper §3, with the
// variance-aware weights of DenoiseOptions::blendThreshold). Writes the tile's fields (before
// any spatial stage) and acceptance channels into `out`. `stillBackground`: every frame of
// the window has the same constant background, so its pure pixels need no prediction.
void filterTile(const PreparedFrame& current, std::span<const PairPredictor> pairs,
                const CameraUnprojection& camera, const DenoiseOptions& options,
                bool stillBackground, int x0, int y0, int x1, int y1, DenoisedFrame& out);

// The tile kernel's prediction of every pixel of a tile (at most 8x8, row by row) from one
// pair, as filterTile makes them (for tests: the plain 4x4 is worked out for a tile's pixels
// together in vector lanes, not by predict()).
void predictTile(const PreparedFrame& current, const PairPredictor& pair,
                 const CameraUnprojection& camera, const DenoiseOptions& options, int x0, int y0,
                 int x1, int y1, std::span<Prediction> out);

}  // namespace mcnr::detail
