#include "frame_io.h"

#include <Imath/half.h>
#include <OpenImageIO/imageio.h>
#include <immintrin.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "tools/cryptomatte.h"
#include "tools/memory.h"
#include "tools/output_dir.h"
#include "tools/render_options.h"
#include "tools/version.h"

namespace mcnr {
namespace {

constexpr int kIdChannels = IdSet::kCapacity;
const char* kAxes[3] = {"X", "Y", "Z"};
const char* kRgb[3] = {"R", "G", "B"};
const char* kCryptomatteLayer = "CryptoObject";

// The frame file's channels, in the order written: R G B A and the fields (colour: half or
// float), then N, Z, IndexOB.X and the Cryptomatte ranks (always float).
constexpr int kFieldChannel = 4;
constexpr int kColourChannels = kFieldChannel + 3 * kFieldCount;
constexpr int kNChannel = kColourChannels;
constexpr int kZChannel = kNChannel + 3;
constexpr int kIndexChannel = kZChannel + 1;
constexpr int kCryptoChannel = kIndexChannel + 1;
constexpr int kFrameChannels = kCryptoChannel + 4;

// The bookkeeping file's channels (uint32), before the extra ones.
constexpr int kOccluderChannel = 1;
constexpr int kMirroredChannel = kOccluderChannel + kIdChannels;
constexpr int kLightsChannel = kMirroredChannel + kIdChannels;
constexpr int kBookkeepingChannels = kLightsChannel + 1;

uint32_t floatBits(float f) {
    return std::bit_cast<uint32_t>(f);
}

std::string software() {
    return std::string("mcnr ") + kVersion;
}

// OpenEXR's camera space is left-handed (+z forward); the view matrix is OpenGL's (-z forward).
// glm's column-major storage is Imath's row-vector M44f storage.
glm::mat4 worldToCamera(const FrameTransforms& t) {
    return glm::mat4(1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1) * t.view;
}
// World -> OpenEXR's NDC: (0, 0) and (1, 1) the display window's upper left and lower right
// corners, after the divide by w.
glm::mat4 worldToNdc(const FrameTransforms& t) {
    const glm::mat4 toUnit = glm::mat4(1.0f / float(t.width), 0, 0, 0, 0, 1.0f / float(t.height), 0,
                                       0, 0, 0, 1, 0, 0, 0, 0, 1);
    return toUnit * t.viewport() * t.projection * t.view;
}

std::string objectName(const ExrHeader& h, uint32_t id) {
    return id <= h.objectNames.size() ? h.objectNames[id - 1] : "object_" + std::to_string(id);
}

void addFrameAttributes(OIIO::ImageSpec& spec, const Frame& f, const ExrHeader& h) {
    // zip at level 1: a quarter faster to write than the default level, 5% larger.
    spec.attribute("compression", "zip:1");
    spec.attribute("Software", software());
    spec.attribute("mcnr:frame", f.index);
    if (!h.renderKey.empty()) spec.attribute("mcnr:render_key", h.renderKey);
}

// One channel of an EXR as written: its name, its type in the file (HALF, FLOAT or UINT32) and
// its values.
struct OutChannel {
    std::string name;
    OIIO::TypeDesc type;
    ChannelFill fill;
};

// Fills of the usual planes.
template <typename Word>  // uint32_t, or a smaller unsigned count widened to one
ChannelFill wordsOf(const std::vector<Word>& v) {
    return [&v](size_t first, std::span<uint32_t> out) {
        std::copy_n(v.begin() + std::ptrdiff_t(first), out.size(), out.begin());
    };
}
ChannelFill floatsOf(const std::vector<float>& v) {
    return [&v](size_t first, std::span<uint32_t> out) {
        for (size_t i = 0; i < out.size(); ++i) out[i] = floatBits(v[first + i]);
    };
}
ChannelFill componentOf(const Image3& image, int c) {
    return [&image, c](size_t first, std::span<uint32_t> out) {
        for (size_t i = 0; i < out.size(); ++i) out[i] = floatBits(image[first + i][size_t(c)]);
    };
}
template <typename Value>
ChannelFill perPixel(Value value) {
    return [value](size_t first, std::span<uint32_t> out) {
        for (size_t i = 0; i < out.size(); ++i) out[i] = value(first + i);
    };
}

// Float bits to half bits, rounded to the nearest even as OpenEXR's own conversion is, clamped
// to +-kHalfMax rather than overflow to inf (NaN stays NaN). F16C's vcvtps2ph where the
// processor has it, else Imath's conversion, which rounds the same.
uint16_t halfBits(uint32_t word) {
    return Imath::half(std::clamp(std::bit_cast<float>(word), -kHalfMax, kHalfMax)).bits();
}

__attribute__((target("avx,f16c"))) void toHalvesF16c(std::span<const uint32_t> words,
                                                      uint16_t* out) {
    const __m256 lo = _mm256_set1_ps(-kHalfMax), hi = _mm256_set1_ps(kHalfMax);
    size_t i = 0;
    for (; i + 8 <= words.size(); i += 8) {
        const __m256 v = _mm256_loadu_ps(reinterpret_cast<const float*>(&words[i]));
        // max and min return their second operand when either is NaN: v's NaN is kept.
        const __m256 clamped = _mm256_min_ps(hi, _mm256_max_ps(lo, v));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i),
                         _mm256_cvtps_ph(clamped, _MM_FROUND_TO_NEAREST_INT));
    }
    for (; i < words.size(); ++i) out[i] = halfBits(words[i]);
}

void toHalves(std::span<const uint32_t> words, uint16_t* out) {
    // Every processor with AVX2 has F16C (which clang 14's builtin cannot name).
    static const bool f16c = __builtin_cpu_supports("avx2");
    if (f16c) return toHalvesF16c(words, out);
    for (size_t i = 0; i < words.size(); ++i) out[i] = halfBits(words[i]);
}

