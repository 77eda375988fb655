// The frame the renderer fills and the denoiser consumes: separated illumination fields,
// transformation numbers, depth and the per-frame transforms (docs/algorithm.md §1-3).
#pragma once

#include <array>
#include <cstdint>
#include <glm/glm.hpp>
#include <string>
#include <vector>

namespace mcnr {

// The illumination fields of eq. 2, in the order they are stored.
enum class Field : int { Albedo = 0, Emission, Shadow, Reflection, Spot };
inline constexpr int kFieldCount = 5;
inline constexpr std::array<const char*, kFieldCount> kFieldNames = {"albedo", "emission", "shadow",
                                                                     "reflection", "spot"};

// Transformation number 0 is the background (no object).
inline constexpr uint32_t kBackgroundId = 0;

// A small set of object ids per pixel: which objects blocked its shadow rays, or were seen in
// its mirror reflection. When more than kCapacity distinct ids arrive the set is marked
// overflowed; the denoiser then treats the pixel as not predictable.
struct IdSet {
    static constexpr int kCapacity = 4;
    static constexpr uint32_t kOverflow = 0xffffffffu;
    std::array<uint32_t, kCapacity> ids{};  // 0 = empty slot

    void insert(uint32_t id) {
        if (id == kBackgroundId) return;
        for (uint32_t& slot : ids) {
            if (slot == id) return;
            if (slot == kBackgroundId) {
                slot = id;
                return;
            }
        }
        ids.back() = kOverflow;
    }
    void merge(const IdSet& other) {
        for (uint32_t id : other.ids) insert(id);
    }
    bool overflowed() const { return ids.back() == kOverflow; }
    bool empty() const { return ids.front() == kBackgroundId; }
    // Element by element: the defaulted comparison called memcmp, 2-3% of a 1080p push (the
    // near-occluder and interning loops compare neighbours' sets).
    bool operator==(const IdSet& o) const {
        static_assert(kCapacity == 4);
        return ((ids[0] ^ o.ids[0]) | (ids[1] ^ o.ids[1]) | (ids[2] ^ o.ids[2]) |
                (ids[3] ^ o.ids[3])) == 0;
    }
};

// Everything eq. 3 needs for one frame: model -> world per object id, world -> camera,
// camera -> clip (OpenGL convention), and the viewport that maps NDC to pixels (x right,
// y down, pixel centres at half-integers). Lights are kept for the predictability tests.
struct FrameTransforms {
    int width = 0, height = 0;
    glm::mat4 view{1.0f};
    glm::mat4 projection{1.0f};
    std::vector<glm::mat4> model;  // indexed by object id; model[0] (background) is identity
    std::vector<glm::mat4> light;  // light i's local -> world
    // By object id, 1: the object deforms (skin, morph targets), so no model matrix predicts
    // its pixels. Empty: every object is rigid.
    std::vector<uint8_t> deforming;

    // NDC -> pixel coordinates.
    glm::mat4 viewport() const;
    // Model space of object `id` -> (x_pixel, y_pixel, z_ndc, w) before the perspective divide.
    glm::mat4 objectToScreen(uint32_t id) const {
        return viewport() * projection * view * model[id];
    }
};

using Image3 = std::vector<glm::vec3>;

struct Frame {
    int index = 0;  // frame number in the sequence
    int width = 0, height = 0;

    Image3 beauty;
    std::array<Image3, kFieldCount> fields;
    std::vector<uint32_t> id;  // object seen through the pixel centre
    std::vector<float> z;      // camera-space depth at the pixel centre; +inf for the background
    std::vector<float> alpha;  // fraction of the pixel's camera samples that hit an object
    Image3 normal;             // world-space shading normal at the pixel centre
    std::vector<IdSet> occluders;     // objects that blocked any of the pixel's shadow rays
    std::vector<IdSet> mirrored;      // objects seen along the pixel's mirror reflection path
    std::vector<uint32_t> lightMask;  // bit k: light k lit the surface (lights >= 32 share bit 31)
    std::vector<uint32_t> sampleCount;  // camera samples taken per pixel; empty unless adaptive
    // Adaptive renders (references): per pixel and channel, the estimated variance of the
    // beauty's mean (sample variance / samples), so a comparison can take the reference's own
    // noise out of the error (docs/algorithm.md §7). Empty otherwise.
    Image3 beautyVariance;
    // Per pixel, the fraction of its camera samples whose object is the one at the pixel
    // centre (1 inside an object, below 1 where a silhouette crosses the pixel). A jittered
    // sample can see another object than the centre's id says: such a pixel is "mixed" and
    // the id test treats it with care. Empty when not recorded (then every pixel counts as 1).
    std::vector<float> coverage;
    // Per field and pixel, the variance of the field's mean over the pixel's samples (sample
    // variance / samples, summed over R, G, B), so the temporal blend knows how noisy the
    // pixel is. Only for renders of at least 2 samples per pixel; empty otherwise.
    std::array<std::vector<float>, kFieldCount> fieldVariance;
    // Camera samples per pixel of the base render (0: not known, or adaptive); the EXR keeps
    // it as samplesPerPixel, so that a frame says how it was sampled.
    int samplesPerPixel = 0;

    FrameTransforms transforms;
    glm::vec3 ambient{0.0f};  // Ia, to recompose the beauty from the fields

    Frame() = default;
    Frame(int index, int width, int height);

    size_t pixelCount() const { return size_t(width) * size_t(height); }
    Image3& field(Field f) { return fields[int(f)]; }
    const Image3& field(Field f) const { return fields[int(f)]; }
};

// More camera samples taken at chosen pixels of a frame (Renderer::supersample): their means
// at those pixels only, in ascending pixel order, so that supersampling a few percent of a
// frame holds a few percent of one (at 1920x1080 a whole frame's planes were 0.26 GiB).
struct ExtraSamples {
    int index = 0;  // the frame
    int width = 0, height = 0;
    std::vector<uint32_t> pixel;  // the pixels, ascending
    std::vector<uint32_t> count;  // the finite samples each took (0: none were finite)
    Image3 beauty;
    std::array<Image3, kFieldCount> fields;
    std::vector<float> alpha;  // the fraction of the samples that hit an object

    size_t size() const { return pixel.size(); }
    Image3& field(Field f) { return fields[int(f)]; }
    const Image3& field(Field f) const { return fields[int(f)]; }
    void resize(size_t entries);  // every plane
};

// Eq. 2: the beauty that fields compose, given the ambient light.
inline glm::vec3 compose(const std::array<glm::vec3, kFieldCount>& f, const glm::vec3& ambient) {
    return f[int(Field::Albedo)] * (ambient + f[int(Field::Shadow)]) + f[int(Field::Emission)] +
           f[int(Field::Reflection)] + f[int(Field::Spot)];
}
// The same for pixel p of a frame.
inline glm::vec3 compose(const Frame& f, size_t p) {
    return compose({f.fields[0][p], f.fields[1][p], f.fields[2][p], f.fields[3][p], f.fields[4][p]},
                   f.ambient);
}

// Copies every member of `from` into `to` but the fields and the beauty (which the denoiser
// writes itself). A member added to Frame must be added here too.
void copyAllButShading(const Frame& from, Frame& to);

}  // namespace mcnr
