// The Keys/Parker piecewise cubic interpolation kernel (paper eq. 4), and the 2x2 singular
// value decomposition the warped kernel and the sharpness test need (eq. 8-14).
#pragma once

#include <cmath>
#include <glm/glm.hpp>

namespace mcnr {

// H(x) for a < 0 (the paper uses a = -0.75): positive on (0, 1), negative on (1, 2).
// Both pieces are evaluated and one is selected: no branch to mispredict per tap. T is float,
// or a vector of floats (denoise/simd.h), whose comparisons select lane by lane.
template <class T>
inline T keysCubic(T x, float a) {
    x = x < 0.0f ? -x : x;
    const T inner = ((a + 2.0f) * x - (a + 3.0f)) * x * x + 1.0f;
    const T outer = ((a * x - 5.0f * a) * x + 8.0f * a) * x - 4.0f * a;
    const T v = x < 1.0f ? inner : outer;
    return x < 2.0f ? v : T{};
}

// A = U diag(sigma) V^T with sigma.x >= sigma.y >= 0. U and V are rotations (V may include a
// reflection when det A < 0, so that sigma stays non-negative).
struct Svd2 {
    glm::mat2 u{1.0f};
    glm::vec2 sigma{1.0f};
    glm::mat2 v{1.0f};
};

// Singular values from the eigenvalues of B = A^T A (eq. 11-14).
inline glm::vec2 singularValues(const glm::mat2& a) {
    const glm::mat2 b = glm::transpose(a) * a;
    const float b11 = b[0][0], b22 = b[1][1], b12 = b[1][0];
    const float root = std::sqrt((b11 - b22) * (b11 - b22) + 4.0f * b12 * b12);
    const float l1 = 0.5f * (b11 + b22 + root);
    const float l2 = std::max(0.0f, 0.5f * (b11 + b22 - root));
    return {std::sqrt(l1), std::sqrt(l2)};
}

inline Svd2 svd(const glm::mat2& a) {
    Svd2 r;
    const glm::mat2 b = glm::transpose(a) * a;
    // The eigenvectors of A^T A are V's columns; its rotation angle theta is half the angle of
    // (b11 - b22, 2 b12), taken by the half-angle formulas (no trigonometry: this runs per
    // pixel and predictor). theta is in (-pi/2, pi/2], so cos(theta) >= 0.
    const float X = b[0][0] - b[1][1], Y = 2.0f * b[1][0];
    const float r2 = std::sqrt(X * X + Y * Y);
    const float cos2 = r2 > 0.0f ? X / r2 : 1.0f;
    const float c = std::sqrt(std::max(0.0f, 0.5f * (1.0f + cos2)));
    const float s = std::copysign(std::sqrt(std::max(0.0f, 0.5f * (1.0f - cos2))), Y);
    r.v = glm::mat2(c, s, -s, c);  // columns (c, s) and (-s, c)
    const glm::mat2 av = a * r.v;  // = U diag(sigma)
    r.sigma = {glm::length(av[0]), glm::length(av[1])};
    glm::vec2 u0 = r.sigma.x > 1e-20f ? av[0] / r.sigma.x : glm::vec2(1, 0);
    glm::vec2 u1 = r.sigma.y > 1e-20f ? av[1] / r.sigma.y : glm::vec2(-u0.y, u0.x);
    if (r.sigma.y > r.sigma.x) {  // order the values, swapping V's columns with them
        std::swap(r.sigma.x, r.sigma.y);
        std::swap(u0, u1);
        r.v = glm::mat2(r.v[1], r.v[0]);
    }
    r.u = glm::mat2(u0, u1);
    return r;
}

}  // namespace mcnr