// Lays out `channels`' values at pixels [first, first + count) as the file stores them,
// interleaved, each in its own type: half for colour, else the 4-byte words as they are. A run of
// pixels at a time, every channel of it, so that the run's bytes stay in the cache.
void interleave(const std::vector<OutChannel>& channels, const std::vector<size_t>& offsets,
                size_t pixelBytes, size_t first, size_t count, std::byte* out) {
    constexpr size_t kRun = 256;
    // In parallel: `mcnr run` writes each frame as it is made, and this copy is the part of a
    // write that OpenEXR's threads do not share.
    tbb::parallel_for(size_t(0), (count + kRun - 1) / kRun, [&](size_t r) {
        const size_t start = r * kRun, run = std::min(kRun, count - start);
        uint32_t words[kRun];
        uint16_t halves[kRun];
        for (size_t c = 0; c < channels.size(); ++c) {
            channels[c].fill(first + start, std::span(words, run));
            std::byte* dst = out + start * pixelBytes + offsets[c];
            if (channels[c].type == OIIO::TypeDesc::HALF) {
                toHalves(std::span(words, run), halves);
                for (size_t i = 0; i < run; ++i, dst += pixelBytes) std::memcpy(dst, &halves[i], 2);
            } else {
                for (size_t i = 0; i < run; ++i, dst += pixelBytes) std::memcpy(dst, &words[i], 4);
            }
        }
    });
}

// Writes `channels` as the EXR `path` with `spec`'s size and attributes, a band of rows at a time.
void writeExr(const std::string& path, OIIO::ImageSpec spec,
              const std::vector<OutChannel>& channels) {
    spec.nchannels = int(channels.size());
    spec.channelnames.clear();
    spec.channelformats.clear();
    std::vector<size_t> offsets;
    size_t pixelBytes = 0;
    for (const OutChannel& c : channels) {
        spec.channelnames.push_back(c.name);
        spec.channelformats.push_back(c.type);
        offsets.push_back(pixelBytes);
        pixelBytes += c.type.size();
    }
    const size_t width = size_t(spec.width);
    std::vector<std::byte> band(width * kExrBandRows * pixelBytes);
    writeAtomically(path, [&](const std::string& tmp) {
        auto out = OIIO::ImageOutput::create(tmp);
        if (!out)
            throw std::runtime_error(path + ": cannot create an EXR writer: " + OIIO::geterror());
        if (!out->open(tmp, spec)) throw std::runtime_error(path + ": " + out->geterror());
        for (int y = 0; y < spec.height; y += kExrBandRows) {
            const int rows = std::min(kExrBandRows, spec.height - y);
            const size_t count = width * size_t(rows);
            interleave(channels, offsets, pixelBytes, size_t(y) * width, count, band.data());
            // TypeUnknown: the band is in each channel's own type.
            if (!out->write_scanlines(y, y + rows, 0, OIIO::TypeUnknown, band.data()))
                throw std::runtime_error(path + ": " + out->geterror());
        }
        if (!out->close()) throw std::runtime_error(path + ": " + out->geterror());
    });
}

// The compositor's file.
void writeFramePart(const std::string& path, const Frame& f, const ExrHeader& h) {
    const size_t n = f.pixelCount();
    // The Cryptomatte manifest: every object of the scene, or every id seen.
    std::vector<std::string> names = h.objectNames;
    if (names.empty()) {
        const uint32_t most = f.id.empty() ? 0 : *std::max_element(f.id.begin(), f.id.end());
        for (uint32_t id = 1; id <= most && id < 1024; ++id) names.push_back(objectName(h, id));
    }
    std::vector<float> idOf(names.size() + 1, 0.0f);
    for (size_t id = 1; id <= names.size(); ++id) idOf[id] = cryptomatteId(names[id - 1]);

    const OIIO::TypeDesc colour =
        h.colour == ColourDepth::Half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT;
    const OIIO::TypeDesc real = OIIO::TypeDesc::FLOAT;
    const std::vector<std::string> channelNames = frameChannelNames();
    std::vector<OutChannel> ch;
    for (int c = 0; c < 3; ++c) ch.push_back({"", colour, componentOf(f.beauty, c)});
    ch.push_back({"", colour, floatsOf(f.alpha)});
    for (int k = 0; k < kFieldCount; ++k)
        for (int c = 0; c < 3; ++c) ch.push_back({"", colour, componentOf(f.fields[k], c)});
    for (int c = 0; c < 3; ++c) ch.push_back({"", real, componentOf(f.normal, c)});
    ch.push_back({"", real, perPixel([&](size_t i) {
                      return floatBits(std::isinf(f.z[i]) && f.z[i] > 0 ? kBackgroundDepth
                                                                        : f.z[i]);
                  })});
    ch.push_back({"", real, perPixel([&](size_t i) { return floatBits(float(f.id[i])); })});
    // Rank 0: the object at the pixel centre, covering the samples that saw it (all that hit an
    // object when the coverage was not recorded). Rank 1 (B, A) is left empty: the renderer
    // keeps one id per pixel.
    auto named = [&](size_t i) { return f.id[i] != kBackgroundId && f.id[i] < idOf.size(); };
    ch.push_back(
        {"", real, perPixel([&](size_t i) { return floatBits(named(i) ? idOf[f.id[i]] : 0.0f); })});
    ch.push_back(
        {"", real, perPixel([&](size_t i) {
             return floatBits(!named(i) ? 0.0f : f.coverage.empty() ? f.alpha[i] : f.coverage[i]);
         })});
    for (int k = 0; k < 2; ++k) ch.push_back({"", real, perPixel([](size_t) { return 0u; })});
    if (ch.size() != size_t(kFrameChannels)) throw std::logic_error("frame file channels");
    for (size_t c = 0; c < ch.size(); ++c) ch[c].name = channelNames[c];

    OIIO::ImageSpec spec(f.width, f.height, int(ch.size()), OIIO::TypeDesc::FLOAT);
    spec.alpha_channel = 3;
    spec.z_channel = kZChannel;
    addFrameAttributes(spec, f, h);
    spec.attribute("mcnr:ambient", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 3), &f.ambient[0]);
    if (!h.scene.empty()) spec.attribute("mcnr:scene", h.scene);
    // What a later process needs to know of this frame (run_summary.h: its cost).
    for (const auto& [name, value] : h.attributes) spec.attribute("mcnr:" + name, value);
    // R G B - (1 - A) * background is the colour premultiplied by A.
    if (h.background)
        spec.attribute("mcnr:background", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 3),
                       &(*h.background)[0]);
    // As pbrt-v4 writes them.
    if (f.transforms.width > 0) {
        const glm::mat4 toCamera = worldToCamera(f.transforms), toNdc = worldToNdc(f.transforms);
        spec.attribute("worldToCamera", OIIO::TypeMatrix44, &toCamera[0][0]);
        spec.attribute("worldToNDC", OIIO::TypeMatrix44, &toNdc[0][0]);
    }
    int spp = h.samplesPerPixel > 0 ? h.samplesPerPixel : f.samplesPerPixel;
    if (spp == 0 && !f.sampleCount.empty()) {
        uint64_t sum = 0;
        for (uint32_t s : f.sampleCount) sum += s;
        spp = int(std::lround(double(sum) / double(n)));
    }
    if (spp > 0) spec.attribute("samplesPerPixel", spp);
    if (h.renderSeconds >= 0.0) spec.attribute("renderTimeSeconds", float(h.renderSeconds));
    const std::string key = "cryptomatte/" + cryptomatteKey(kCryptomatteLayer) + "/";
    spec.attribute(key + "name", kCryptomatteLayer);
    spec.attribute(key + "hash", "MurmurHash3_32");
    spec.attribute(key + "conversion", "uint32_to_float32");
    spec.attribute(key + "manifest", cryptomatteManifest(names));
    writeExr(path, spec, ch);
}

