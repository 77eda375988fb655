#include <catch2/catch.hpp>

#include "renderer/sampler.h"

using namespace mcnr;

TEST_CASE("samples are uniform in the unit interval with the right moments", "[sampler]") {
    const int n = 200000;
    double sum = 0.0, sum2 = 0.0;
    int bins[16] = {};
    for (int i = 0; i < n; ++i) {
        Sampler s(3, 1, uint64_t(i), 0);
        const float u = s.get1D();
        REQUIRE(u >= 0.0f);
        REQUIRE(u < 1.0f);
        sum += u;
        sum2 += double(u) * u;
        ++bins[int(u * 16)];
    }
    CHECK(sum / n == Approx(0.5).margin(3e-3));
    CHECK(sum2 / n - (sum / n) * (sum / n) == Approx(1.0 / 12).margin(1e-3));
    // Chi-square with 15 degrees of freedom: 37.7 is its 0.1% point.
    double chi2 = 0.0;
    for (int b : bins) chi2 += (b - n / 16.0) * (b - n / 16.0) / (n / 16.0);
    CHECK(chi2 < 37.7);
}

TEST_CASE("samples depend on every counter and on nothing else", "[sampler]") {
    Sampler a(1, 2, 3, 4), b(1, 2, 3, 4);
    for (int d = 0; d < 8; ++d) CHECK(a.get1D() == b.get1D());
    const float base = Sampler(1, 2, 3, 4).get1D();
    CHECK(Sampler(9, 2, 3, 4).get1D() != base);
    CHECK(Sampler(1, 9, 3, 4).get1D() != base);
    CHECK(Sampler(1, 2, 9, 4).get1D() != base);
    CHECK(Sampler(1, 2, 3, 9).get1D() != base);
}

TEST_CASE("successive dimensions are uncorrelated", "[sampler]") {
    const int n = 100000;
    double sxy = 0.0;
    for (int i = 0; i < n; ++i) {
        Sampler s(0, 0, uint64_t(i), 0);
        const double x = s.get1D() - 0.5, y = s.get1D() - 0.5;
        sxy += x * y;
    }
    // Correlation coefficient: standard error 1/sqrt(n) = 0.003.
    CHECK(sxy / n * 12.0 == Approx(0.0).margin(0.015));
}
