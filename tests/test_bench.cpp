// `mcnr bench`: the sweep's tables on tiny scenes, the equal-time interpolation and the plots.
#include <catch2/catch.hpp>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "test_helpers.h"
#include "tools/bench.h"

using namespace mcnr;

namespace {

std::string readText(const std::filesystem::path& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

BenchConfig tinyConfig(std::vector<int> spps) {
    BenchConfig config;
    config.frames = {2};
    config.spps = std::move(spps);
    config.denoise.window = 3;
    return config;
}

Scene tinyScene(int width, int height) {
    Scene scene = test::smallPaperScene("paper-wood.json", width, height);
    scene.settings.frameCount = 5;
    return scene;
}

// Well-formed XML, as far as an SVG of ours needs: one root element named `root`, every tag
// closed in order, attribute values quoted, no '<' or bare '&' in text. Returns "" or the fault.
std::string xmlFault(const std::string& x, const std::string& root) {
    std::vector<std::string> open;
    bool rootSeen = false;
    size_t i = 0;
    while (i < x.size()) {
        if (x[i] == '&') {
            const size_t semi = x.find(';', i);
            if (semi == std::string::npos || semi - i > 6) return "bare & at " + std::to_string(i);
            i = semi + 1;
            continue;
        }
        if (x[i] != '<') {
            if (open.empty() && !std::isspace(static_cast<unsigned char>(x[i])))
                return "text outside the root at " + std::to_string(i);
            ++i;
            continue;
        }
        const bool closing = i + 1 < x.size() && x[i + 1] == '/';
        size_t j = i + (closing ? 2 : 1);
        std::string name;
        while (j < x.size() &&
               (std::isalnum(static_cast<unsigned char>(x[j])) || x[j] == '-' || x[j] == ':'))
            name += x[j++];
        if (name.empty()) return "a tag without a name at " + std::to_string(i);
        char quote = 0;
        for (; j < x.size(); ++j) {
            if (quote) {
                if (x[j] == quote)
                    quote = 0;
                else if (x[j] == '<')
                    return "'<' in an attribute of " + name;
            } else if (x[j] == '"' || x[j] == '\'') {
                quote = x[j];
            } else if (x[j] == '>') {
                break;
            } else if (x[j] == '=' &&
                       (j + 1 >= x.size() || (x[j + 1] != '"' && x[j + 1] != '\''))) {
                return "an unquoted attribute in " + name;
            }
        }
        if (j >= x.size()) return "unterminated tag " + name;
        const bool selfClosing = x[j - 1] == '/';
        if (closing) {
            if (open.empty() || open.back() != name) return "</" + name + "> closes nothing open";
            open.pop_back();
        } else {
            if (open.empty()) {
                if (rootSeen) return "a second root element " + name;
                if (name != root) return "the root is " + name;
                rootSeen = true;
            }
            if (!selfClosing) open.push_back(name);
        }
        i = j + 1;
    }
    if (!open.empty()) return "<" + open.back() + "> is never closed";
    return rootSeen ? "" : "no root element";
}

std::vector<BenchPoint> syntheticPoints() {
    std::vector<BenchPoint> points;
    for (const char* method : {"brute", "mcnr"})
        for (int spp : {1, 2, 4, 8})
            for (Region r : {Region::All, Region::Predictable, Region::NotPredictable}) {
                const bool m = method == std::string("mcnr");
                points.push_back({method, spp, r, 15.0 + 3.0 * std::log2(spp) + (m ? 6.0 : 0.0),
                                  1e6 * spp, (m ? 0.4 : 0.1) * spp});
            }
    return points;
}

}  // namespace

TEST_CASE("the bench sweep writes a row for every method spp and region", "[bench]") {
    std::vector<size_t> partialSizes;  // the points handed over after each spp
    BenchConfig config = tinyConfig({1, 2});
    config.extendBrute = false;  // the sweep's points only
    const BenchResult result = runBench(tinyScene(8, 6), config, [&](const BenchResult& sofar) {
        partialSizes.push_back(sofar.points.size());
    });
    CHECK(partialSizes == std::vector<size_t>{6, 12});  // 2 methods x 3 regions per spp
    CHECK(result.points.size() == 12);
    const auto dir = std::filesystem::temp_directory_path() / "mcnr_test_bench_sweep";
    std::filesystem::remove_all(dir);
    writeBenchResults(dir.string(), result, {"test"});
    std::istringstream csv(readText(dir / "snr_vs_spp.csv"));
    std::string line;
    std::getline(csv, line);
    CHECK(line == "method,spp,region,snr_db,rays,seconds,snr_refcorr_db");
    std::set<std::string> rows;
    while (std::getline(csv, line)) {
        // method,spp,region: the first three fields.
        size_t end = 0;
        for (int k = 0; k < 3; ++k) end = line.find(',', end) + 1;
        rows.insert(line.substr(0, end - 1));
    }
    CHECK(rows.size() == 12);
    for (const char* method : {"brute", "mcnr"})
        for (const char* spp : {"1", "2"})
            for (const char* region : {"all", "predictable", "not_predictable"})
                CHECK(rows.count(std::string(method) + "," + spp + "," + region) == 1);
    for (const char* file : {"equal_time.csv", "snr_vs_spp.svg", "snr_vs_seconds.svg", "bench.md"})
        CHECK(std::filesystem::exists(dir / file));
    // mcnr costs at least the base render's rays.
    for (const BenchPoint& p : result.points) CHECK(p.rays > 0);
    std::filesystem::remove_all(dir);
}

TEST_CASE("brute-force SNR rises with spp", "[bench]") {
    const BenchResult result = runBench(tinyScene(32, 24), tinyConfig({1, 8}));
    double snr1 = 0, snr8 = 0;
    for (const BenchPoint& p : result.points)
        if (p.method == "brute" && p.region == Region::All) (p.spp == 1 ? snr1 : snr8) = p.snrDb;
    // 8x the samples is 9 dB for unbiased noise; the reference's own noise takes some of it.
    CHECK(snr8 > snr1 + 5.0);
}

TEST_CASE("equal time interpolates mcnr in log seconds and leaves points outside its range empty",
          "[bench]") {
    const auto rows = equalTime(syntheticPoints());
    REQUIRE(rows.size() == 4);
    // brute 1, 2 spp take 0.1, 0.2 s: faster than mcnr at 1 spp (0.4 s).
    CHECK_FALSE(rows[0].mcnrSnrDb);
    CHECK_FALSE(rows[1].mcnrSnrDb);
    // brute 4 spp (0.4 s) is mcnr 1 spp; brute 8 spp (0.8 s) is mcnr 2 spp.
    REQUIRE(rows[2].mcnrSnrDb);
    CHECK(*rows[2].mcnrSnrDb == Approx(21.0));
    REQUIRE(rows[3].mcnrSnrDb);
    CHECK(*rows[3].mcnrSnrDb == Approx(24.0));
    // Half-way in log time between 0.4 and 0.8 s is half-way in dB.
    std::vector<BenchPoint> points = syntheticPoints();
    for (BenchPoint& p : points)
        if (p.method == "brute") p.seconds *= std::sqrt(2.0);
    CHECK(*equalTime(points)[2].mcnrSnrDb == Approx(22.5));
}

TEST_CASE("the bench plots are well-formed SVG naming both methods", "[bench]") {
    CHECK(xmlFault("<svg><g/></svg>", "svg").empty());
    CHECK_FALSE(xmlFault("<svg><g></svg>", "svg").empty());
    CHECK_FALSE(xmlFault("<svg a=1/>", "svg").empty());
    const auto dir = std::filesystem::temp_directory_path() / "mcnr_test_bench_plots";
    std::filesystem::remove_all(dir);
    writeBenchResults(dir.string(), BenchResult{syntheticPoints(), 0.0}, {});
    for (const char* file : {"snr_vs_spp.svg", "snr_vs_seconds.svg"}) {
        const std::string svg = readText(dir / file);
        INFO(file);
        CHECK(xmlFault(svg, "svg") == "");
        CHECK(svg.find("xmlns=\"http://www.w3.org/2000/svg\"") != std::string::npos);
        CHECK(svg.find(">brute all<") != std::string::npos);
        CHECK(svg.find(">mcnr all<") != std::string::npos);
    }
    std::filesystem::remove_all(dir);
}

TEST_CASE("brute force is measured at more spp until one falls within mcnr's seconds", "[bench]") {
    // Brute force takes 0.1 s per spp; mcnr's measured range is [2.5, 3.0] s.
    std::vector<BenchPoint> points;
    auto brute = [&](int spp) { points.push_back({"brute", spp, Region::All, 0, 0, 0.1 * spp}); };
    for (int spp : {1, 2, 4, 8}) brute(spp);
    std::vector<int> measured;
    while (auto spp = nextBruteSpp(points, 2.5, 3.0, 4096)) {
        measured.push_back(*spp);
        brute(*spp);
        REQUIRE(measured.size() < 10);
    }
    // 16 (1.6 s) and 32 (3.2 s) by doubling, then sqrt(16 * 32) = 23 (2.3 s) and
    // sqrt(23 * 32) = 27 (2.7 s), which is inside.
    CHECK(measured == std::vector<int>{16, 32, 23, 27});
    // Already inside, dearer throughout, capped, or no integer spp left between: nothing.
    CHECK_FALSE(nextBruteSpp(points, 0.05, 0.15, 4096));
    CHECK_FALSE(nextBruteSpp(points, 0.01, 0.05, 4096));
    CHECK_FALSE(nextBruteSpp({{"brute", 8, Region::All, 0, 0, 0.8}}, 2.5, 3.0, 8));
    CHECK_FALSE(
        nextBruteSpp({{"brute", 2, Region::All, 0, 0, 0.2}, {"brute", 3, Region::All, 0, 0, 0.3}},
                     0.25, 0.26, 4096));
}

TEST_CASE("the equal-time table is not empty when brute force's sweep is cheaper than mcnr",
          "[bench]") {
    // A sweep of 1, 2 and 8 spp: mcnr (render, denoise, supersample) at 1 spp costs more than
    // the brute-force render at a few spp, so brute force may need more spp for an equal-time
    // row. mcnr's seconds span about 7 spp of rendering, so an integer spp of brute force falls
    // inside them even when the machine's load moves the times (a sweep to 4 spp spanned only
    // 3, and failed once under ASan with the suite running on both cores).
    BenchConfig config = tinyConfig({1, 2, 8});
    const BenchResult result = runBench(tinyScene(24, 18), config);
    const auto rows = equalTime(result.points);
    int filled = 0;
    for (const EqualTimeRow& r : rows) filled += bool(r.mcnrSnrDb);
    CHECK(filled >= 1);
    // The extra points are brute force's; mcnr is measured at the sweep's spp only.
    for (const BenchPoint& p : result.points)
        if (p.method == "mcnr") CHECK(p.spp <= 8);
}

TEST_CASE("the summary of several scenes has a row per scene and spp", "[bench]") {
    std::vector<BenchPoint> other = syntheticPoints();
    for (BenchPoint& p : other) p.snrDb += p.method == std::string("mcnr") ? 1.0 : 0.0;
    const std::vector<SceneBench> scenes = {{"a", {syntheticPoints(), 0.0}}, {"b", {other, 0.0}}};
    std::istringstream csv(benchSummaryCsv(scenes));
    std::string line;
    std::getline(csv, line);
    CHECK(line.rfind("scene,spp,brute_all_db,mcnr_all_db,difference_all_db,", 0) == 0);
    std::vector<std::string> lines;
    while (std::getline(csv, line)) lines.push_back(line);
    REQUIRE(lines.size() == 8);
    // syntheticPoints: mcnr is 6 dB above brute force at every spp; scene b 7 dB.
    CHECK(lines[0].rfind("a,1,15.000,21.000,6.000,15.000,21.000,6.000,0.1000,0.4000,1.000", 0) ==
          0);
    CHECK(lines[7].rfind("b,8,24.000,31.000,7.000,", 0) == 0);
    // Equal time: brute 4 spp (0.4 s) is mcnr 1 spp in both scenes.
    const std::string eq = equalTimeSummaryCsv(scenes);
    CHECK(eq.rfind("scene,brute_spp,seconds,brute_snr_db,mcnr_snr_db,difference_db,note\n", 0) ==
          0);
    CHECK(eq.find("\na,4,0.4000,21.000,21.000,0.000,\n") != std::string::npos);
    CHECK(eq.find("\nb,4,0.4000,21.000,22.000,1.000,\n") != std::string::npos);
    CHECK(eq.find("\nb,1,0.1000,15.000,,,faster than mcnr's cheapest point\n") !=
          std::string::npos);
    const auto dir = std::filesystem::temp_directory_path() / "mcnr_test_bench_summary";
    std::filesystem::remove_all(dir);
    writeBenchSummary(dir.string(), scenes, {"note"});
    for (const char* file : {"summary.md", "summary.csv", "summary_equal_time.csv"})
        CHECK(std::filesystem::exists(dir / file));
    CHECK(readText(dir / "summary.md").find("| b | 4 | 0.400 | 21.00 | 22.00 | +1.00 |") !=
          std::string::npos);
    std::filesystem::remove_all(dir);
}