// The denoiser's file: uint32 and float channels, 4 bytes each, written as they are.
void writeBookkeepingPart(const std::string& path, const Frame& f, const ExrHeader& h,
                          const std::vector<ExtraChannel>& extra) {
    const OIIO::TypeDesc word = OIIO::TypeDesc::UINT32;
    const std::vector<std::string> names = bookkeepingChannelNames();
    std::vector<OutChannel> ch;
    ch.push_back({names[0], word, wordsOf(f.id)});
    for (const std::vector<IdSet>* sets : {&f.occluders, &f.mirrored})
        for (int k = 0; k < kIdChannels; ++k)
            ch.push_back({names[ch.size()], word,
                          perPixel([sets, k](size_t i) { return (*sets)[i].ids[size_t(k)]; })});
    ch.push_back({names[kLightsChannel], word, wordsOf(f.lightMask)});
    if (ch.size() != size_t(kBookkeepingChannels)) throw std::logic_error("bookkeeping channels");
    for (const ExtraChannel& e : extra)
        ch.push_back({e.name, e.isFloat ? OIIO::TypeDesc::FLOAT : word, e.fill});
    OIIO::ImageSpec spec(f.width, f.height, int(ch.size()), word);
    addFrameAttributes(spec, f, h);
    writeExr(path, spec, ch);
}

}  // namespace

std::vector<std::string> frameChannelNames() {
    std::vector<std::string> names = {"R", "G", "B", "A"};
    for (const char* field : kFieldNames)
        for (const char* c : kRgb) names.push_back(std::string(field) + "." + c);
    for (const char* a : kAxes) names.push_back(std::string("N.") + a);
    names.push_back("Z");
    names.push_back("IndexOB.X");
    for (const char* c : {"R", "G", "B", "A"})
        names.push_back(std::string(kCryptomatteLayer) + "00." + c);
    return names;
}

std::vector<std::string> bookkeepingChannelNames() {
    std::vector<std::string> names = {"id"};
    for (int i = 0; i < kIdChannels; ++i) names.push_back("occluders." + std::to_string(i));
    for (int i = 0; i < kIdChannels; ++i) names.push_back("mirrored." + std::to_string(i));
    names.push_back("lights");
    return names;
}

std::string bookkeepingPath(const std::string& framePath) {
    std::filesystem::path p(framePath);
    return (p.parent_path() / (p.stem().string() + ".mcnr" + p.extension().string())).string();
}

void writeAtomically(const std::string& path,
                     const std::function<void(const std::string&)>& write) {
    const std::filesystem::path tmp = temporaryPathFor(path), p(path);
    try {
        write(tmp.string());
        std::filesystem::rename(tmp, p);
    } catch (const std::filesystem::filesystem_error& e) {
        // A folder in the way, a full or read-only disk: the user's to fix, in one line.
        std::error_code ec;
        std::filesystem::remove(tmp, ec);
        throw InputError(path + ": cannot write it (" + e.code().message() + ")");
    } catch (...) {
        std::error_code ec;
        std::filesystem::remove(tmp, ec);
        throw;
    }
}

void writeTextFile(const std::string& path, const std::string& text) {
    writeAtomically(path, [&](const std::string& tmp) {
        std::ofstream out(tmp);
        out << text;
        out.close();  // flush before checking, so a full disk is caught here
        if (!out) throw std::runtime_error(path + ": cannot write");
    });
}

