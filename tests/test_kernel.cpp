#include <catch2/catch.hpp>

#include "denoise/kernel.h"

using namespace mcnr;

TEST_CASE("the Keys cubic interpolates and is a partition of unity", "[kernel]") {
    for (float a : {-0.5f, -0.75f, -1.0f}) {
        CHECK(keysCubic(0.0f, a) == 1.0f);
        CHECK(keysCubic(1.0f, a) == Approx(0.0f).margin(1e-6));
        CHECK(keysCubic(-1.0f, a) == Approx(0.0f).margin(1e-6));
        CHECK(keysCubic(2.0f, a) == 0.0f);
        CHECK(keysCubic(2.5f, a) == 0.0f);
        CHECK(keysCubic(0.5f, a) > 0.0f);  // positive on (0, 1)
        CHECK(keysCubic(1.5f, a) < 0.0f);  // negative on (1, 2) for a < 0
        CHECK(keysCubic(0.3f, a) == keysCubic(-0.3f, a));
        // Continuous at 1 (both pieces vanish) and the weights of a shifted grid sum to 1.
        CHECK(keysCubic(0.9999f, a) == Approx(keysCubic(1.0001f, a)).margin(1e-3));
        for (float t : {0.0f, 0.1f, 0.37f, 0.5f, 0.81f}) {
            float sum = 0.0f;
            for (int k = -2; k <= 2; ++k) sum += keysCubic(t - float(k), a);
            CHECK(sum == Approx(1.0f).epsilon(1e-6));
        }
    }
    // a = -0.75 at 0.5: (a+2)/8 - (a+3)/4 + 1 = 0.15625 - 0.5625 + 1.
    CHECK(keysCubic(0.5f, -0.75f) == Approx(0.59375f));
}

TEST_CASE("2x2 singular values follow eq. 13 and the SVD reconstructs the matrix", "[kernel]") {
    const glm::mat2 scale(3.0f, 0.0f, 0.0f, 0.5f);
    const glm::vec2 s = singularValues(scale);
    CHECK(s.x == Approx(3.0f));
    CHECK(s.y == Approx(0.5f));
    const float c = std::cos(0.7f), sn = std::sin(0.7f);
    const glm::mat2 rot(c, sn, -sn, c),
        rot2(std::cos(-1.9f), std::sin(-1.9f), -std::sin(-1.9f), std::cos(-1.9f));
    for (const glm::mat2& a :
         {rot * scale * rot2, glm::mat2(1.0f, 2.0f, 3.0f, 4.0f), glm::mat2(0.2f, -1.3f, 0.7f, 0.1f),
          glm::mat2(-1.0f, 0.0f, 0.0f, 1.0f)}) {
        const Svd2 d = svd(a);
        const glm::mat2 back = d.u * glm::mat2(d.sigma.x, 0, 0, d.sigma.y) * glm::transpose(d.v);
        for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j) CHECK(back[i][j] == Approx(a[i][j]).margin(1e-5));
        CHECK(d.sigma.x >= d.sigma.y);
        CHECK(d.sigma.y >= 0.0f);
        const glm::vec2 s2 = singularValues(a);
        CHECK(d.sigma.x == Approx(s2.x).epsilon(1e-5));
        CHECK(d.sigma.y == Approx(s2.y).margin(1e-5));
    }
    const glm::vec2 rs = singularValues(rot * scale * rot2);
    CHECK(rs.x == Approx(3.0f).epsilon(1e-5));
    CHECK(rs.y == Approx(0.5f).epsilon(1e-5));
}
