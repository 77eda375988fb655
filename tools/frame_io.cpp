#include "frame_io.h"

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "tools/memory.h"
#include "tools/output_dir.h"
#include "tools/render_options.h"

namespace mcnr {
namespace {

constexpr int kIdChannels = IdSet::kCapacity;
const char* kAxes[3] = {"X", "Y", "Z"};
const char* kRgb[3] = {"R", "G", "B"};

// Channel layout: how many there are and which hold uint32.
constexpr int kFloatRgbChannels = 3 * (1 + kFieldCount);  // beauty + fields
constexpr int kIdChannel = kFloatRgbChannels;
constexpr int kZChannel = kIdChannel + 1;
constexpr int kNChannel = kZChannel + 1;
constexpr int kOccluderChannel = kNChannel + 3;
constexpr int kMirroredChannel = kOccluderChannel + kIdChannels;
constexpr int kLightsChannel = kMirroredChannel + kIdChannels;
constexpr int kChannelCount = kLightsChannel + 1;

bool isUintChannel(int c) {
    return c == kIdChannel || c >= kOccluderChannel;
}

uint32_t floatBits(float f) {
    uint32_t u;
    std::memcpy(&u, &f, 4);
    return u;
}

}  // namespace

std::vector<std::string> frameChannelNames() {
    std::vector<std::string> names = {"R", "G", "B"};
    for (const char* field : kFieldNames)
        for (const char* c : kRgb) names.push_back(std::string(field) + "." + c);
    names.push_back("id");
    names.push_back("Z");
    for (const char* a : kAxes) names.push_back(std::string("N.") + a);
    for (int i = 0; i < kIdChannels; ++i) names.push_back("occluders." + std::to_string(i));
    for (int i = 0; i < kIdChannels; ++i) names.push_back("mirrored." + std::to_string(i));
    names.push_back("lights");
    return names;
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

void writeFrameExr(const std::string& path, const Frame& f, std::vector<ExtraChannel> extra,
                   const std::string& renderKey, const FileAttributes& attributes) {
    const size_t n = f.pixelCount();
    if (!f.sampleCount.empty()) extra.push_back({"spp", f.sampleCount});
    if (!f.beautyVariance.empty())
        for (int c = 0; c < 3; ++c) {
            ExtraChannel v{std::string("variance.") + "RGB"[c], std::vector<uint32_t>(n), true};
            for (size_t i = 0; i < n; ++i) v.values[i] = floatBits(f.beautyVariance[i][c]);
            extra.push_back(std::move(v));
        }
    auto addFloats = [&](const std::string& name, const std::vector<float>& values) {
        if (values.empty()) return;
        ExtraChannel v{name, std::vector<uint32_t>(n), true};
        for (size_t i = 0; i < n; ++i) v.values[i] = floatBits(values[i]);
        extra.push_back(std::move(v));
    };
    addFloats("coverage", f.coverage);
    for (int k = 0; k < kFieldCount; ++k)
        addFloats(std::string("fieldVariance.") + kFieldNames[size_t(k)], f.fieldVariance[k]);
    const size_t total = kChannelCount + extra.size();
    std::vector<uint32_t> data(n * total);
    for (size_t i = 0; i < n; ++i) {
        uint32_t* px = &data[i * total];
        for (size_t e = 0; e < extra.size(); ++e) px[kChannelCount + e] = extra[e].values[i];
        for (int c = 0; c < 3; ++c) px[c] = floatBits(f.beauty[i][c]);
        for (int k = 0; k < kFieldCount; ++k)
            for (int c = 0; c < 3; ++c) px[3 + 3 * k + c] = floatBits(f.fields[k][i][c]);
        px[kIdChannel] = f.id[i];
        px[kZChannel] = floatBits(f.z[i]);
        for (int c = 0; c < 3; ++c) px[kNChannel + c] = floatBits(f.normal[i][c]);
        for (int k = 0; k < kIdChannels; ++k) {
            px[kOccluderChannel + k] = f.occluders[i].ids[k];
            px[kMirroredChannel + k] = f.mirrored[i].ids[k];
        }
        px[kLightsChannel] = f.lightMask[i];
    }
    OIIO::ImageSpec spec(f.width, f.height, int(total), OIIO::TypeDesc::FLOAT);
    spec.channelnames = frameChannelNames();
    for (const ExtraChannel& e : extra) spec.channelnames.push_back(e.name);
    spec.channelformats.assign(total, OIIO::TypeDesc::UINT32);
    for (int c = 0; c < kChannelCount; ++c)
        if (!isUintChannel(c)) spec.channelformats[size_t(c)] = OIIO::TypeDesc::FLOAT;
    for (size_t e = 0; e < extra.size(); ++e)
        if (extra[e].isFloat) spec.channelformats[kChannelCount + e] = OIIO::TypeDesc::FLOAT;
    // zip at level 1: a quarter faster to write than the default level, 5% larger.
    spec.attribute("compression", "zip:1");
    spec.attribute("mcnr:frame", f.index);
    spec.attribute("mcnr:ambient", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 3), &f.ambient[0]);
    if (!renderKey.empty()) spec.attribute("mcnr:render_key", renderKey);
    for (const auto& [name, value] : attributes) spec.attribute("mcnr:" + name, value);

    writeAtomically(path, [&](const std::string& tmp) {
        auto out = OIIO::ImageOutput::create(tmp);
        if (!out)
            throw std::runtime_error(path + ": cannot create an EXR writer: " + OIIO::geterror());
        // TypeUnknown: the buffer is in each channel's own format (all 4 bytes wide here).
        if (!out->open(tmp, spec) || !out->write_image(OIIO::TypeUnknown, data.data()) ||
            !out->close())
            throw std::runtime_error(path + ": " + out->geterror());
    });
}

namespace {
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

std::unique_ptr<OIIO::ImageInput> openFrameExr(const std::string& path,
                                               std::vector<int>& fileChannel) {
    auto in = openExr(path);
    const OIIO::ImageSpec& spec = in->spec();
    const std::vector<std::string> names = frameChannelNames();
    fileChannel.resize(names.size());
    for (size_t c = 0; c < names.size(); ++c) {
        fileChannel[c] = spec.channelindex(names[c]);
        if (fileChannel[c] < 0) throw std::runtime_error(path + ": missing channel " + names[c]);
        if (isUintChannel(int(c)) && spec.channelformat(fileChannel[c]) != OIIO::TypeDesc::UINT32)
            throw std::runtime_error(path + ": channel " + names[c] + " is not uint32");
    }
    return in;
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
}  // namespace

glm::ivec2 checkFrameExr(const std::string& path) {
    std::vector<int> fileChannel;
    const auto in = openFrameExr(path, fileChannel);
    return {in->spec().width, in->spec().height};
}

Frame readFrameExr(const std::string& path) {
    std::vector<int> fileChannel;
    auto in = openFrameExr(path, fileChannel);
    const OIIO::ImageSpec& spec = in->spec();
    // One read in each channel's own format: ids stay exact, and no float is cast to an int.
    const size_t pixelBytes = spec.pixel_bytes(true);
    checkDecodedSize(path, uint64_t(pixelBytes) * uint64_t(spec.width) * uint64_t(spec.height));
    std::vector<unsigned char> native(pixelBytes * size_t(spec.width) * size_t(spec.height));
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeUnknown, native.data()))
        throw std::runtime_error(path + ": " + in->geterror());
    std::vector<size_t> offset(size_t(spec.nchannels));
    for (int c = 1; c < spec.nchannels; ++c)
        offset[size_t(c)] = offset[size_t(c - 1)] + spec.channelformat(c - 1).size();