ExrHeader exrHeaderFor(const Renderer& renderer, std::string renderKey, ColourDepth colour,
                       double renderSeconds) {
    const Scene& scene = renderer.scene();
    ExrHeader h;
    h.colour = colour;
    h.renderKey = std::move(renderKey);
    h.scene = scene.path;
    for (const Object& o : scene.objects) h.objectNames.push_back(o.name);
    h.background = scene.settings.background;
    if (!scene.settings.adaptive) h.samplesPerPixel = scene.settings.samplesPerPixel;
    h.renderSeconds = renderSeconds;
    return h;
}

ExrHeader exrHeaderFor(const Sequence& sequence, ColourDepth colour) {
    ExrHeader h;
    h.colour = colour;
    h.scene = sequence.scene;
    h.objectNames = sequence.objectNames;
    return h;
}

void writeFrameExr(const std::string& path, const Frame& f, const ExrHeader& header,
                   std::vector<ExtraChannel> extra) {
    if (!f.sampleCount.empty()) extra.push_back({"spp", wordsOf(f.sampleCount)});
    if (!f.beautyVariance.empty())
        for (int c = 0; c < 3; ++c)
            extra.push_back(
                {std::string("variance.") + "RGB"[c], componentOf(f.beautyVariance, c), true});
    if (!f.coverage.empty()) extra.push_back({"coverage", floatsOf(f.coverage), true});
    for (int k = 0; k < kFieldCount; ++k)
        if (!f.fieldVariance[k].empty())
            extra.push_back({std::string("fieldVariance.") + kFieldNames[size_t(k)],
                             floatsOf(f.fieldVariance[k]), true});
    // The bookkeeping first: a frame file is only there when its bookkeeping is.
    writeBookkeepingPart(bookkeepingPath(path), f, header, extra);
    writeFramePart(path, f, header);
}

