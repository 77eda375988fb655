// The integrator: fills a Frame with the separated illumination fields (docs/algorithm.md §1),
// the transformation numbers, depth and normals, and what the denoiser needs to decide
// rbm-predictability (occluders, objects seen in mirrors, lights that lit the surface).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "denoise/frame.h"
#include "renderer/camera.h"
#include "renderer/embree_scene.h"
#include "renderer/sampler.h"
#include "renderer/scene.h"

namespace mcnr {

struct FrameStats {
    uint64_t intersectRays = 0;
    uint64_t occlusionRays = 0;
    uint64_t nanSamples = 0;       // non-finite samples, dropped
    uint64_t overflowSamples = 0;  // finite ones that would take a pixel's sum to inf, dropped
    double seconds = 0.0;
    struct {
        int x = -1, y = -1, sample = -1;
    } firstNonFinite;  // the first in tile order (a non-finite one if there is one), to
                       // replay alone (Renderer::replaySample)
    uint64_t rays() const { return intersectRays + occlusionRays; }
};

// One camera sample's values, as replaySample computes them.
struct SampleValues {
    glm::vec3 beauty{0.0f};
    std::array<glm::vec3, kFieldCount> fields{};
};

// Every ray a frame cast, per tile, for replaying them through Embree without shading.
struct RayRecording {
    std::vector<RayLog> tiles;
};

// Called after each tile with (tiles done, tiles in the frame), from any thread.
using TileProgress = std::function<void(int, int)>;

class Renderer {
  public:
    static constexpr int kTileSize = 16;

    explicit Renderer(Scene scene);
    ~Renderer();

    const Scene& scene() const { return scene_; }

    Frame renderFrame(int frame, FrameStats* stats = nullptr, const TileProgress& progress = {},
                      RayRecording* recording = nullptr);
    // The same into an existing frame, reusing its buffers when the size matches (every pixel
    // of every buffer is overwritten).
    void renderFrame(int frame, Frame& out, FrameStats* stats = nullptr,
                     const TileProgress& progress = {}, RayRecording* recording = nullptr);

    // More camera samples for chosen pixels of a frame: extraSamples[p] samples with indices
    // firstSample, firstSample + 1, ... (pass the base spp so they are independent of the
    // base render's). Returns their means at the pixels that took any.
    ExtraSamples supersample(int frame, const std::vector<uint32_t>& extraSamples,
                             uint32_t firstSample, FrameStats* stats = nullptr);

    // Camera sample `sample` of pixel (x, y) of a frame alone, as the renders take it (the
    // same sampler state): to look at one sample a render reported as non-finite.
    SampleValues replaySample(int frame, int x, int y, uint32_t sample);

    // The matrices eq. 3 needs for a frame (no rendering).
    FrameTransforms transforms(int frame) const;
    CameraFrame camera(int frame) const;

    // The Embree scene as set for the last frame rendered (for the ray-cast benchmark).
    const EmbreeScene& embree() const { return *embree_; }

    struct FieldSample;
    struct Context;
    struct PixelSamples;  // the running sums of one pixel's camera samples
    struct NanReport {
        uint64_t count = 0, overflows = 0;
        struct {
            int x = 0, y = 0, sample = 0;
        } first;
    };

  private:
    // albedo: the reflectance at the hit when it is already known (nullptr: found here).
    FieldSample shade(const Context& ctx, const Ray& ray, const Hit& hit, const glm::vec3* albedo,
                      Sampler& sampler, int depth, IdSet* occluders, IdSet& mirrored,
                      uint32_t* lightMask, RayStats& stats) const;
    // The fields of a camera ray that found `hit` (the background or a surface to shade).
    FieldSample trace(const Context& ctx, const Ray& ray, const Hit& hit, const glm::vec3* albedo,
                      Sampler& sampler, IdSet* occluders, IdSet& mirrored, uint32_t* lightMask,
                      RayStats& stats) const;
    // Sets the Embree scene to a frame's time and gathers what stays fixed while it renders.
    Context setFrame(int frame);
    void renderTile(const Context& ctx, int tile, Frame& out, RayStats& stats,
                    NanReport& nans) const;
    // The wood's colour at those hits that are on wooden objects, found together (an object at
    // a time): known[i] says whether albedo[i] was set.
    void woodAtHits(std::span<const Ray> rays, std::span<const Hit> hits,
                    std::span<glm::vec3> albedo, std::span<bool> known) const;
    void addSample(const Context& ctx, int x, int y, uint32_t sample, PixelSamples& acc,
                   RayStats& stats, NanReport& nans) const;
    // The same with the sample's camera ray made and cast (its hit and maybe the albedo there
    // known), and its sampler past the jitter.
    void addSample(const Context& ctx, int x, int y, uint32_t sample, const Ray& ray,
                   const Hit& hit, const glm::vec3* albedo, Sampler& sampler, PixelSamples& acc,
                   RayStats& stats, NanReport& nans) const;

    Scene scene_;
    std::unique_ptr<EmbreeDevice> device_;
    std::unique_ptr<EmbreeScene> embree_;
};

}  // namespace mcnr
