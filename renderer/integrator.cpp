#include "integrator.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <stdexcept>

#include "renderer/lights.h"
#include "renderer/microfacet.h"
#include "renderer/sampler.h"
#include "renderer/texture.h"
#include "renderer/wood.h"

namespace mcnr {

struct Renderer::FieldSample {
    glm::vec3 albedo{0.0f}, emission{0.0f}, shadow{0.0f}, reflection{0.0f}, spot{0.0f};
    glm::vec3 beauty(const glm::vec3& ambient) const {
        return albedo * (ambient + shadow) + emission + reflection + spot;
    }
};

namespace {
FrameStats frameStats(uint64_t intersectRays, uint64_t occlusionRays,
                      std::span<const Renderer::NanReport> nans,
                      std::chrono::steady_clock::time_point start) {
    FrameStats stats;
    stats.intersectRays = intersectRays;
    stats.occlusionRays = occlusionRays;
    stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // The first non-finite sample in tile order; else the first that overflowed a sum.
    const Renderer::NanReport* first = nullptr;
    for (const Renderer::NanReport& r : nans) {
        if (r.count && (!first || !first->count)) first = &r;
        if (r.overflows && !first) first = &r;
        stats.nanSamples += r.count;
        stats.overflowSamples += r.overflows;
    }
    if (first) stats.firstNonFinite = {first->first.x, first->first.y, first->first.sample};
    return stats;
}

bool finite(const glm::vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Non-finite samples were dropped; say so once per pass, naming the first (pbrt style) and how
// to replay it.
void reportNonFinite(const char* pass, int frame, const FrameStats& stats) {
    if (!stats.nanSamples && !stats.overflowSamples) return;
    const auto& f = stats.firstNonFinite;
    std::fprintf(stderr,
                 "mcnr: frame %d%s: %llu non-finite samples dropped, and %llu that would take "
                 "their pixel's sum past float range; the first at pixel (%d, %d) sample %d: "
                 "replay it with --debug-sample %d,%d,%d,%d\n",
                 frame, pass, (unsigned long long)stats.nanSamples,
                 (unsigned long long)stats.overflowSamples, f.x, f.y, f.sample, frame, f.x, f.y,
                 f.sample);
}
}  // namespace

struct Renderer::PixelSamples {
    // The mean of the finite samples into entry i of a Frame or of ExtraSamples; a pixel with
    // none is black.
    template <class Out>
    void writeMean(Out& out, size_t i) const;
    // Coverage and, when kept, the fields' variances of the mean.
    void writeSpread(Frame& out, size_t pixel) const;
    FieldSample sum;
    glm::vec3 beauty{0.0f};
    IdSet occluders, mirrored;
    uint32_t lightMask = 0;
    int valid = 0;
    int hits = 0;                        // valid samples that hit an object, for the alpha
    double lumSum = 0.0, lumSum2 = 0.0;  // beauty luminance, for adaptive sampling
    glm::dvec3 beauty2{0.0};             // sum of squares, for the reference's variance
    uint32_t centreId = kBackgroundId;   // the object at the pixel centre
    int onCentreId = 0;                  // valid samples that saw that object
    bool fieldSquares = false;           // keep fieldSum2, for fieldVariance
    std::array<glm::vec3, kFieldCount> fieldSum2{};  // per field, the sum of squared samples
};

namespace {

// The frame's lights copied into lanes, kWidth to a block, so that loops over them vectorise.
struct LightLanes {
    static constexpr int kWidth = 16;
    int used = 0;  // lanes holding a light; the others are padding
    float centerX[kWidth]{}, centerY[kWidth]{}, centerZ[kWidth]{}, radius[kWidth]{};
    float radianceR[kWidth]{}, radianceG[kWidth]{}, radianceB[kWidth]{};