namespace {
struct OpenFrame {
    std::unique_ptr<OIIO::ImageInput> frame, bookkeeping;
    std::vector<int> frameChannel, bookkeepingChannel;  // file channel of each expected one
};

// OpenEXR 3.1 takes an attribute's declared size on trust: a damaged header whose string
// attribute claims a gigabyte has it allocate and clear a gigabyte before it fails (seconds,
// and more under a sanitizer). Before it sees the file: every attribute of every header must fit
// in what is left of the file.
// OpenEXR reads the value of a type it knows by the type, not by the size the attribute
// declares; the next attribute starts where that read ends. So that it reads the file as
// checkExrHeaders walks it, each value must take exactly its declared size. Types whose
// values hold sizes of their own that mcnr never writes (string vectors, previews, ID
// manifests) are refused.
template <typename Damaged>
void checkExrAttribute(std::ifstream& in, const std::string& name, const std::string& type,
                       uint64_t size, const Damaged& damaged) {
    static const std::map<std::string, uint64_t> kFixed = {
        {"box2i", 16},      {"box2f", 16},   {"chromaticities", 32},
        {"compression", 1}, {"double", 8},   {"envmap", 1},
        {"float", 4},       {"int", 4},      {"keycode", 28},
        {"lineOrder", 1},   {"m33f", 36},    {"m33d", 72},
        {"m44f", 64},       {"m44d", 128},   {"rational", 8},
        {"tiledesc", 9},    {"timecode", 8}, {"v2i", 8},
        {"v2f", 8},         {"v2d", 16},     {"v3i", 12},
        {"v3f", 12},        {"v3d", 24},     {"deepImageState", 1}};
    const auto wrongSize = [&] {
        damaged("header attribute " + name + " of type " + type + " declares " +
                std::to_string(size) + " bytes");
    };
    if (const auto fixed = kFixed.find(type); fixed != kFixed.end()) {
        if (size != fixed->second) wrongSize();
    } else if (type == "chlist") {
        // Channels up to an empty name: a name (null-terminated), then 16 bytes.
        const uint64_t end = uint64_t(in.tellg()) + size;
        while (true) {
            std::string channel;
            for (char c; in.get(c) && c != '\0';) channel += c;
            if (!in || uint64_t(in.tellg()) > end) wrongSize();
            if (channel.empty()) break;
            in.seekg(16, std::ios::cur);
        }
        if (uint64_t(in.tellg()) != end) wrongSize();
    } else if (type == "floatvector") {
        if (size % 4 != 0) wrongSize();
    } else if (type == "stringvector" || type == "preview" || type == "idmanifest") {
        damaged("header attribute " + name + " of type " + type + ", which mcnr does not write");
    }
    // Strings and types OpenEXR does not know are read as their declared number of bytes.
}

void checkExrHeaders(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::error_code ec;
    const uint64_t fileBytes = std::filesystem::file_size(path, ec);
    if (!in || ec) return;  // OpenImageIO's open says why
    auto damaged = [&](const std::string& what) {
        throw std::runtime_error(path + ": cannot read: " + what + " (truncated or damaged?)");
    };
    unsigned char head[8];
    if (!in.read(reinterpret_cast<char*>(head), sizeof head)) damaged("shorter than an EXR header");
    if (head[0] != 0x76 || head[1] != 0x2f || head[2] != 0x31 || head[3] != 0x01)
        damaged("not an OpenEXR file");
    const bool multipart = head[5] & 0x10;  // bit 12 of the version field
    auto readName = [&](std::string& s) {   // null-terminated, at most 255 bytes
        s.clear();
        for (char c; in.get(c);) {
            if (c == '\0') return;
            if (s.size() == 255) damaged("a header name longer than 255 bytes");
            s += c;
        }
        damaged("a header cut short");
    };
    std::string name, type;
    while (true) {
        while (true) {  // one header: attributes up to an empty name
            readName(name);
            if (name.empty()) break;
            readName(type);
            unsigned char b[4];
            if (!in.read(reinterpret_cast<char*>(b), sizeof b)) damaged("a header cut short");
            const int32_t size = int32_t(uint32_t(b[0]) | uint32_t(b[1]) << 8 |
                                         uint32_t(b[2]) << 16 | uint32_t(b[3]) << 24);
            const uint64_t at = uint64_t(in.tellg());
            if (size < 0 || uint64_t(size) > fileBytes - at)
                damaged("header attribute " + name + " declares " + std::to_string(size) +
                        " bytes, the file has " + std::to_string(fileBytes - at) + " left");
            checkExrAttribute(in, name, type, uint64_t(size), damaged);
            in.seekg(std::streamoff(at + uint64_t(size)));
        }
        if (!multipart) return;
        // A multi-part file's headers follow each other; an empty one ends them.
        const int next = in.peek();
        if (next == 0) return;
        if (next == std::char_traits<char>::eof()) damaged("a header cut short");
    }
}

// The OpenEXR reader alone, after checkExrHeaders: ImageInput::open would hand a file that it
// cannot read to every other reader OpenImageIO has (TIFF, PNG, FFmpeg, ...).
std::unique_ptr<OIIO::ImageInput> openExr(const std::string& path) {
    checkExrHeaders(path);
    auto in = OIIO::ImageInput::create("openexr");
    if (!in) throw std::runtime_error(path + ": cannot read: " + OIIO::geterror());
    OIIO::ImageSpec spec;
    if (!in->open(path, spec)) throw std::runtime_error(path + ": cannot read: " + in->geterror());
    return in;
}

std::vector<int> findChannels(const std::string& path, const OIIO::ImageSpec& spec,
                              const std::vector<std::string>& names, bool uint32) {
    std::vector<int> index(names.size());
    for (size_t c = 0; c < names.size(); ++c) {
        index[c] = spec.channelindex(names[c]);
        if (index[c] < 0) throw std::runtime_error(path + ": missing channel " + names[c]);
        if (uint32 && spec.channelformat(index[c]) != OIIO::TypeDesc::UINT32)
            throw std::runtime_error(path + ": channel " + names[c] + " is not uint32");
    }
    return index;
}

OpenFrame openFrameExr(const std::string& path) {
    OpenFrame o;
    o.frame = openExr(path);
    const OIIO::ImageSpec& spec = o.frame->spec();
    // The ids are the bookkeeping file's; IndexOB and the Cryptomatte ranks are for compositors.
    std::vector<std::string> names = frameChannelNames();
    names.resize(kIndexChannel);
    o.frameChannel = findChannels(path, spec, names, false);
    const std::string bpath = bookkeepingPath(path);
    o.bookkeeping = openExr(bpath);
    const OIIO::ImageSpec& b = o.bookkeeping->spec();
    o.bookkeepingChannel = findChannels(bpath, b, bookkeepingChannelNames(), true);
    if (b.width != spec.width || b.height != spec.height ||
        b.get_int_attribute("mcnr:frame", -1) != spec.get_int_attribute("mcnr:frame", -1) ||
        b.get_string_attribute("mcnr:render_key") != spec.get_string_attribute("mcnr:render_key"))
        throw std::runtime_error(bpath + ": expected the bookkeeping of " + path +
                                 " (the same size, frame and render key), found another's");
    return o;
}

// Before the pixels are allocated: a header that declares more than the file can hold (a
// truncated or damaged file) or than the machine has.
void checkDecodedSize(const std::string& path, uint64_t bytes) {
    // OpenEXR's codecs compress by less than this (deflate by at most 1032:1).
    constexpr uint64_t kMaxRatio = 4096;
    std::error_code ec;
    const uint64_t fileBytes = std::filesystem::file_size(path, ec);
    if (!ec && bytes > fileBytes * kMaxRatio)
        throw std::runtime_error(path + ": its header declares " + formatBytes(bytes) +
                                 " of pixels, more than a file of " + std::to_string(fileBytes) +
                                 " bytes can hold (truncated or damaged?)");
    checkMemory(bytes, path, "its pixels");
}

// Reads `in`'s pixels kExrBandRows rows at a time into `buffer` (all channels, in `format`, or
// each in its own with TypeUnknown), calling take(first pixel, pixels) after each band.
template <class T>
void readBands(OIIO::ImageInput& in, const std::string& path, OIIO::TypeDesc format,
               std::vector<T>& buffer, const std::function<void(size_t, size_t)>& take) {
    const OIIO::ImageSpec& spec = in.spec();
    const size_t width = size_t(spec.width);
    const size_t pixelBytes = format == OIIO::TypeUnknown ? spec.pixel_bytes(true)
                                                          : format.size() * size_t(spec.nchannels);
    buffer.resize((pixelBytes * width * kExrBandRows + sizeof(T) - 1) / sizeof(T));
    for (int y = 0; y < spec.height; y += kExrBandRows) {
        const int rows = std::min(kExrBandRows, spec.height - y);
        if (!in.read_scanlines(0, 0, spec.y + y, spec.y + y + rows, 0, 0, spec.nchannels, format,
                               buffer.data()))
            throw std::runtime_error(path + ": " + in.geterror());
        take(size_t(y) * width, size_t(rows) * width);
    }
}
}  // namespace

glm::ivec2 checkFrameExr(const std::string& path) {
    const OpenFrame o = openFrameExr(path);
    return {o.frame->spec().width, o.frame->spec().height};
}

