#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <stdexcept>

#include "tools/metrics.h"
#include "tools/report.h"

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

TEST_CASE("metrics.csv leaves a figure empty where its region has no pixels", "[metrics]") {
    ReportFrame f;
    f.frame = 7;
    f.rays = 1000;
    f.seconds = 0.25;
    RegionFigures all;
    all.pixels = 12;
    all.snrNoisy = 10;
    all.snrDenoised = 12;
    all.snrFinal = 20;
    all.psnrFinal = 30;
    all.snrFinalRefcorr = std::numeric_limits<double>::quiet_NaN();  // no variance
    RegionFigures empty;
    empty.region = Region::NotPredictable;
    empty.snrNoisy = empty.snrFinal = std::numeric_limits<double>::infinity();
    f.regions = {all, empty};
    const std::string csv = metricsCsv({f});
    CHECK(csv.find("inf") == std::string::npos);
    CHECK(csv.find("nan") == std::string::npos);
    CHECK(csv.find("7,all,10.000,12.000,20.000,30.000,1000,0.250,,12,,,\n") != std::string::npos);
    CHECK(csv.find("7,not_predictable,,,,,1000,0.250,,0,,,\n") != std::string::npos);
    f.bruteSpp = 2;
    f.bruteRays = 990;
    f.regions[0].snrBrute = 15;
    CHECK(metricsCsv({f}).find("7,all,10.000,12.000,20.000,30.000,1000,0.250,,12,2,990,15.000\n") !=
          std::string::npos);
}

TEST_CASE("report.html says 'no pixels' for an empty region and labels every panel", "[report]") {
    const auto dir = std::filesystem::temp_directory_path() / "mcnr_test_report_empty_region";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    Frame noisy(3, 4, 3), reference(3, 4, 3);
    for (size_t p = 0; p < noisy.pixelCount(); ++p) {
        noisy.beauty[p] = glm::vec3(0.5f + 0.01f * float(p));
        reference.beauty[p] = glm::vec3(0.5f);
    }
    ReportFrame f;
    f.frame = 3;
    f.width = 4;
    f.height = 3;
    RegionFigures all, empty;
    all.pixels = 12;
    empty.region = Region::NotPredictable;
    f.regions = {all, empty};
    Report report;
    report.scene = "test.json";
    report.frames = {f};
    report.stages = {{"render", 1.5, "2.00 Mrays/s"}};
    writeSideBySide(dir.string(), 3, noisy, noisy, reference);
    writeReport(dir.string(), report);
    std::ifstream in(dir / "report.html");
    const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    CHECK(html.find("<td>0</td><td colspan=\"6\" class=\"name\">no pixels</td>") !=
          std::string::npos);
    CHECK(html.find("inf") == std::string::npos);
    CHECK(html.find("<span>noisy</span><span>final</span><span>reference</span><span>error</span>"
                    "<span>supersampled</span>") != std::string::npos);
    CHECK(html.find("<td class=\"name\">render</td><td>1.5</td>") != std::string::npos);
    CHECK(std::filesystem::exists(dir / "side_by_side_0003.png"));
    CHECK(html.find("width=\"28\" height=\"3\"") != std::string::npos);  // 5 panels, 4 gaps
    std::filesystem::remove_all(dir);
}

TEST_CASE("a mask of another size than the images is refused, not read past", "[metrics]") {
    const Image3 image(6, glm::vec3(1.0f)), reference(6, glm::vec3(2.0f));
    const std::vector<uint8_t> shortMask(4, 1);
    CHECK_THROWS_AS(errorSums(image, reference, &shortMask), std::invalid_argument);
    CHECK_THROWS_AS(errorSums(Image3(5), reference), std::invalid_argument);
    Frame a(0, 3, 2), b(0, 3, 2);
    CHECK_THROWS_AS(compareFrames(a, b, &shortMask), std::invalid_argument);
}