    WorldSphereLight at(int lane) const {
        return {{centerX[lane], centerY[lane], centerZ[lane]}, radius[lane], glm::vec3(0.0f)};
    }
};

std::vector<LightLanes> makeLightLanes(const std::vector<WorldSphereLight>& lights) {
    std::vector<LightLanes> blocks;
    for (const WorldSphereLight& light : lights) {
        if (blocks.empty() || blocks.back().used == LightLanes::kWidth) blocks.emplace_back();
        LightLanes& b = blocks.back();
        const int i = b.used++;
        b.centerX[i] = light.center.x;
        b.centerY[i] = light.center.y;
        b.centerZ[i] = light.center.z;
        b.radius[i] = light.radius;
        b.radianceR[i] = light.radiance.x;
        b.radianceG[i] = light.radiance.y;
        b.radianceB[i] = light.radiance.z;
    }
    return blocks;
}

// One light sample of every light of a block, drawn at a shading point.
struct SampleRow {
    static constexpr int kWidth = LightLanes::kWidth;
    float directionX[kWidth], directionY[kWidth], directionZ[kWidth];
    float tfar[kWidth];    // the shadow ray's, short of the light
    float cosine[kWidth];  // n . direction
    // What the sample adds to the shadow and spot fields when its shadow ray is clear.
    float shadowR[kWidth], shadowG[kWidth], shadowB[kWidth];
    float spotR[kWidth], spotG[kWidth], spotB[kWidth];
};

// Samples one block of lights at p (normal n): rows[s] gets sample s of every light. The same
// operations per sample, in the same order, as sampling each light in turn with SphereLightCone
// and Sampler::get2D, so the same bits, but with each light's cone built once and 16 lights at
// a time with AVX-512 (x86-64-v4, for its 64-bit multiply in the sampler's hash), 8 with AVX2
// (no FMA: the renderer is built with -ffp-contract=off, so products and sums stay separately
// rounded). `drawn` counts the samples drawn so far at this point (those of lit lights), which
// gives each sample its dimensions; lit[k] says whether light k is above the horizon and p
// outside it. The sampler and the spot's factors are copied so that the compiler knows the
// stores to `rows` leave them.
__attribute__((target_clones("arch=x86-64-v4", "avx2", "default"))) void sampleLights(
    const LightLanes& lanes, const glm::vec3& p, const glm::vec3& n, int samples,
    const CookTorrance* brdfOrNull, const glm::vec3 specular, const Sampler sampler,
    uint32_t& drawn, int32_t (&lit)[LightLanes::kWidth], SampleRow* __restrict rows) {
    constexpr int kWidth = LightLanes::kWidth;
    const float count = float(samples);
    SphereLightConeLanes<kWidth> cones;
    float weightR[kWidth], weightG[kWidth], weightB[kWidth];  // radiance * Omega / samples
    for (int k = 0; k < kWidth; ++k) {
        const WorldSphereLight light = lanes.at(k);
        const SphereLightCone cone(light, p);
        // Not && : no branches, so the loop vectorises.
        lit[k] = (int(!SphereLightCone::belowHorizon(light, p, n)) & int(cone.valid()) &
                  int(k < lanes.used))
                     ? -1
                     : 0;
        cones.set(k, cone);
        const float share = cone.solidAngle() / count;
        weightR[k] = lanes.radianceR[k] * share;
        weightG[k] = lanes.radianceG[k] * share;
        weightB[k] = lanes.radianceB[k] * share;
    }
    // Lit lights draw two dimensions a sample, light by light, as get2D would; the dimensions
    // are kept scaled for Sampler::atScaled (a few thousand at most: no uint32 wrap-around).
    constexpr uint64_t kStep = Sampler::kDimensionStep;
    uint64_t firstDimension[kWidth];
    for (int k = 0; k < kWidth; ++k) {
        firstDimension[k] = kStep * (sampler.dimension() + 2 * drawn + 1);
        if (lit[k]) drawn += uint32_t(samples);
    }
    for (int s = 0; s < samples; ++s) {
        SampleRow& row = rows[s];
        const uint64_t offset = kStep * uint64_t(2 * s);
        for (int k = 0; k < kWidth; ++k) {
            const SphereLightCone cone = cones.get(k);
            const uint64_t dimension = firstDimension[k] + offset;
            // Stratified over the cap's polar angle: still unbiased, less noise.
            glm::vec2 u(sampler.atScaled(dimension), sampler.atScaled(dimension + kStep));
            u.x = (float(s) + u.x) / count;
            const LightSample ls = cone.sample(u);
            row.directionX[k] = ls.direction.x;
            row.directionY[k] = ls.direction.y;
            row.directionZ[k] = ls.direction.z;
            row.tfar[k] = ls.distance * (1.0f - 1e-4f);
            const float cosine = glm::dot(n, ls.direction);
            row.cosine[k] = cosine;
            // E / pi: albedo * shadow is then the Lambertian radiance.
            const float lambert = cosine * float(1.0 / M_PI);
            row.shadowR[k] = weightR[k] * lambert;
            row.shadowG[k] = weightG[k] * lambert;
            row.shadowB[k] = weightB[k] * lambert;
        }
        if (!brdfOrNull) continue;
        const CookTorrance brdf = *brdfOrNull;
        for (int k = 0; k < kWidth; ++k) {
            const float cosine = row.cosine[k];
            const float spot =
                brdf(glm::vec3(row.directionX[k], row.directionY[k], row.directionZ[k])) * cosine;
            row.spotR[k] = weightR[k] * specular.x * spot;
            row.spotG[k] = weightG[k] * specular.y * spot;
            row.spotB[k] = weightB[k] * specular.z * spot;
        }
    }
}

}  // namespace

// What stays fixed while a frame renders.
struct Renderer::Context {
    int frame;
    CameraFrame camera;
    std::vector<LightLanes> lightLanes;
    Sampler::FrameKey samplerKey;
};

namespace {
// The camera rays of one row of a tile, a lane a pixel: through the pixel centres and through
// the first camera sample's jitter. Made in one loop that vectorises, with the operations of
// CameraFrame::generateRay and Sampler, so the same bits.
struct RowRays {
    static constexpr int kWidth = Renderer::kTileSize;
    float centreX[kWidth], centreY[kWidth], centreZ[kWidth];  // directions
    float firstX[kWidth], firstY[kWidth], firstZ[kWidth];