Frame readFrameExr(const std::string& path) {
    OpenFrame o = openFrameExr(path);
    const OIIO::ImageSpec& spec = o.frame->spec();
    const int w = spec.width, h = spec.height;
    // Before the pixels are allocated (a damaged header can declare any size).
    const uint64_t pixels = uint64_t(w) * uint64_t(h);
    checkDecodedSize(path, uint64_t(spec.nchannels) * sizeof(float) * pixels);
    checkDecodedSize(bookkeepingPath(path),
                     uint64_t(o.bookkeeping->spec().pixel_bytes(true)) * pixels);
    Frame f(spec.get_int_attribute("mcnr:frame", 0), w, h);
    f.samplesPerPixel = std::max(0, spec.get_int_attribute("samplesPerPixel", 0));
    // OpenEXR stores the three floats as a v3f, whatever array type they were written with.
    const OIIO::ParamValue* a = spec.find_attribute("mcnr:ambient");
    if (a && a->type().basetype == OIIO::TypeDesc::FLOAT && a->type().basevalues() == 3)
        std::memcpy(&f.ambient[0], a->data(), 3 * sizeof(float));

    // Every channel as float (half widens exactly, float is copied), a band of rows at a time,
    // so that what is read is never a whole frame beside the frame (232 MB at 1080p).
    std::vector<float> px;
    readBands(*o.frame, path, OIIO::TypeDesc::FLOAT, px, [&](size_t first, size_t count) {
        for (size_t j = 0; j < count; ++j) {
            const size_t i = first + j;
            const float* p = &px[j * size_t(spec.nchannels)];
            auto fl = [&](int c) { return p[o.frameChannel[size_t(c)]]; };
            for (int c = 0; c < 3; ++c) f.beauty[i][c] = fl(c);
            f.alpha[i] = fl(3);
            for (int k = 0; k < kFieldCount; ++k)
                for (int c = 0; c < 3; ++c) f.fields[k][i][c] = fl(kFieldChannel + 3 * k + c);
            for (int c = 0; c < 3; ++c) f.normal[i][c] = fl(kNChannel + c);
            const float z = fl(kZChannel);
            f.z[i] = z == kBackgroundDepth ? std::numeric_limits<float>::infinity() : z;
        }
    });

    // The bookkeeping in each channel's own format: ids stay exact, no float is cast to an int.
    const std::string bpath = bookkeepingPath(path);
    const OIIO::ImageSpec& b = o.bookkeeping->spec();
    const size_t pixelBytes = b.pixel_bytes(true);
    std::vector<size_t> offset(size_t(b.nchannels));
    for (int c = 1; c < b.nchannels; ++c)
        offset[size_t(c)] = offset[size_t(c - 1)] + b.channelformat(c - 1).size();
    const int sppChannel = b.channelindex("spp");
    const bool hasSpp = sppChannel >= 0 && b.channelformat(sppChannel) == OIIO::TypeDesc::UINT32;
    if (hasSpp) f.sampleCount.resize(f.pixelCount());
    // Optional float channels: coverage, the fields' variances, a reference's variance of the
    // beauty's mean.
    auto floatChannel = [&](const std::string& name) {
        const int c = b.channelindex(name);
        return c >= 0 && b.channelformat(c) == OIIO::TypeDesc::FLOAT ? c : -1;
    };
    const int coverageChannel = floatChannel("coverage");
    if (coverageChannel >= 0) f.coverage.resize(f.pixelCount());
    std::array<int, kFieldCount> fieldVarianceChannel;
    for (int k = 0; k < kFieldCount; ++k) {
        fieldVarianceChannel[size_t(k)] =
            floatChannel(std::string("fieldVariance.") + kFieldNames[size_t(k)]);
        if (fieldVarianceChannel[size_t(k)] >= 0) f.fieldVariance[k].resize(f.pixelCount());
    }
    int varianceChannel[3];
    bool hasVariance = true;
    for (int c = 0; c < 3; ++c) {
        varianceChannel[c] = floatChannel(std::string("variance.") + "RGB"[c]);
        hasVariance = hasVariance && varianceChannel[c] >= 0;
    }
    if (hasVariance) f.beautyVariance.resize(f.pixelCount());

    std::vector<unsigned char> native;
    readBands(*o.bookkeeping, bpath, OIIO::TypeUnknown, native, [&](size_t first, size_t count) {
        for (size_t j = 0; j < count; ++j) {
            const size_t i = first + j;
            auto word = [&](int fileChannel, auto& out) {
                std::memcpy(&out, native.data() + j * pixelBytes + offset[size_t(fileChannel)], 4);
            };
            auto ui = [&](int c) {
                uint32_t v;
                word(o.bookkeepingChannel[size_t(c)], v);
                return v;
            };
            f.id[i] = ui(0);
            for (int k = 0; k < kIdChannels; ++k) {
                f.occluders[i].ids[k] = ui(kOccluderChannel + k);
                f.mirrored[i].ids[k] = ui(kMirroredChannel + k);
            }
            f.lightMask[i] = ui(kLightsChannel);
            if (hasSpp) word(sppChannel, f.sampleCount[i]);
            if (coverageChannel >= 0) word(coverageChannel, f.coverage[i]);
            for (int k = 0; k < kFieldCount; ++k)
                if (fieldVarianceChannel[size_t(k)] >= 0)
                    word(fieldVarianceChannel[size_t(k)], f.fieldVariance[k][i]);
            if (hasVariance)
                for (int c = 0; c < 3; ++c) word(varianceChannel[c], f.beautyVariance[i][c]);
        }
    });
    return f;
}

std::vector<std::string> acceptanceChannelNames() {
    std::vector<std::string> names;
    for (const char* field : kFieldNames)
        for (const char* what : {"accepted", "dropped.id", "dropped.offscreen", "dropped.sv",
                                 "dropped.occluded", "dropped.unpredictable"})
            names.push_back(std::string(field) + "." + what);
    return names;
}

