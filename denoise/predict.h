// One predictor sample (paper §3): where a current pixel's surface point lands in another
// frame of the window (eq. 3), the warped Keys kernel there (eq. 5-7) with the
// transformation-number test over every tap, a depth test, and the singular-value test
// (eq. 8-14). The window's frames are held prepared for it (PreparedFrame); the kernel's
// internals are in predict_detail.h.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "denoise/frame.h"
#include "denoise/options.h"

namespace mcnr {

// What the kernel reads of one predictor pixel, half a cache line: the five fields' 15 values
// as half floats (the shadow spatially filtered; denoise/half.h) and the pixel's depth as a
// bfloat16 (for the depth test, whose tolerance is 2% of the depth). A tap gives kTapFloats
// floats, the depth's slot as zero.
inline constexpr int kTapFloats = 16, kTapDepth = 15;
struct alignas(32) TapValues {
    std::array<uint16_t, kTapFloats> v{};
};

// Why a predictor sample was not made or not averaged.
enum class PredictStatus : uint8_t {
    Accepted,
    Offscreen,   // behind the eye, off screen, or no surface point
    Singular,    // the singular-value (sharpness) test
    IdMismatch,  // a kernel tap saw another transformation number, or a mixed pixel
    Occluded,    // a kernel tap's depth is not the predicted point's: another part in front
};

// A plane of id sets held as an index into the frame's distinct sets: neighbouring pixels
// mostly hold the same set (most of them none), so 4 bytes a pixel rather than 16.
struct IdSetPlane {
    std::vector<IdSet> sets;      // the distinct sets
    std::vector<uint32_t> index;  // per pixel, into sets
    const IdSet& operator[](size_t p) const { return sets[index[p]]; }
    size_t size() const { return index.size(); }
    size_t bytes() const {
        return sets.capacity() * sizeof(IdSet) + index.capacity() * sizeof(uint32_t);
    }
};
IdSetPlane internIdSets(const std::vector<IdSet>& plane);
std::vector<IdSet> expandIdSets(const IdSetPlane& plane);

// A frame as the window holds it: what its predictors read, prepared once. The tap arrays
// cover the frame padded by kApron pixels on every side, so that no kernel needs a border
// path: apron taps are cut off (weight zero, no test), as the kernel is at the image border.
struct PreparedFrame {
    static constexpr int kApron = 2;
    Frame frame;
    Image3 filteredShadow;
    int stride = 0;                // padded width
    std::vector<TapValues> taps;   // padded
    std::vector<uint32_t> tapIds;  // padded: the pixel's id, kUnusableId or kApronId
    // Per tap, padded (and 3 bytes more): what the plain 4x4 whose first tap it is may take
    // without testing each of its 16 taps (blockCode()).
    std::vector<uint8_t> blockCodes;
    // Per pixel, the shadow occluders of its same-id neighbourhood (the shadow filter's
    // footprint and one pixel more): a pixel whose few shadow rays missed a nearby moving
    // occluder must not count its shadow as predictable.
    IdSetPlane nearOccluders;
    IdSetPlane mirrored;  // Frame::mirrored, which predictions from the frame read
    // Frame::occluders, which only the denoised frame's output reads (nearOccluders is made
    // from it). Frame::occluders and Frame::mirrored are released for these.
    IdSetPlane occluders;
    // Per pixel and field, the variance of the pixel's value: the renderer's when it kept one
    // (2 spp or more), else estimated from the same-id 3x3 neighbourhood.
    std::array<std::vector<float>, kFieldCount> variance;
    // Every pure background pixel of the frame holds these fields (a constant background), so
    // such a pixel has no noise to average; empty if they differ or there is none.
    std::optional<std::array<glm::vec3, kFieldCount>> constantBackground;

    // A frame that waits in the window for its turn to be denoised (see prepareWaiting) keeps
    // here what it will need then and its taps cannot give back.
    struct Stowed {
        // Per pixel, the beauty and the shadow as rendered, as half floats (from kBeauty and
        // kShadow): the denoiser reads colour at half precision.
        static constexpr int kBeauty = 0, kShadow = 3;
        std::vector<std::array<uint16_t, 6>> beautyAndShadow;
        // The pixels whose taps are unusable (zeroed): their fields, filtered shadow and
        // beauty as rendered (at kFiltered and kUnusableBeauty), which no half may hold.
        static constexpr size_t kFiltered = kFieldCount, kUnusableBeauty = kFieldCount + 1;
        std::vector<uint32_t> unusablePixels;
        std::vector<std::array<glm::vec3, kFieldCount + 2>> unusableValues;
    };
    std::optional<Stowed> stowed;

    size_t tapIndex(int x, int y) const {
        return size_t(y + kApron) * size_t(stride) + size_t(x + kApron);
    }
};
// Ids that no point can match: a pixel with a non-finite field, and the apron.
inline constexpr uint32_t kUnusableId = 0x0ffffffeu, kApronId = 0x0fffffffu;

// Prepared and ready to be denoised: prepareWaiting, then makeCurrent. The fields, the beauty
// and the shadow as rendered come back rounded to half floats (a pixel whose colour a half
// cannot hold, or not finite, keeps its own): the denoiser reads colour at half precision,
// whichever way a frame reaches it, so that its pixels do not depend on the window's frame
// range.
PreparedFrame prepareFrame(Frame frame, const ShadowFilterOptions& shadow);
// Prepared as a frame that waits in the window: what only its own denoising reads and what the
// taps hold already is not held twice. The fields but the shadow are in the taps, and so is
// the filtered shadow; the beauty and the shadow as rendered are kept as half floats; the
// variances are made again from the taps. Predictions from it are the same
// as from prepareFrame's.
PreparedFrame prepareWaiting(Frame frame, const ShadowFilterOptions& shadow);
// The same, its taps in `recycled`'s buffer (a frame that left the window): the largest block
// a frame holds then stays where it was, rather than leaving a hole for shorter-lived planes to
// split and the next frame's taps to miss (docs/memory.md).
PreparedFrame prepareWaiting(Frame frame, const ShadowFilterOptions& shadow,
                             std::vector<TapValues> recycled);
// Gives a waiting frame back what its denoising reads, bit for bit as prepareFrame made it
// (a frame that is not waiting is left as it is).
void makeCurrent(PreparedFrame& held);

// Once a frame has been denoised it only predicts its neighbours: free what its own
// denoising read (the beauty, the fields, the normals, the depth, the variances, ...) and
// keep what a prediction from it reads (taps, tap ids, near occluders, the light mask, the
// mirrored sets, the coverage and the transforms). Predictions from it are unchanged.
void keepOnlyPredictorData(PreparedFrame& held);
// Frees what of a current frame only its temporal stage reads (the variances, the filtered
// shadow), so that the spatial stage, where the denoiser holds the most, does not carry them.
void releaseTemporalInputs(PreparedFrame& held);
// The same, but what supersampling reads of the frame as rendered (beauty, fields, ids,
// coverage, field variances, spp and ambient) is moved out to the frame returned.
Frame takeRenderedPlanes(PreparedFrame& held);
// The bytes a prepared frame holds in its planes (for tests and the memory figures).
size_t heldBytes(const PreparedFrame& held);

// Every pixel of `current` predicted from `predictor`, one prediction each (for tests and
// inspection): the status and, where accepted, the predicted fields.
struct PredictedFrame {
    std::vector<PredictStatus> status;
    std::array<Image3, kFieldCount> fields;
};
PredictedFrame predictFrame(const PreparedFrame& current, const PreparedFrame& predictor,
                            const DenoiseOptions& options);

}  // namespace mcnr
