#include <catch2/catch.hpp>
#include <cmath>

#include "tools/metrics.h"

using namespace mcnr;

TEST_CASE("SNR and PSNR match a hand computation", "[metrics]") {
    const Image3 reference = {{1, 1, 1}, {2, 2, 2}};
    const Image3 image = {{1, 1, 1}, {2, 2, 3}};
    const ErrorSums all = errorSums(image, reference);
    CHECK(all.signal == 15.0);  // 3 * 1 + 3 * 4
    CHECK(all.error == 1.0);
    CHECK(all.values == 6u);
    CHECK(all.snrDb() == Approx(10.0 * std::log10(15.0)));  // 11.761 dB
    CHECK(all.psnrDb() ==
          Approx(10.0 * std::log10(4.0 / (1.0 / 6.0))));  // peak 2, MSE 1/6: 13.802 dB
    const std::vector<uint8_t> first = {1, 0};
    CHECK(std::isinf(errorSums(image, reference, &first).snrDb()));
    const std::vector<uint8_t> second = {0, 1};
    CHECK(errorSums(image, reference, &second).snrDb() == Approx(10.0 * std::log10(12.0)));
}

TEST_CASE("a pixel is predictable only when no field dropped a predictor", "[metrics]") {
    DenoisedFrame d;
    d.frame = Frame(0, 3, 1);
    for (FieldAcceptance& a : d.acceptance) {
        a.accepted = {9, 9, 9};
        a.idMismatch = a.offscreen = a.singular = a.occluded = a.unpredictable = {0, 0, 0};
    }
    d.acceptance[int(Field::Spot)].unpredictable[1] = 8;
    d.acceptance[int(Field::Albedo)].singular[2] = 1;
    CHECK(predictableMask(d) == std::vector<uint8_t>{1, 0, 0});
}