void writeDenoisedExr(const std::string& path, const DenoisedFrame& d, const ExrHeader& header) {
    const std::vector<std::string> names = acceptanceChannelNames();
    std::vector<ExtraChannel> extra;
    for (int k = 0; k < kFieldCount; ++k) {
        const FieldAcceptance& a = d.acceptance[size_t(k)];
        if (a.idMismatch.size() != a.accepted.size())
            throw std::invalid_argument(path + ": the frame was denoised without its drop reasons");
        for (const std::vector<uint8_t>* v :
             {&a.accepted, &a.idMismatch, &a.offscreen, &a.singular, &a.occluded, &a.unpredictable})
            extra.push_back({names[extra.size()], wordsOf(*v)});
    }
    writeFrameExr(path, d.frame, header, extra);
}

void writePng(const std::string& path, int w, int h, int channels,
              const std::vector<uint8_t>& pixels) {
    OIIO::ImageSpec spec(w, h, channels, OIIO::TypeDesc::UINT8);
    // The fastest deflate: at 1920x1080 a PNG took 0.6 s more at OIIO's default level 6, for
    // files 21% smaller; `mcnr run` writes three a frame.
    spec.attribute("png:compressionLevel", 1);
    writeAtomically(path, [&](const std::string& tmp) {
        auto out = OIIO::ImageOutput::create(tmp);
        if (!out)
            throw std::runtime_error(path + ": cannot create a PNG writer: " + OIIO::geterror());
        if (!out->open(tmp, spec) || !out->write_image(OIIO::TypeDesc::UINT8, pixels.data()) ||
            !out->close())
            throw std::runtime_error(path + ": " + out->geterror());
    });
}

void writeAcceptancePng(const std::string& path, const DenoisedFrame& d, int window) {
    const int w = d.frame.width, h = d.frame.height, gap = 2;
    const int stripW = kFieldCount * w + (kFieldCount - 1) * gap;
    std::vector<uint8_t> px(size_t(stripW) * h, 64);
    for (int k = 0; k < kFieldCount; ++k)
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const int accepted = d.acceptance[size_t(k)].accepted[size_t(y) * w + x];
                px[size_t(y) * stripW + size_t(k * (w + gap) + x)] = uint8_t(std::lround(
                    255.0 * std::clamp(accepted - 1, 0, window - 1) / std::max(1, window - 1)));
            }
    writePng(path, stripW, h, 1, px);
}

FileAttributes readFileAttributes(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) return {};
    std::unique_ptr<OIIO::ImageInput> in;
    try {
        in = openExr(path);
    } catch (const std::runtime_error&) {
        (void)OIIO::geterror();  // clear it: an unreadable file is just not reused
        return {};
    }
    FileAttributes attributes;
    for (const OIIO::ParamValue& p : in->spec().extra_attribs) {
        const std::string name = p.name().string();
        if (name.rfind("mcnr:", 0) == 0 && p.type() == OIIO::TypeDesc::STRING)
            attributes[name.substr(5)] = p.get_string();
    }
    return attributes;
}

// Both files carry the key; a frame file whose bookkeeping is missing or another's has none.
std::string readRenderKey(const std::string& path) {
    const FileAttributes a = readFileAttributes(path);
    const auto key = a.find("render_key");
    if (key == a.end() || readFileAttributes(bookkeepingPath(path))["render_key"] != key->second)
        return {};
    return key->second;
}

FileAttributes costAttributes(uint64_t rays, double seconds) {
    char s[64];
    std::snprintf(s, sizeof s, "%.17g", seconds);
    return {{"rays", std::to_string(rays)}, {"seconds", s}};
}

Frame reuseOrRender(Renderer& renderer, int frame, const std::string& dir, bool& reused,
                    FrameStats* stats, const TileProgress& progress, FileAttributes attributes) {
    const std::string path = dir.empty() ? "" : framePath(dir, frame, "exr");
    const std::string key = renderKey(renderer.scene(), frame);
    reused = !path.empty() && !key.empty() && readRenderKey(path) == key;
    if (reused) {
        // A file cut short or damaged since keeps its header and key: rendered again.
        try {
            return readFrameExr(path);
        } catch (const std::exception&) {
            (void)OIIO::geterror();
            reused = false;
        }
    }
    FrameStats own;
    if (!stats) stats = &own;
    Frame f = renderer.renderFrame(frame, stats, progress);
    if (!path.empty()) {
        std::filesystem::create_directories(dir);
        ExrHeader header = exrHeaderFor(renderer, key, ColourDepth::Float, stats->seconds);
        header.attributes = std::move(attributes);
        header.attributes.merge(costAttributes(stats->rays(), stats->seconds));
        writeFrameExr(path, f, header);
        writeBeautyPng(framePath(dir, frame, "png"), f);
    }
    return f;
}

void writeBeautyPng(const std::string& path, const Frame& f) {
    const size_t n = f.pixelCount();
    std::vector<uint8_t> rgb(n * 3);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 4096), [&](const auto& r) {
        for (size_t i = r.begin(); i < r.end(); ++i) {
            for (int c = 0; c < 3; ++c) {
                // Clamp, then the sRGB transfer curve.
                const float b = f.beauty[i][c];
                float v = std::isfinite(b) ? std::clamp(b, 0.0f, 1.0f) : 0.0f;
                v = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
                rgb[i * 3 + size_t(c)] = uint8_t(std::lround(v * 255.0f));
            }
        }
    });
    writePng(path, f.width, f.height, 3, rgb);
}

std::string framePath(const std::string& dir, int frame, const char* extension) {
    char name[64];
    std::snprintf(name, sizeof name, "frame_%04d.%s", frame, extension);
    return (std::filesystem::path(dir) / name).string();
}

