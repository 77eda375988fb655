#include "compare_command.h"

#include <cstdio>
#include <memory>

#include "tools/frame_io.h"
#include "tools/metrics.h"
#include "tools/render_options.h"

namespace mcnr {
namespace {

struct CompareCommand {
    std::string image, reference, maskFrom;
};

int run(const CompareCommand& cmd) {
    Frame a, b;
    try {
        a = readFrameExr(cmd.image);
        b = readFrameExr(cmd.reference);
    } catch (const std::exception& e) {
        throw InputError(e.what());
    }
    if (a.width != b.width || a.height != b.height)
        throw InputError(cmd.image + ": expected the size of " + cmd.reference + " (" +
                         std::to_string(b.width) + "x" + std::to_string(b.height) + "), found " +
                         std::to_string(a.width) + "x" + std::to_string(a.height));
    const std::string& maskPath = cmd.maskFrom.empty() ? cmd.image : cmd.maskFrom;
    glm::ivec2 maskSize{0};
    std::vector<uint8_t> mask = predictableMaskFromExr(maskPath, &maskSize);
    if (!cmd.maskFrom.empty() && mask.empty())
        throw InputError(cmd.maskFrom +
                         ": expected the denoiser's acceptance channels, found none");
    if (!mask.empty() && mask.size() != a.pixelCount())
        throw InputError(maskPath + ": expected a mask of " + std::to_string(a.width) + "x" +
                         std::to_string(a.height) + " pixels, found " + std::to_string(maskSize.x) +
                         "x" + std::to_string(maskSize.y));
    size_t predictable = 0;
    for (uint8_t m : mask) predictable += m;
    // A reference with a variance channel (from `mcnr reference`) also gives the SNR with its
    // own noise taken out of the error, for the beauty.
    const bool corrected = !b.beautyVariance.empty();
    std::printf("%-16s %-12s %10s %10s%s\n", "region", "channel", "snr_db", "psnr_db",
                corrected ? " snr_refcorr_db" : "");
    for (const Comparison& c : compareFrames(a, b, mask.empty() ? nullptr : &mask)) {
        std::printf("%-16s %-12s %10.3f %10.3f", regionName(c.region), c.channel.c_str(),
                    c.sums.snrDb(), c.sums.psnrDb());
        if (corrected && c.channel == "beauty") std::printf(" %14.3f", c.sums.snrDbCorrected());
        std::printf("\n");
    }
    if (!mask.empty())
        std::printf("predictable pixels: %zu of %zu (%.1f%%)\n", predictable, mask.size(),
                    100.0 * predictable / mask.size());
    return 0;
}

}  // namespace

void addCompareCommand(CLI::App& app, int& exitCode) {
    auto cmd = std::make_shared<CompareCommand>();
    CLI::App* sub = app.add_subcommand("compare", "SNR and PSNR of an image against a reference");
    sub->add_option("image", cmd->image, "The frame to measure (EXR)")
        ->type_name("IMAGE")
        ->required();
    sub->add_option("reference", cmd->reference, "The reference frame (EXR)")
        ->type_name("REFERENCE")
        ->required();
    sub->add_option("--mask-from", cmd->maskFrom,
                    "A denoised EXR whose acceptance channels say which pixels are predictable "
                    "(default: the image)")
        ->type_name("EXR");
    sub->footer(
        "Example:\n  mcnr compare mcnr-run/final/frame_0015.exr mcnr-run/reference/frame_0015.exr "
        "--mask-from mcnr-run/denoised/frame_0015.exr\n"
        "  prints the SNR and PSNR of the beauty and every field, whole frame and by region");
    sub->callback([cmd, &exitCode] { exitCode = run(*cmd); });
}

}  // namespace mcnr
