// Embree 3 behind small RAII handles: one Embree scene per object (its own geometry in model
// space), or per shared mesh (glTF: one for all the objects that use it), instanced into a
// top-level scene whose instance transforms are set per frame.
#pragma once

#include <embree3/rtcore.h>

#include <cstdint>
#include <glm/glm.hpp>
#include <span>
#include <vector>

#include "renderer/scene.h"

namespace mcnr {

class EmbreeDevice {
  public:
    EmbreeDevice();
    ~EmbreeDevice();
    EmbreeDevice(const EmbreeDevice&) = delete;
    EmbreeDevice& operator=(const EmbreeDevice&) = delete;
    RTCDevice get() const { return device_; }

  private:
    RTCDevice device_;
};

class EmbreeSceneHandle {
  public:
    explicit EmbreeSceneHandle(RTCDevice device) : scene_(rtcNewScene(device)) {}
    ~EmbreeSceneHandle() {
        if (scene_) rtcReleaseScene(scene_);
    }
    EmbreeSceneHandle(EmbreeSceneHandle&& o) noexcept : scene_(o.scene_) { o.scene_ = nullptr; }
    EmbreeSceneHandle(const EmbreeSceneHandle&) = delete;
    EmbreeSceneHandle& operator=(const EmbreeSceneHandle&) = delete;
    RTCScene get() const { return scene_; }

  private:
    RTCScene scene_;
};

struct Ray {
    glm::vec3 origin;
    glm::vec3 direction;  // unit
    float tnear = 0.0f;
    float tfar = 1e30f;
};

struct Hit {
    uint32_t objectId = 0;  // 0: nothing hit
    float t = 0.0f;
    glm::vec3 normal{0.0f};  // unit world-space geometric normal (not flipped)
    uint32_t primitive = 0;  // the triangle hit, and the barycentrics of the hit in it
    glm::vec2 barycentric{0.0f};
};

// The Embree form of a ray, as EmbreeScene::occluders takes them (id and blocker are set there).
inline RTCRay toRTCRay(const Ray& ray) {
    RTCRay r;
    r.org_x = ray.origin.x;
    r.org_y = ray.origin.y;
    r.org_z = ray.origin.z;
    r.tnear = ray.tnear;
    r.dir_x = ray.direction.x;
    r.dir_y = ray.direction.y;
    r.dir_z = ray.direction.z;
    r.time = 0.0f;
    r.tfar = ray.tfar;
    r.mask = 0xffffffffu;
    r.id = 0;
    r.flags = 0;
    return r;
}

inline Ray toRay(const RTCRay& r) {
    return {{r.org_x, r.org_y, r.org_z}, {r.dir_x, r.dir_y, r.dir_z}, r.tnear, r.tfar};
}

// Every ray cast, in the calls that cast them: the benchmark replays them to measure the
// ray-cast floor.
struct RayLog {
    std::vector<Ray> intersect;
    std::vector<Ray> occlusion;
    std::vector<uint32_t> occlusionBatchEnds;  // occlusion[end_{i-1} .. end_i) went in one call
};

// Per-thread counters of the rays cast, and optionally the log of them.
struct RayStats {
    uint64_t intersectRays = 0;
    uint64_t occlusionRays = 0;
    RayLog* log = nullptr;
};

// The most shadow rays cast in one call.
inline constexpr int kMaxOcclusionBatch = 64;

class EmbreeScene {
  public:
    EmbreeScene(const EmbreeDevice& device, const Scene& scene);

    // Sets every instance transform for `time` and commits the top-level scene.
    void setTime(float time);

    const glm::mat4& model(uint32_t objectId) const { return model_[objectId]; }
    const glm::mat4& worldToObject(uint32_t objectId) const { return worldToObject_[objectId]; }

    Hit intersect(const Ray& ray, RayStats& stats) const;
    // For each segment the id of an object blocking it, or 0 when it is clear. Casts them
    // together (Embree's stream API: they share an origin, so they are coherent).
    // At most kMaxOcclusionBatch rays, given in Embree's form so that the caller writes each
    // once; they are used up (Embree sets the tfar of the blocked ones).
    void occluders(std::span<RTCRay> rays, std::span<uint32_t> blockers, RayStats& stats) const;

    RTCScene topLevel() const { return top_.get(); }

  private:
    const Scene& scene_;
    std::vector<EmbreeSceneHandle> objectScenes_;
    EmbreeSceneHandle top_;
    std::vector<RTCGeometry> instances_;            // owned by top_
    std::vector<glm::mat4> model_, worldToObject_;  // indexed by object id
    std::vector<glm::mat3> normalToWorld_;          // inverse transpose of model_
};

}  // namespace mcnr