    static Ray ray(const CameraFrame& camera, float x, float y, float z) {
        return {camera.eye(), {x, y, z}, 0.0f, 1e30f};
    }
};

// The rays of pixels (x0 + i, y), i < kWidth (those past the image are not used).
__attribute__((target_clones("arch=x86-64-v4", "avx2", "default"))) void makeRowRays(
    const CameraFrame camera, Sampler::FrameKey samplerKey, int x0, int y,
    RowRays& __restrict out) {
    for (int i = 0; i < RowRays::kWidth; ++i) {
        const int x = x0 + i;
        const Ray centre = camera.generateRay(float(x) + 0.5f, float(y) + 0.5f);
        out.centreX[i] = centre.direction.x;
        out.centreY[i] = centre.direction.y;
        out.centreZ[i] = centre.direction.z;
        const Sampler sampler(samplerKey, size_t(y) * size_t(camera.width) + size_t(x), 0);
        // The jitter: get2D's first two dimensions.
        const Ray first = camera.generateRay(float(x) + sampler.at(1), float(y) + sampler.at(2));
        out.firstX[i] = first.direction.x;
        out.firstY[i] = first.direction.y;
        out.firstZ[i] = first.direction.z;
    }
}
}  // namespace

Renderer::Renderer(Scene scene)
    : scene_(std::move(scene)),
      device_(std::make_unique<EmbreeDevice>()),
      embree_(std::make_unique<EmbreeScene>(*device_, scene_)) {}

Renderer::~Renderer() = default;

CameraFrame Renderer::camera(int frame) const {
    return makeCameraFrame(scene_.camera, scene_.settings.width, scene_.settings.height,
                           scene_.timeOfFrame(frame));
}

FrameTransforms Renderer::transforms(int frame) const {
    const float time = scene_.timeOfFrame(frame);
    const CameraFrame cam = camera(frame);
    FrameTransforms t;
    t.width = cam.width;
    t.height = cam.height;
    t.view = cam.view;
    t.projection = cam.projection;
    t.model.push_back(glm::mat4(1.0f));
    for (const Object& o : scene_.objects) t.model.push_back(o.modelAt(time));
    for (size_t i = 0; i < scene_.objects.size(); ++i)
        if (scene_.objects[i].deforming) {
            t.deforming.resize(scene_.objects.size() + 1, 0);
            t.deforming[i + 1] = 1;
        }
    for (const SphereLight& l : scene_.lights) t.light.push_back(l.matrixAt(time));
    return t;
}

namespace {
// Offsets secondary rays off the surface they leave, scaled to the magnitude of the point.
glm::vec3 offsetOrigin(const glm::vec3& p, const glm::vec3& n) {
    const float scale =
        1e-4f * std::max(1.0f, std::max(std::fabs(p.x), std::max(std::fabs(p.y), std::fabs(p.z))));
    return p + n * scale;
}

// The albedo's texture factor at a hit: the base-colour texture at the hit's UV, interpolated
// from the triangle's vertices (1 where there is no texture or no UV).
glm::vec3 textureFactor(const Object& object, const Hit& hit) {
    const auto* shared = std::get_if<SharedMeshShape>(&object.shape);
    const Material& m = object.material;
    if (!m.baseColorTexture || m.hasWood || !shared || shared->mesh->texcoords.empty())
        return glm::vec3(1.0f);
    const TriangleMesh& mesh = *shared->mesh;
    const glm::uvec3 tri = mesh.triangles[hit.primitive];
    const glm::vec2 b = hit.barycentric;
    const glm::vec2 uv = (1.0f - b.x - b.y) * mesh.texcoords[tri.x] + b.x * mesh.texcoords[tri.y] +
                         b.y * mesh.texcoords[tri.z];
    return m.baseColorTexture->rgbAt(uv);
}
}  // namespace

Renderer::FieldSample Renderer::trace(const Context& ctx, const Ray& ray, const Hit& hit,
                                      const glm::vec3* albedo, Sampler& sampler, IdSet* occluders,
                                      IdSet& mirrored, uint32_t* lightMask, RayStats& stats) const {
    if (hit.objectId == kBackgroundId) {
        FieldSample f;
        f.emission = scene_.settings.background;
        return f;
    }
    return shade(ctx, ray, hit, albedo, sampler, 0, occluders, mirrored, lightMask, stats);
}

Renderer::FieldSample Renderer::shade(const Context& ctx, const Ray& ray, const Hit& hit,
                                      const glm::vec3* albedo, Sampler& sampler, int depth,
                                      IdSet* occluders, IdSet& mirrored, uint32_t* lightMask,
                                      RayStats& stats) const {
    const Object& object = scene_.objects[hit.objectId - 1];
    const Material& m = object.material;
    const glm::vec3 p = ray.origin + hit.t * ray.direction;
    const glm::vec3 v = -ray.direction;
    const glm::vec3 n = glm::dot(hit.normal, v) < 0.0f ? -hit.normal : hit.normal;
    const glm::vec3 origin = offsetOrigin(p, n);

    FieldSample f;
    f.albedo = albedo ? *albedo
                      : reflectanceAt(m, embree_->worldToObject(hit.objectId), p) *
                            textureFactor(object, hit);
    f.emission = m.emission;

    // A row a light sample and light block, kept per thread: the counts are the scene's.
    const int samples = scene_.settings.lightSamples;
    const size_t rowCount = size_t(samples) * ctx.lightLanes.size();
    thread_local std::vector<SampleRow> rowStore;
    if (rowStore.size() < rowCount) rowStore.resize(rowCount);
    SampleRow* const rows = rowStore.data();
    constexpr int kWidth = LightLanes::kWidth;

    // Sample every light first, then cast the shadow rays together and add up the visible ones.
    uint32_t queuedLanes[kMaxOcclusionBatch];  // row * kWidth + light lane of each queued ray
    alignas(16) RTCRay rays[kMaxOcclusionBatch];
    uint32_t blockers[kMaxOcclusionBatch];
    int queued = 0;
    const bool hasSpot = m.specularColor != glm::vec3(0.0f);
    std::optional<CookTorrance> brdf;  // only where there is a spot: it costs a square root
    if (hasSpot) brdf.emplace(n, v, m.roughness, m.ior);
    auto flush = [&] {
        embree_->occluders(std::span(rays, size_t(queued)), std::span(blockers, size_t(queued)),
                           stats);
        // The clear rays' shares, in queue order, without a branch on each ray's outcome:
        // a blocked ray adds +0, which leaves the sums' bits (they start at +0 and add no -0).
        uint64_t blocked = 0;
        for (int i = 0; i < queued; ++i) {
            const bool clear = blockers[i] == kBackgroundId;
            blocked |= uint64_t(!clear) << i;
            const SampleRow& row = rows[queuedLanes[i] / kWidth];
            const uint32_t k = queuedLanes[i] % kWidth;
            f.shadow +=
                clear ? glm::vec3(row.shadowR[k], row.shadowG[k], row.shadowB[k]) : glm::vec3(0.0f);
            if (hasSpot)
                f.spot +=
                    clear ? glm::vec3(row.spotR[k], row.spotG[k], row.spotB[k]) : glm::vec3(0.0f);
        }
        static_assert(kMaxOcclusionBatch <= 64);
        IdSet& blockerIds = occluders ? *occluders : mirrored;
        for (; blocked; blocked &= blocked - 1)
            blockerIds.insert(blockers[std::countr_zero(blocked)]);
        queued = 0;
    };

    // Each shadow ray is this one with its sample's direction and tfar.
    const RTCRay shadowRay = toRTCRay(Ray{origin, glm::vec3(0.0f), 0.0f, 0.0f});
    uint32_t drawn = 0;
    for (size_t block = 0; block < ctx.lightLanes.size(); ++block) {
        const LightLanes& lanes = ctx.lightLanes[block];
        SampleRow* const blockRows = rows + block * size_t(samples);
        int32_t lit[kWidth];
        sampleLights(lanes, p, n, samples, brdf ? &*brdf : nullptr, m.specularColor, sampler, drawn,
                     lit, blockRows);
        // The lit lights in order by their bits, and each sample's ray written and then kept
        // or not: no branches on which lights are lit or which directions are above the surface.
        uint32_t litLanes = 0;  // bit k: lit[k] (0 for the padding lanes)
        for (int k = 0; k < kWidth; ++k) litLanes |= uint32_t(lit[k] & 1) << k;
        for (; litLanes; litLanes &= litLanes - 1) {
            const int k = std::countr_zero(litLanes);
            const uint32_t light = uint32_t(block) * kWidth + uint32_t(k);
            if (lightMask) *lightMask |= 1u << std::min<uint32_t>(light, 31);
            for (int s = 0; s < samples; ++s) {
                const SampleRow& row = blockRows[s];
                RTCRay& r = rays[queued];
                r = shadowRay;
                r.dir_x = row.directionX[k];
                r.dir_y = row.directionY[k];
                r.dir_z = row.directionZ[k];
                r.tfar = row.tfar[k];
                queuedLanes[queued] = (uint32_t(block * samples + s)) * kWidth + uint32_t(k);
                queued += !(row.cosine[k] <= 0.0f);
                if (queued == kMaxOcclusionBatch) flush();
            }
        }
    }
    if (queued) flush();
    sampler.skip(2 * drawn);

    if (m.mirror > 0.0f && depth < scene_.settings.maxMirrorDepth) {
        const glm::vec3 r = glm::reflect(ray.direction, n);
        const Ray reflected{origin, glm::normalize(r), 0.0f, 1e30f};
        const Hit seen = embree_->intersect(reflected, stats);
        if (seen.objectId == kBackgroundId) {
            f.reflection = m.mirror * scene_.settings.background;
        } else {
            mirrored.insert(seen.objectId);
            // Shadows seen in the mirror are part of the reflection, not of this pixel's shadow.
            const FieldSample seenFields = shade(ctx, reflected, seen, nullptr, sampler, depth + 1,
                                                 nullptr, mirrored, nullptr, stats);
            f.reflection = m.mirror * seenFields.beauty(scene_.settings.ambient);
        }
    }
    return f;
}

template <class Out>
void Renderer::PixelSamples::writeMean(Out& out, size_t pixel) const {
    const float inv = 1.0f / float(std::max(valid, 1));
    out.beauty[pixel] = beauty * inv;
    out.field(Field::Albedo)[pixel] = sum.albedo * inv;
    out.field(Field::Emission)[pixel] = sum.emission * inv;
    out.field(Field::Shadow)[pixel] = sum.shadow * inv;
    out.field(Field::Reflection)[pixel] = sum.reflection * inv;
    out.field(Field::Spot)[pixel] = sum.spot * inv;
    out.alpha[pixel] = float(hits) * inv;
}

void Renderer::PixelSamples::writeSpread(Frame& out, size_t pixel) const {
    out.coverage[pixel] = valid > 0 ? float(onCentreId) / float(valid) : 1.0f;
    if (!fieldSquares) return;
    const glm::vec3* sums[kFieldCount] = {&sum.albedo, &sum.emission, &sum.shadow, &sum.reflection,
                                          &sum.spot};
    const float n = float(valid);
    for (int k = 0; k < kFieldCount; ++k) {
        // (sum x^2 - n mean^2) / (n - 1) / n, summed over the channels.
        const glm::vec3 mean = *sums[k] / std::max(n, 1.0f);
        const glm::vec3 var = glm::max(fieldSum2[k] - n * mean * mean, glm::vec3(0.0f)) /
                              std::max(n - 1.0f, 1.0f) / std::max(n, 1.0f);
        out.fieldVariance[k][pixel] = valid > 1 ? var.x + var.y + var.z : 0.0f;
    }
}

void Renderer::addSample(const Context& ctx, int x, int y, uint32_t s, PixelSamples& acc,
                         RayStats& stats, NanReport& nans) const {
    const size_t pixel = size_t(y) * size_t(scene_.settings.width) + size_t(x);
    Sampler sampler(ctx.samplerKey, pixel, s);
    const glm::vec2 jitter = sampler.get2D();
    const Ray ray = ctx.camera.generateRay(float(x) + jitter.x, float(y) + jitter.y);
    addSample(ctx, x, y, s, ray, embree_->intersect(ray, stats), nullptr, sampler, acc, stats,
              nans);
}

void Renderer::addSample(const Context& ctx, int x, int y, uint32_t s, const Ray& ray,
                         const Hit& hit, const glm::vec3* albedo, Sampler& sampler,
                         PixelSamples& acc, RayStats& stats, NanReport& nans) const {
    const RenderSettings& rs = scene_.settings;
    const FieldSample f =
        trace(ctx, ray, hit, albedo, sampler, &acc.occluders, acc.mirrored, &acc.lightMask, stats);
    const glm::vec3 b = f.beauty(rs.ambient);
    // A sample that is not finite, or that would take a pixel's sum past float range (finite
    // samples near 3.4e38), is dropped: no NaN or Inf reaches a frame.
    // (The fields are >= 0, so a finite beauty means finite fields.)
    if (!finite(b)) {
        if (nans.count++ == 0) nans.first = {x, y, int(s)};
        return;
    }
    if (!(finite(acc.beauty + b) && finite(acc.sum.albedo + f.albedo) &&
          finite(acc.sum.shadow + f.shadow))) {
        if (nans.overflows++ == 0 && nans.count == 0) nans.first = {x, y, int(s)};
        return;
    }
    ++acc.valid;
    acc.hits += hit.objectId != kBackgroundId;
    acc.onCentreId += hit.objectId == acc.centreId;
    if (acc.fieldSquares) {
        const glm::vec3* fields[kFieldCount] = {&f.albedo, &f.emission, &f.shadow, &f.reflection,
                                                &f.spot};
        for (int k = 0; k < kFieldCount; ++k) acc.fieldSum2[k] += *fields[k] * *fields[k];
    }
    if (rs.adaptive) {  // what only adaptive sampling reads
        const double lum = (double(b.x) + b.y + b.z) / 3.0;
        acc.lumSum += lum;
        acc.lumSum2 += lum * lum;
        acc.beauty2 += glm::dvec3(b) * glm::dvec3(b);
    }
    acc.sum.albedo += f.albedo;
    acc.sum.emission += f.emission;
    acc.sum.shadow += f.shadow;
    acc.sum.reflection += f.reflection;
    acc.sum.spot += f.spot;
    acc.beauty += b;
}

namespace {
// Whether a pixel takes sample s, given its samples so far (adaptive sampling stops when the
// standard error of the mean is small enough).
bool wantsSample(const RenderSettings& rs, const Renderer::PixelSamples& acc, int s) {
    if (!rs.adaptive) return s < rs.samplesPerPixel;
    const AdaptiveSampling& a = *rs.adaptive;
    if (s < a.minSpp) return true;
    if (s >= a.maxSpp) return false;
    if (acc.valid < 2) return true;
    const double mean = acc.lumSum / acc.valid;
    const double variance =
        std::max(0.0, (acc.lumSum2 - acc.valid * mean * mean) / (acc.valid - 1));
    return std::sqrt(variance / acc.valid) > double(a.relError) * std::max(std::fabs(mean), 1e-4);
}
}  // namespace

void Renderer::woodAtHits(std::span<const Ray> rays, std::span<const Hit> hits,
                          std::span<glm::vec3> albedo, std::span<bool> known) const {
    constexpr size_t kMax = kTileSize;
    const size_t n = std::min(hits.size(), kMax);
    bool grouped[kMax] = {};
    for (size_t i = 0; i < n; ++i) known[i] = false;
    for (size_t i = 0; i < n; ++i) {
        const uint32_t id = hits[i].objectId;
        if (grouped[i] || id == kBackgroundId || !scene_.objects[id - 1].material.hasWood) continue;
        glm::vec3 points[kMax], colors[kMax];
        size_t index[kMax], count = 0;
        for (size_t j = i; j < n; ++j) {
            if (hits[j].objectId != id) continue;
            // The point and its object-space position as shade and reflectanceAt find them.
            const glm::vec3 p = rays[j].origin + hits[j].t * rays[j].direction;
            points[count] = toObjectSpace(embree_->worldToObject(id), p);
            index[count++] = j;
            grouped[j] = true;
        }
        woodColors(scene_.objects[id - 1].material.wood, std::span(points, count),
                   std::span(colors, count));
        for (size_t k = 0; k < count; ++k) {
            albedo[index[k]] = colors[k];
            known[index[k]] = true;
        }
    }
}

void Renderer::renderTile(const Context& ctx, int tile, Frame& out, RayStats& stats,
                          NanReport& nans) const {
    const RenderSettings& rs = scene_.settings;
    const int tilesX = (rs.width + kTileSize - 1) / kTileSize;
    const int x0 = (tile % tilesX) * kTileSize, y0 = (tile / tilesX) * kTileSize;
    const int x1 = std::min(x0 + kTileSize, rs.width), y1 = std::min(y0 + kTileSize, rs.height);
    const int width = x1 - x0;
    const bool firstSample = wantsSample(rs, PixelSamples{}, 0);  // the same for every pixel

    static_assert(RowRays::kWidth == kTileSize);
    for (int y = y0; y < y1; ++y) {
        RowRays rays;
        makeRowRays(ctx.camera, ctx.samplerKey, x0, y, rays);
        // The row's geometry rays and first camera samples' rays are cast first, so that the
        // wood at the first samples' hits is found for all of them together.
        Ray firstRays[kTileSize];
        Hit firstHits[kTileSize];
        for (int x = x0; x < x1; ++x) {
            const size_t pixel = size_t(y) * size_t(rs.width) + size_t(x);
            const int i = x - x0;

            // The geometry ray through the pixel centre: transformation number, depth, normal.
            const Ray centre =
                RowRays::ray(ctx.camera, rays.centreX[i], rays.centreY[i], rays.centreZ[i]);
            const Hit hit = embree_->intersect(centre, stats);
            out.id[pixel] = hit.objectId;
            if (hit.objectId != kBackgroundId) {
                const glm::vec3 p = centre.origin + hit.t * centre.direction;
                out.z[pixel] = ctx.camera.depth(p);
                out.normal[pixel] =
                    glm::dot(hit.normal, centre.direction) > 0.0f ? -hit.normal : hit.normal;
            } else {
                out.z[pixel] = std::numeric_limits<float>::infinity();
                out.normal[pixel] = glm::vec3(0.0f);
            }
            if (!firstSample) continue;
            // Written in place: a copied temporary is read back while its stores are in flight.
            Ray& first = firstRays[i];
            first.origin = ctx.camera.eye();
            first.direction = {rays.firstX[i], rays.firstY[i], rays.firstZ[i]};
            first.tnear = 0.0f;
            first.tfar = 1e30f;
            firstHits[i] = embree_->intersect(first, stats);
        }
        glm::vec3 firstAlbedo[kTileSize];
        bool albedoKnown[kTileSize] = {};
        if (firstSample)
            woodAtHits(std::span(firstRays, width), std::span(firstHits, width),
                       std::span(firstAlbedo, width), std::span(albedoKnown, width));

        for (int x = x0; x < x1; ++x) {
            const size_t pixel = size_t(y) * size_t(rs.width) + size_t(x);
            const int i = x - x0;
            PixelSamples acc;
            acc.centreId = out.id[pixel];
            acc.fieldSquares = !out.fieldVariance[0].empty();
            int s = 0;
            for (; wantsSample(rs, acc, s); ++s) {
                if (s > 0) {
                    addSample(ctx, x, y, uint32_t(s), acc, stats, nans);
                    continue;
                }
                Sampler sampler(ctx.samplerKey, pixel, 0);
                sampler.skip(2);  // the jitter, in the row's rays
                addSample(ctx, x, y, 0, firstRays[i], firstHits[i],
                          albedoKnown[i] ? &firstAlbedo[i] : nullptr, sampler, acc, stats, nans);
            }
            acc.writeMean(out, pixel);
            acc.writeSpread(out, pixel);
            out.occluders[pixel] = acc.occluders;
            out.mirrored[pixel] = acc.mirrored;
            out.lightMask[pixel] = acc.lightMask;
            if (rs.adaptive) {
                out.sampleCount[pixel] = uint32_t(s);
                const double n = acc.valid;
                const glm::dvec3 mean = glm::dvec3(acc.beauty) / std::max(n, 1.0);
                out.beautyVariance[pixel] =
                    n > 1 ? glm::vec3(glm::max((acc.beauty2 - n * mean * mean) / (n - 1), 0.0) / n)
                          : glm::vec3(0.0f);
            }
        }
    }
}

Renderer::Context Renderer::setFrame(int frame) {
    const float time = scene_.timeOfFrame(frame);
    embree_->setTime(time);
    std::vector<WorldSphereLight> lights;
    for (const SphereLight& l : scene_.lights) lights.push_back(placeLight(l, time));
    return {frame, camera(frame), makeLightLanes(lights),
            Sampler::FrameKey(scene_.settings.seed, uint32_t(frame))};
}

ExtraSamples Renderer::supersample(int frame, const std::vector<uint32_t>& extraSamples,
                                   uint32_t firstSample, FrameStats* stats) {
    const auto start = std::chrono::steady_clock::now();
    const RenderSettings& rs = scene_.settings;
    const Context ctx = setFrame(frame);
    if (extraSamples.size() != size_t(rs.width) * size_t(rs.height))
        throw std::invalid_argument("supersample: expected a sample count per pixel");

    ExtraSamples out;
    out.index = frame;
    out.width = rs.width;
    out.height = rs.height;
    for (size_t p = 0; p < extraSamples.size(); ++p)
        if (extraSamples[p] > 0) out.pixel.push_back(uint32_t(p));
    out.resize(out.pixel.size());
    // Row y's pixels are entries [rowBegin[y], rowBegin[y + 1]).
    std::vector<size_t> rowBegin(size_t(rs.height) + 1);
    for (int y = 0; y <= rs.height; ++y)
        rowBegin[size_t(y)] = size_t(
            std::lower_bound(out.pixel.begin(), out.pixel.end(), uint32_t(y) * uint32_t(rs.width)) -
            out.pixel.begin());
    std::atomic<uint64_t> intersectRays{0}, occlusionRays{0};
    std::vector<NanReport> nanRows(size_t(rs.height));  // per row: the first is the same
                                                        // whatever the partition
    tbb::parallel_for(
        tbb::blocked_range<int>(0, rs.height), [&](const tbb::blocked_range<int>& rows) {
            RayStats rayStats;
            for (int y = rows.begin(); y != rows.end(); ++y)
                for (size_t i = rowBegin[size_t(y)]; i < rowBegin[size_t(y) + 1]; ++i) {
                    const uint32_t pixel = out.pixel[i], n = extraSamples[pixel];
                    const int x = int(pixel % uint32_t(rs.width));
                    PixelSamples acc;
                    for (uint32_t s = firstSample; s < firstSample + n; ++s)
                        addSample(ctx, x, y, s, acc, rayStats, nanRows[size_t(y)]);
                    acc.writeMean(out, i);
                    out.count[i] = uint32_t(acc.valid);
                }
            intersectRays += rayStats.intersectRays;
            occlusionRays += rayStats.occlusionRays;
        });
    const FrameStats s = frameStats(intersectRays, occlusionRays, nanRows, start);
    reportNonFinite(" (supersampling)", frame, s);
    if (stats) *stats = s;
    return out;
}

Frame Renderer::renderFrame(int frame, FrameStats* stats, const TileProgress& progress,
                            RayRecording* recording) {
    Frame out;
    renderFrame(frame, out, stats, progress, recording);
    return out;
}

void Renderer::renderFrame(int frame, Frame& out, FrameStats* stats, const TileProgress& progress,
                           RayRecording* recording) {
    const auto start = std::chrono::steady_clock::now();
    const RenderSettings& rs = scene_.settings;
    const Context ctx = setFrame(frame);

    if (out.width != rs.width || out.height != rs.height || out.beauty.size() != out.pixelCount())
        out = Frame(frame, rs.width, rs.height);
    out.index = frame;
    out.transforms = transforms(frame);
    if (rs.adaptive) {
        out.sampleCount.assign(out.pixelCount(), 0u);
        out.beautyVariance.assign(out.pixelCount(), glm::vec3(0.0f));
    } else {
        out.sampleCount.clear();
        out.beautyVariance.clear();
    }
    out.coverage.assign(out.pixelCount(), 1.0f);
    // The fields' variances tell the temporal blend how noisy a pixel is; one sample has none.
    const bool keepVariance = !rs.adaptive && rs.samplesPerPixel >= 2;
    out.samplesPerPixel = rs.adaptive ? 0 : rs.samplesPerPixel;
    for (std::vector<float>& v : out.fieldVariance) {
        if (keepVariance)
            v.assign(out.pixelCount(), 0.0f);
        else
            v.clear();
    }
    out.ambient = rs.ambient;

    const int tilesX = (rs.width + kTileSize - 1) / kTileSize;
    const int tilesY = (rs.height + kTileSize - 1) / kTileSize;
    const int tileCount = tilesX * tilesY;
    if (recording) recording->tiles.assign(size_t(tileCount), {});
    std::atomic<uint64_t> intersectRays{0}, occlusionRays{0};
    std::atomic<int> tilesDone{0};
    std::vector<NanReport> nanReports(static_cast<size_t>(tileCount));
    tbb::parallel_for(
        tbb::blocked_range<int>(0, tileCount, 1),
        [&](const tbb::blocked_range<int>& range) {
            for (int tile = range.begin(); tile != range.end(); ++tile) {
                RayStats rayStats;
                if (recording) rayStats.log = &recording->tiles[size_t(tile)];
                renderTile(ctx, tile, out, rayStats, nanReports[size_t(tile)]);
                intersectRays += rayStats.intersectRays;
                occlusionRays += rayStats.occlusionRays;
                const int done = ++tilesDone;
                if (progress) progress(done, tileCount);
            }
        },
        tbb::simple_partitioner());

    const FrameStats s = frameStats(intersectRays, occlusionRays, nanReports, start);
    reportNonFinite("", frame, s);
    if (stats) *stats = s;
}

SampleValues Renderer::replaySample(int frame, int x, int y, uint32_t sample) {
    const Context ctx = setFrame(frame);
    const size_t pixel = size_t(y) * size_t(scene_.settings.width) + size_t(x);
    Sampler sampler(ctx.samplerKey, pixel, sample);
    const glm::vec2 jitter = sampler.get2D();
    const Ray ray = ctx.camera.generateRay(float(x) + jitter.x, float(y) + jitter.y);
    RayStats stats;
    IdSet occluders, mirrored;
    uint32_t lightMask = 0;
    const FieldSample f = trace(ctx, ray, embree_->intersect(ray, stats), nullptr, sampler,
                                &occluders, mirrored, &lightMask, stats);
    return {f.beauty(scene_.settings.ambient),
            {f.albedo, f.emission, f.shadow, f.reflection, f.spot}};
}

}  // namespace mcnr
