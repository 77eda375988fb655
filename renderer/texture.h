// Image textures looked up through OpenImageIO's TextureSystem (its MIP-mapping, filtering and
// cache), at a surface's UV. glTF base-colour textures are sRGB-encoded: they are decoded to
// linear RGB after the lookup.
#pragma once

#include <OpenImageIO/ustring.h>

#include <glm/glm.hpp>
#include <string>

namespace mcnr {

enum class TextureWrap { Repeat, Clamp, Mirror };

class ImageTexture {
  public:
    // `file` is an image OpenImageIO can read; it is opened on the first lookup.
    ImageTexture(std::string file, TextureWrap wrapS, TextureWrap wrapT);

    // Linear RGB at (u, v), glTF convention ((0, 0) is the image's top-left corner). No
    // derivatives are known at a hit, so the finest MIP level is filtered bilinearly.
    glm::vec3 rgbAt(glm::vec2 uv) const;
    const std::string& file() const { return file_; }

  private:
    std::string file_;
    OIIO::ustring name_;  // file_, as the TextureSystem looks it up
    TextureWrap wrapS_, wrapT_;
};

// Whether OpenImageIO can open `file` as an image (for the loader's errors), and why not.
bool imageReadable(const std::string& file, std::string& why);

}  // namespace mcnr