    Frame f(spec.get_int_attribute("mcnr:frame", 0), spec.width, spec.height);
    // OpenEXR stores the three floats as a v3f, whatever array type they were written with.
    const OIIO::ParamValue* a = spec.find_attribute("mcnr:ambient");
    if (a && a->type().basetype == OIIO::TypeDesc::FLOAT && a->type().basevalues() == 3)
        std::memcpy(&f.ambient[0], a->data(), 3 * sizeof(float));
    for (size_t i = 0; i < f.pixelCount(); ++i) {
        const unsigned char* px = native.data() + i * pixelBytes;
        auto fl = [&](int c) {
            const int fc = fileChannel[size_t(c)];
            float v;
            OIIO::convert_pixel_values(spec.channelformat(fc), px + offset[size_t(fc)],
                                       OIIO::TypeDesc::FLOAT, &v, 1);
            return v;
        };
        auto ui = [&](int c) {
            uint32_t v;
            std::memcpy(&v, px + offset[size_t(fileChannel[size_t(c)])], sizeof v);
            return v;
        };
        for (int c = 0; c < 3; ++c) f.beauty[i][c] = fl(c);
        for (int k = 0; k < kFieldCount; ++k)
            for (int c = 0; c < 3; ++c) f.fields[k][i][c] = fl(3 + 3 * k + c);
        f.id[i] = ui(kIdChannel);
        f.z[i] = fl(kZChannel);
        for (int c = 0; c < 3; ++c) f.normal[i][c] = fl(kNChannel + c);
        for (int k = 0; k < kIdChannels; ++k) {
            f.occluders[i].ids[k] = ui(kOccluderChannel + k);
            f.mirrored[i].ids[k] = ui(kMirroredChannel + k);
        }
        f.lightMask[i] = ui(kLightsChannel);
    }
    // A reference's sample counts.
    const int sppChannel = spec.channelindex("spp");
    if (sppChannel >= 0 && spec.channelformat(sppChannel) == OIIO::TypeDesc::UINT32) {
        f.sampleCount.resize(f.pixelCount());
        for (size_t i = 0; i < f.pixelCount(); ++i)
            std::memcpy(&f.sampleCount[i],
                        native.data() + i * pixelBytes + offset[size_t(sppChannel)],
                        sizeof(uint32_t));
    }
    // Optional float channels: coverage, the fields' variances.
    auto readFloats = [&](const std::string& name, std::vector<float>& out) {
        const int c = spec.channelindex(name);
        if (c < 0 || spec.channelformat(c) != OIIO::TypeDesc::FLOAT) return;
        out.resize(f.pixelCount());
        for (size_t i = 0; i < f.pixelCount(); ++i)
            std::memcpy(&out[i], native.data() + i * pixelBytes + offset[size_t(c)], sizeof(float));
    };
    readFloats("coverage", f.coverage);
    for (int k = 0; k < kFieldCount; ++k)
        readFloats(std::string("fieldVariance.") + kFieldNames[size_t(k)], f.fieldVariance[k]);
    // A reference's variance of the beauty's mean.
    int varianceChannel[3];
    bool hasVariance = true;
    for (int c = 0; c < 3; ++c) {
        varianceChannel[c] = spec.channelindex(std::string("variance.") + "RGB"[c]);
        hasVariance = hasVariance && varianceChannel[c] >= 0 &&
                      spec.channelformat(varianceChannel[c]) == OIIO::TypeDesc::FLOAT;
    }
    if (hasVariance) {
        f.beautyVariance.resize(f.pixelCount());
        for (size_t i = 0; i < f.pixelCount(); ++i)
            for (int c = 0; c < 3; ++c)
                std::memcpy(&f.beautyVariance[i][c],
                            native.data() + i * pixelBytes + offset[size_t(varianceChannel[c])],
                            sizeof(float));
    }
    return f;
}

