#include "embree_scene.h"

#include <cstdio>
#include <cstdlib>
#include <map>
#include <stdexcept>
#include <string>

namespace mcnr {
namespace {

// Embree calls this from C code, so it must not throw; its errors are programming errors.
void errorCallback(void*, RTCError code, const char* message) {
    std::fprintf(stderr, "mcnr: internal Embree error %d: %s\n", int(code), message ? message : "");
    std::abort();
}

// The occlusion query's context carries out which object blocked each ray (by ray id).
struct OcclusionContext {
    RTCIntersectContext context;  // first member: Embree hands this pointer back to the filter
    uint32_t* blockers;
};

void recordOccluder(const RTCFilterFunctionNArguments* args) {
    // Accept the hit (valid stays -1) so the query ends at the first occluder found.
    auto* ctx = reinterpret_cast<OcclusionContext*>(args->context);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        ctx->blockers[RTCRayN_id(args->ray, args->N, i)] =
            RTCHitN_instID(args->hit, args->N, i, 0) + 1;
    }
}

RTCGeometry makeGeometry(RTCDevice device, const Shape& shape) {
    if (const auto* s = std::get_if<SphereShape>(&shape)) {
        RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
        auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
            g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), 1));
        v[0] = v[1] = v[2] = 0.0f;
        v[3] = s->radius;
        return g;
    }
    // Everything else is a triangle mesh in model space.
    std::vector<glm::vec3> p;
    std::vector<glm::uvec3> tri;
    auto addQuad = [&](glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d) {
        const uint32_t base = uint32_t(p.size());
        p.insert(p.end(), {a, b, c, d});
        tri.push_back({base, base + 1, base + 2});
        tri.push_back({base, base + 2, base + 3});
    };
    if (const auto* q = std::get_if<QuadShape>(&shape)) {
        const float x = 0.5f * q->size.x, z = 0.5f * q->size.y;
        addQuad({-x, 0, -z}, {-x, 0, z}, {x, 0, z}, {x, 0, -z});  // counter-clockwise seen from +y
    } else if (const auto* b = std::get_if<BoxShape>(&shape)) {
        const glm::vec3 h = 0.5f * b->size;
        // Each face counter-clockwise seen from outside.
        addQuad({-h.x, -h.y, h.z}, {h.x, -h.y, h.z}, {h.x, h.y, h.z}, {-h.x, h.y, h.z});      // +z
        addQuad({h.x, -h.y, -h.z}, {-h.x, -h.y, -h.z}, {-h.x, h.y, -h.z}, {h.x, h.y, -h.z});  // -z
        addQuad({h.x, -h.y, h.z}, {h.x, -h.y, -h.z}, {h.x, h.y, -h.z}, {h.x, h.y, h.z});      // +x
        addQuad({-h.x, -h.y, -h.z}, {-h.x, -h.y, h.z}, {-h.x, h.y, h.z}, {-h.x, h.y, -h.z});  // -x
        addQuad({-h.x, h.y, h.z}, {h.x, h.y, h.z}, {h.x, h.y, -h.z}, {-h.x, h.y, -h.z});      // +y
        addQuad({-h.x, -h.y, -h.z}, {h.x, -h.y, -h.z}, {h.x, -h.y, h.z}, {-h.x, -h.y, h.z});  // -y
    } else if (const auto* shared = std::get_if<SharedMeshShape>(&shape)) {
        p = shared->mesh->positions;
        tri = shared->mesh->triangles;
    } else {
        const auto& m = std::get<MeshShape>(shape);
        p = m.positions;
        tri = m.triangles;
    }
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), p.size()));
    for (size_t i = 0; i < p.size(); ++i) {
        v[3 * i] = p[i].x;
        v[3 * i + 1] = p[i].y;
        v[3 * i + 2] = p[i].z;
    }
    auto* idx = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), tri.size()));
    for (size_t i = 0; i < tri.size(); ++i) {
        idx[3 * i] = tri[i].x;
        idx[3 * i + 1] = tri[i].y;
        idx[3 * i + 2] = tri[i].z;
    }
    return g;
}

}  // namespace

EmbreeDevice::EmbreeDevice() : device_(rtcNewDevice(nullptr)) {
    if (!device_) throw std::runtime_error("Embree: cannot create a device");
    rtcSetDeviceErrorFunction(device_, errorCallback, nullptr);
}

EmbreeDevice::~EmbreeDevice() {
    rtcReleaseDevice(device_);
}