namespace {
using nlohmann::json;

json matrixJson(const glm::mat4& m) {
    json a = json::array();
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) a.push_back(m[c][r]);
    return a;
}
glm::mat4 matrixFrom(const json& a, const std::string& where) {
    if (!a.is_array() || a.size() != 16)
        throw std::runtime_error(where + ": expected 16 numbers (column-major)");
    glm::mat4 m;
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) {
            const json& v = a[size_t(c * 4 + r)];
            if (!v.is_number() || !std::isfinite(v.get<float>()))
                throw std::runtime_error(where + ": expected 16 finite numbers, found " + v.dump());
            m[c][r] = v.get<float>();
        }
    return m;
}
}  // namespace

Sequence sequenceOf(const Renderer& renderer) {
    const Scene& scene = renderer.scene();
    Sequence s;
    s.scene = scene.path;
    s.width = scene.settings.width;
    s.height = scene.settings.height;
    s.framesPerSecond = scene.settings.framesPerSecond;
    for (const Object& o : scene.objects) s.objectNames.push_back(o.name);
    for (const SphereLight& l : scene.lights) s.lightNames.push_back(l.name);
    for (int f = 0; f < scene.settings.frameCount; ++f) s.frames.push_back(renderer.transforms(f));
    if (!scene.path.empty()) s.renderKeys = renderKeys(scene, 0, scene.settings.frameCount);
    return s;
}

void writeSequence(const std::string& path, const Sequence& s) {
    json j;
    j["scene"] = s.scene;
    j["width"] = s.width;
    j["height"] = s.height;
    j["fps"] = s.framesPerSecond;
    j["matrix_layout"] =
        "column-major 4x4; view: world->camera, projection: camera->clip (OpenGL), "
        "viewport: NDC->pixels (y down), model: model->world";
    json objects = json::array();
    for (size_t i = 0; i < s.objectNames.size(); ++i)
        objects.push_back({{"id", i + 1}, {"name", s.objectNames[i]}});
    j["objects"] = objects;
    j["lights"] = s.lightNames;
    json frames = json::array();
    for (size_t f = 0; f < s.frames.size(); ++f) {
        const FrameTransforms& t = s.frames[f];
        json fr;
        fr["frame"] = f;
        fr["time"] = float(f) / s.framesPerSecond;
        fr["view"] = matrixJson(t.view);
        fr["projection"] = matrixJson(t.projection);
        fr["viewport"] = matrixJson(t.viewport());
        json models = json::object();
        for (size_t id = 1; id < t.model.size(); ++id)
            models[std::to_string(id)] = matrixJson(t.model[id]);
        fr["models"] = models;
        json lights = json::array();
        for (const glm::mat4& m : t.light) lights.push_back(matrixJson(m));
        fr["lights"] = lights;
        if (!s.renderKeys.empty()) fr["render_key"] = s.renderKeys[f];
        // Ids of the objects no model matrix predicts (skinned, morphed); absent: none.
        json deforming = json::array();
        for (size_t id = 0; id < t.deforming.size(); ++id)
            if (t.deforming[id]) deforming.push_back(id);
        if (!deforming.empty()) fr["deforming"] = deforming;
        frames.push_back(fr);
    }
    j["frames"] = frames;
    writeTextFile(path, j.dump(1) + "\n");
}

Sequence readSequence(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error(path + ": cannot open");
    json j;
    try {
        j = json::parse(in);
        Sequence s;
        s.scene = j.at("scene").get<std::string>();
        s.width = j.at("width").get<int>();
        s.height = j.at("height").get<int>();
        s.framesPerSecond = j.at("fps").get<float>();
        for (const json& o : j.at("objects"))
            s.objectNames.push_back(o.at("name").get<std::string>());
        s.lightNames = j.at("lights").get<std::vector<std::string>>();
        for (const json& fr : j.at("frames")) {
            const std::string where = path + ": /frames/" + std::to_string(s.frames.size());
            FrameTransforms t;
            t.width = s.width;
            t.height = s.height;
            t.view = matrixFrom(fr.at("view"), where + "/view");
            t.projection = matrixFrom(fr.at("projection"), where + "/projection");
            t.model.assign(s.objectNames.size() + 1, glm::mat4(1.0f));
            for (size_t id = 1; id <= s.objectNames.size(); ++id)
                t.model[id] = matrixFrom(fr.at("models").at(std::to_string(id)),
                                         where + "/models/" + std::to_string(id));
            for (const json& l : fr.at("lights"))
                t.light.push_back(matrixFrom(l, where + "/lights"));
            if (fr.contains("render_key")) {
                if (s.renderKeys.size() != s.frames.size())
                    throw std::runtime_error(where + "/render_key: expected one in every frame");
                s.renderKeys.push_back(fr["render_key"].get<std::string>());
            } else if (!s.renderKeys.empty()) {
                throw std::runtime_error(where + ": expected a render_key as in frame 0");
            }
            if (fr.contains("deforming")) {
                t.deforming.assign(s.objectNames.size() + 1, 0);
                for (const json& id : fr.at("deforming")) {
                    const size_t i = id.get<size_t>();
                    if (i == 0 || i > s.objectNames.size())
                        throw std::runtime_error(where + "/deforming: expected object ids 1-" +
                                                 std::to_string(s.objectNames.size()) + ", found " +
                                                 id.dump());
                    t.deforming[i] = 1;
                }
            }
            s.frames.push_back(std::move(t));
        }
        return s;
    } catch (const nlohmann::json::exception& e) {
        throw std::runtime_error(path + ": " + e.what());
    }
}

}  // namespace mcnr