std::vector<std::string> acceptanceChannelNames() {
    std::vector<std::string> names;
    for (const char* field : kFieldNames)
        for (const char* what :
             {"accepted", "dropped.id", "dropped.offscreen", "dropped.sv", "dropped.occluded",
              "dropped.unpredictable"})
            names.push_back(std::string(field) + "." + what);
    return names;
}

void writeDenoisedExr(const std::string& path, const DenoisedFrame& d,
                      const std::string& renderKey) {
    const std::vector<std::string> names = acceptanceChannelNames();
    std::vector<ExtraChannel> extra;
    for (int k = 0; k < kFieldCount; ++k) {
        const FieldAcceptance& a = d.acceptance[size_t(k)];
        for (const std::vector<uint8_t>* v :
             {&a.accepted, &a.idMismatch, &a.offscreen, &a.singular, &a.occluded, &a.unpredictable})
            extra.push_back({names[extra.size()], std::vector<uint32_t>(v->begin(), v->end())});
    }
    writeFrameExr(path, d.frame, extra, renderKey);
}

void writePng(const std::string& path, int w, int h, int channels,
              const std::vector<uint8_t>& pixels) {
    OIIO::ImageSpec spec(w, h, channels, OIIO::TypeDesc::UINT8);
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

std::string readRenderKey(const std::string& path) {
    const FileAttributes a = readFileAttributes(path);
    const auto key = a.find("render_key");
    return key == a.end() ? std::string() : key->second;
}

Frame reuseOrRender(Renderer& renderer, int frame, const std::string& dir, bool& reused,
                    FrameStats* stats, const TileProgress& progress) {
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
    Frame f = renderer.renderFrame(frame, stats, progress);
    if (!path.empty()) {
        std::filesystem::create_directories(dir);
        writeFrameExr(path, f, {}, key);
        writeBeautyPng(framePath(dir, frame, "png"), f);
    }
    return f;
}

void writeBeautyPng(const std::string& path, const Frame& f) {
    const size_t n = f.pixelCount();
    std::vector<uint8_t> rgb(n * 3);
    for (size_t i = 0; i < n; ++i) {
        for (int c = 0; c < 3; ++c) {
            // Clamp, then the sRGB transfer curve.
            float v = std::isfinite(f.beauty[i][c]) ? std::clamp(f.beauty[i][c], 0.0f, 1.0f) : 0.0f;
            v = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
            rgb[i * 3 + size_t(c)] = uint8_t(std::lround(v * 255.0f));
        }
    }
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