EmbreeScene::EmbreeScene(const EmbreeDevice& device, const Scene& scene)
    : scene_(scene), top_(device.get()) {
    const size_t n = scene.objects.size();
    model_.assign(n + 1, glm::mat4(1.0f));
    worldToObject_.assign(n + 1, glm::mat4(1.0f));
    normalToWorld_.assign(n + 1, glm::mat3(1.0f));
    objectScenes_.reserve(n);
    std::map<const TriangleMesh*, RTCScene> sharedScenes;  // built once, instanced many times
    for (size_t i = 0; i < n; ++i) {
        const Shape& shape = scene.objects[i].shape;
        const auto* shared = std::get_if<SharedMeshShape>(&shape);
        RTCScene instanced = shared ? sharedScenes[shared->mesh.get()] : nullptr;
        if (!instanced) {
            EmbreeSceneHandle& s = objectScenes_.emplace_back(device.get());
            RTCGeometry g = makeGeometry(device.get(), shape);
            rtcSetGeometryOccludedFilterFunction(g, recordOccluder);
            rtcCommitGeometry(g);
            rtcAttachGeometry(s.get(), g);
            rtcReleaseGeometry(g);
            rtcCommitScene(s.get());
            instanced = s.get();
            if (shared) sharedScenes[shared->mesh.get()] = instanced;
        }

        RTCGeometry inst = rtcNewGeometry(device.get(), RTC_GEOMETRY_TYPE_INSTANCE);
        rtcSetGeometryInstancedScene(inst, instanced);
        // Instance geomID i is object id i + 1.
        rtcAttachGeometryByID(top_.get(), inst, unsigned(i));
        rtcReleaseGeometry(inst);
        instances_.push_back(inst);
    }
    rtcSetSceneBuildQuality(top_.get(), RTC_BUILD_QUALITY_LOW);  // rebuilt every frame
    setTime(0.0f);
}

void EmbreeScene::setTime(float time) {
    for (size_t i = 0; i < instances_.size(); ++i) {
        const glm::mat4 m = scene_.objects[i].modelAt(time);
        model_[i + 1] = m;
        worldToObject_[i + 1] = glm::inverse(m);
        normalToWorld_[i + 1] = glm::transpose(glm::mat3(worldToObject_[i + 1]));
        rtcSetGeometryTransform(instances_[i], 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, &m[0][0]);
        rtcCommitGeometry(instances_[i]);
    }
    rtcCommitScene(top_.get());
}

Hit EmbreeScene::intersect(const Ray& ray, RayStats& stats) const {
    ++stats.intersectRays;
    if (stats.log) stats.log->intersect.push_back(ray);
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh;
    rh.ray.org_x = ray.origin.x;
    rh.ray.org_y = ray.origin.y;
    rh.ray.org_z = ray.origin.z;
    rh.ray.dir_x = ray.direction.x;
    rh.ray.dir_y = ray.direction.y;
    rh.ray.dir_z = ray.direction.z;
    rh.ray.tnear = ray.tnear;
    rh.ray.tfar = ray.tfar;
    rh.ray.time = 0.0f;
    rh.ray.mask = 0xffffffffu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(top_.get(), &context, &rh);
    Hit hit;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
    hit.objectId = rh.hit.instID[0] + 1;
    hit.t = rh.ray.tfar;
    hit.primitive = rh.hit.primID;
    hit.barycentric = {rh.hit.u, rh.hit.v};
    // Embree reports the normal of an instanced hit in model space; the inverse transpose
    // carries it to world space under any model matrix (non-uniform scale, shear).
    const glm::vec3 ng(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
    hit.normal = glm::normalize(normalToWorld_[hit.objectId] * ng);
    return hit;
}

void EmbreeScene::occluders(std::span<RTCRay> rays, std::span<uint32_t> blockers,
                            RayStats& stats) const {
    const size_t n = rays.size();
    stats.occlusionRays += n;
    if (stats.log) {
        for (const RTCRay& r : rays) stats.log->occlusion.push_back(toRay(r));
        stats.log->occlusionBatchEnds.push_back(uint32_t(stats.log->occlusion.size()));
    }
    for (size_t i = 0; i < n; ++i) {
        rays[i].id = unsigned(i);
        blockers[i] = 0;
    }
    OcclusionContext ctx;
    rtcInitIntersectContext(&ctx.context);
    ctx.context.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    ctx.blockers = blockers.data();
    rtcOccluded1M(top_.get(), &ctx.context, rays.data(), unsigned(n), sizeof(RTCRay));
}

}  // namespace mcnr
