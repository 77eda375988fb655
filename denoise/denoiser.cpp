#include "denoiser.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "denoise/motion.h"
#include "denoise/predict_detail.h"

namespace mcnr {

void DenoiseOptions::validate() const {
    if (window < 1 || window % 2 == 0 || window > 255)
        throw std::invalid_argument("--window: expected an odd number from 1 to 255, found " +
                                    std::to_string(window));
    if (!(kernelA < 0.0f) || kernelA < -3.0f)
        throw std::invalid_argument("--kernel-a: expected a in [-3, 0), found " +
                                    std::to_string(kernelA));
    if (!(svThreshold >= 1.0f))
        throw std::invalid_argument("--sv-threshold: expected a threshold >= 1, found " +
                                    std::to_string(svThreshold));
    if (!(shadow.ratio > 1.0f))
        throw std::invalid_argument("--shadow-ratio: expected a ratio > 1, found " +
                                    std::to_string(shadow.ratio));
    if (shadow.radius < 0 || shadow.radius > 16)
        throw std::invalid_argument("shadow filter radius: expected 0 to 16, found " +
                                    std::to_string(shadow.radius));
    if (!(maxFootprint >= 1.0f)) throw std::invalid_argument("max footprint: expected >= 1");
    if (!(shadow.guard >= 0.0f) || !std::isfinite(shadow.guard))
        throw std::invalid_argument("--shadow-guard: expected a value >= 0, found " +
                                    std::to_string(shadow.guard));
    if (!(blendThreshold >= 0.0f) || !std::isfinite(blendThreshold))
        throw std::invalid_argument("--blend-threshold: expected a number >= 0, found " +
                                    std::to_string(blendThreshold));
    if (!(depthTolerance > 0.0f) || !std::isfinite(depthTolerance))
        throw std::invalid_argument("--depth-tolerance: expected a fraction > 0, found " +
                                    std::to_string(depthTolerance));
    if (!(unwarpedTurnDegrees >= 0.0f) || !(unwarpedTurnDegrees <= 90.0f))
        throw std::invalid_argument("--unwarped-turn: expected degrees from 0 to 90, found " +
                                    std::to_string(unwarpedTurnDegrees));
    if (!(unwarpedMagnification >= 1.0f) || !(unwarpedMagnification <= 4.0f))
        throw std::invalid_argument(
            "--unwarped-magnification: expected a factor from 1 to 4, found " +
            std::to_string(unwarpedMagnification));
    if (!(spotTurnDegrees >= 0.0f) || !(spotTurnDegrees <= 180.0f))
        throw std::invalid_argument("--spot-turn: expected degrees from 0 to 180, found " +
                                    std::to_string(spotTurnDegrees));
    spatial.validate();
}

Denoiser::Denoiser(const DenoiseOptions& options) : options_(options) {
    options_.validate();
}

void Denoiser::reset() {
    window_.clear();
    spareTaps_ = {};
    predictOnly_.clear();
    nextToEmit_ = 0;
    started_ = false;
}

std::vector<DenoisedFrame> Denoiser::push(Frame frame, bool denoise) {
    // The sequence so far, even when the window has emptied (a window of one frame).
    if (started_) {
        if (frame.index != lastIndex_ + 1)
            throw std::invalid_argument("denoiser: expected frame " +
                                        std::to_string(lastIndex_ + 1) + ", found frame " +
                                        std::to_string(frame.index));
        if (frame.width != width_ || frame.height != height_)
            throw std::invalid_argument("denoiser: frame " + std::to_string(frame.index) + " is " +
                                        std::to_string(frame.width) + "x" +
                                        std::to_string(frame.height) + ", the sequence is " +
                                        std::to_string(width_) + "x" + std::to_string(height_));
    } else {
        started_ = true;
        nextToEmit_ = frame.index;
        width_ = frame.width;
        height_ = frame.height;
    }
    lastIndex_ = frame.index;
    if (frame.transforms.width != frame.width || frame.transforms.height != frame.height)
        throw std::invalid_argument("denoiser: frame " + std::to_string(frame.index) +
                                    " has no transforms for its size");

    // Held compactly until its turn to be denoised comes (n/2 frames on).
    if (!denoise) predictOnly_.insert(frame.index);
    window_.push_back(prepareWaiting(std::move(frame), options_.shadow, std::move(spareTaps_)));
    spareTaps_ = {};

    std::vector<DenoisedFrame> out;
    emitReady(out, false);
    return out;
}

std::vector<DenoisedFrame> Denoiser::finish(size_t atMost) {
    std::vector<DenoisedFrame> out;
    emitReady(out, true, atMost);
    if (window_.empty() || nextToEmit_ > window_.back().frame.index) reset();
    return out;
}

size_t Denoiser::bytesHeld() const {
    size_t bytes = 0;
    for (const PreparedFrame& held : window_) bytes += heldBytes(held);
    return bytes;
}

namespace {
// What the denoised frame carries as rendered (ids, depth, normals, sets, ...), copied once the
// spatial stage is done, so that the stage does not hold two copies of it.
void passThrough(const PreparedFrame& held, DenoisedFrame& d) {
    std::vector<IdSet> occluders, mirrored;  // the window holds them interned
    tbb::parallel_invoke([&] { copyAllButShading(held.frame, d.frame); },
                         [&] { occluders = expandIdSets(held.occluders); },
                         [&] { mirrored = expandIdSets(held.mirrored); });
    d.frame.occluders = std::move(occluders);
    d.frame.mirrored = std::move(mirrored);
}
}  // namespace

void Denoiser::emitReady(std::vector<DenoisedFrame>& out, bool ending, size_t atMost) {
    const int half = options_.window / 2;
    while (out.size() < atMost && !window_.empty() && nextToEmit_ <= window_.back().frame.index &&
           (ending || window_.back().frame.index >= nextToEmit_ + half)) {
        const size_t current = size_t(nextToEmit_ - window_.front().frame.index);
        if (predictOnly_.erase(nextToEmit_)) {
            keepOnlyPredictorData(window_[current]);  // as a denoised frame leaves it
        } else {
            PreparedFrame& held = window_[current];
            makeCurrent(held);
            DenoisedFrame d = denoiseTemporally(current);  // its pairs' keys freed on return
            // Before the spatial stage, the denoiser's peak: what only the temporal stage
            // read, and the frames no later window holds (1080p: 0.1 GiB a predictor frame).
            releaseTemporalInputs(held);
            dropFramesBefore(std::min(nextToEmit_, firstNeededAfter(nextToEmit_)));
            filterSpatially(held.frame, d, options_.window, options_.spatial);
            tbb::parallel_invoke([&] { recomposeBeauty(held.frame, d); },
                                 [&] { passThrough(held, d); });
            d.noisy = takeRenderedPlanes(held);  // more than half its bytes
            out.push_back(std::move(d));
        }
        // Keep only what the next frame's window needs: O(n) frames however long the sequence.
        dropFramesBefore(firstNeededAfter(nextToEmit_));
        ++nextToEmit_;
    }
}

int Denoiser::firstNeededAfter(int emitted) const {
    return emitted + 1 - options_.window / 2;
}

void Denoiser::dropFramesBefore(int index) {
    while (!window_.empty() && window_.front().frame.index < index) {
        if (spareTaps_.empty()) spareTaps_ = std::move(window_.front().taps);
        window_.pop_front();
    }
}

DenoisedFrame Denoiser::denoiseTemporally(size_t current) const {
    const PreparedFrame& cur = window_[current];
    const Frame& f = cur.frame;
    const int w = f.width, h = f.height;
    const size_t n = f.pixelCount();
    const int half = options_.window / 2;

    // The predictor frames of the window, cut short at the ends of what is held.
    std::vector<detail::PairPredictor> predictors;
    const size_t first = current >= size_t(half) ? current - size_t(half) : 0;
    const size_t last = std::min(window_.size() - 1, current + size_t(half));
    for (size_t j = first; j <= last; ++j)
        if (j != current) predictors.emplace_back(cur, window_[j], options_.spotTurnDegrees);
    const CameraUnprojection camera(f.transforms);
    bool stillBackground = cur.constantBackground.has_value();
    for (const detail::PairPredictor& pair : predictors)
        stillBackground =
            stillBackground && pair.predictor->constantBackground == cur.constantBackground;

    // The output, allocated on all threads; the pixel loop writes every pixel of the fields and
    // the acceptance channels. What passes through as rendered comes after the spatial stage.
    DenoisedFrame out;
    out.frame.index = f.index;
    out.frame.width = w;
    out.frame.height = h;
    tbb::parallel_for(0, kFieldCount, [&](int k) {
        out.frame.fields[size_t(k)].resize(n);
        FieldAcceptance& acc = out.acceptance[size_t(k)];
        acc.accepted.resize(n);
        if (options_.dropReasons)
            for (auto* channel : {&acc.idMismatch, &acc.offscreen, &acc.singular, &acc.occluded,
                                  &acc.unpredictable})
                channel->resize(n);
    });

    // Tiles of 8x8: each pair's footprint of a tile (about 13x13 taps of 32 bytes) stays in L1
    // while the tile's pixels are predicted from it.
    constexpr int kTile = detail::kTileWidth;
    const int tilesX = (w + kTile - 1) / kTile, tilesY = (h + kTile - 1) / kTile;
    tbb::parallel_for(
        tbb::blocked_range<int>(0, tilesX * tilesY), [&](const tbb::blocked_range<int>& r) {
            for (int t = r.begin(); t != r.end(); ++t) {
                const int x0 = (t % tilesX) * kTile, y0 = (t / tilesX) * kTile;
                detail::filterTile(cur, predictors, camera, options_, stillBackground, x0, y0,
                                   std::min(x0 + kTile, w), std::min(y0 + kTile, h), out);
            }
        });
    return out;
}

void recomposeBeauty(const Frame& noisy, DenoisedFrame& out) {
    out.frame.beauty.resize(noisy.pixelCount());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, noisy.pixelCount(), 4096),
                      [&](const tbb::blocked_range<size_t>& r) {
                          std::array<glm::vec3, kFieldCount> before, after;
                          for (size_t p = r.begin(); p != r.end(); ++p) {
                              for (int k = 0; k < kFieldCount; ++k) {
                                  before[k] = noisy.fields[k][p];
                                  after[k] = out.frame.fields[k][p];
                              }
                              out.frame.beauty[p] = noisy.beauty[p] +
                                                    compose(after, noisy.ambient) -
                                                    compose(before, noisy.ambient);
                          }
                      });
}

}  // namespace mcnr
