// mcnr_same_pixels A B FIRST LAST [STAGE...]: exit 0 when A/STAGE/frame_NNNN.exr and
// B/STAGE/frame_NNNN.exr, and their bookkeeping files frame_NNNN.mcnr.exr, have the same
// channels and bit-identical pixels for every frame of
// FIRST..LAST and every stage (default noisy denoised final); else names each difference on
// stderr and exits 1. One process for all the files: the shell tests compare dozens of frames.
#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <string>
#include <vector>

namespace {
bool readNative(const std::string& path, OIIO::ImageSpec& spec, std::vector<unsigned char>& px) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        std::fprintf(stderr, "%s: cannot read: %s\n", path.c_str(), OIIO::geterror().c_str());
        return false;
    }
    spec = in->spec();
    px.resize(spec.image_bytes(true));
    return in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeUnknown, px.data());
}
bool sameFile(const std::string& pathA, const std::string& pathB) {
    OIIO::ImageSpec sa, sb;
    std::vector<unsigned char> a, b;
    return readNative(pathA, sa, a) && readNative(pathB, sb, b) &&
           sa.channelnames == sb.channelnames && sa.width == sb.width && sa.height == sb.height &&
           a == b;
}
}  // namespace

int main(int argc, char** argv) {
    if (argc < 5) {
        std::fprintf(stderr, "usage: %s A B FIRST LAST [STAGE...]\n", argv[0]);
        return 2;
    }
    std::vector<std::string> stages(argv + 5, argv + argc);
    if (stages.empty()) stages = {"noisy", "denoised", "final"};
    int differ = 0, compared = 0;
    for (const std::string& stage : stages)
        for (int f = std::stoi(argv[3]); f <= std::stoi(argv[4]); ++f) {
            char name[64], bookkeeping[64];
            std::snprintf(name, sizeof name, "/%s/frame_%04d.exr", stage.c_str(), f);
            std::snprintf(bookkeeping, sizeof bookkeeping, "/%s/frame_%04d.mcnr.exr", stage.c_str(),
                          f);
            const bool same =
                sameFile(argv[1] + std::string(name), argv[2] + std::string(name)) &&
                sameFile(argv[1] + std::string(bookkeeping), argv[2] + std::string(bookkeeping));
            ++compared;
            if (!same) {
                std::fprintf(stderr, "%s differs\n", name + 1);
                ++differ;
            }
        }
    std::printf("%d of %d frames identical\n", compared - differ, compared);
    return differ ? 1 : 0;
}
