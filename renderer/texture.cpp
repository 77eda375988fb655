#include "texture.h"

#include <OpenImageIO/imageio.h>
#include <OpenImageIO/texture.h>

#include <cmath>

namespace mcnr {
namespace {

OIIO::TextureSystem& textureSystem() {
    // One per process, shared by every texture and thread (it is thread-safe).
    static OIIO::TextureSystem* ts = OIIO::TextureSystem::create(false);
    return *ts;
}

OIIO::TextureOpt::Wrap oiioWrap(TextureWrap w) {
    switch (w) {
        case TextureWrap::Clamp:
            return OIIO::TextureOpt::WrapClamp;
        case TextureWrap::Mirror:
            return OIIO::TextureOpt::WrapMirror;
        case TextureWrap::Repeat:
            break;
    }
    return OIIO::TextureOpt::WrapPeriodic;
}

float srgbToLinear(float c) {
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

}  // namespace

ImageTexture::ImageTexture(std::string file, TextureWrap wrapS, TextureWrap wrapT)
    : file_(std::move(file)), name_(file_), wrapS_(wrapS), wrapT_(wrapT) {}

glm::vec3 ImageTexture::rgbAt(glm::vec2 uv) const {
    OIIO::TextureOpt opt;
    opt.swrap = oiioWrap(wrapS_);
    opt.twrap = oiioWrap(wrapT_);
    opt.fill = 1.0f;  // a grey image's missing channels
    float rgb[3] = {1.0f, 1.0f, 1.0f};
    // OpenImageIO's t runs down the image, as glTF's v does.
    if (!textureSystem().texture(name_, opt, uv.x, uv.y, 0, 0, 0, 0, 3, rgb))
        return glm::vec3(1.0f);  // unreadable: checked when the scene loads
    return {srgbToLinear(rgb[0]), srgbToLinear(rgb[1]), srgbToLinear(rgb[2])};
}

bool imageReadable(const std::string& file, std::string& why) {
    auto in = OIIO::ImageInput::open(file);
    if (!in) {
        why = OIIO::geterror();
        if (why.empty()) why = "cannot open it as an image";
        return false;
    }
    return true;
}

}  // namespace mcnr
