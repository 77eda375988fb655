// Spherical area lights: directions sampled uniformly in the solid angle of the cap the
// light subtends from a point, so E = integral L cos(theta) d(omega) is estimated without bias
// by L cos(theta) V Omega (pdf = 1 / Omega, Omega = 2 pi (1 - cos theta_max)).
#pragma once

#include <algorithm>
#include <cmath>
#include <glm/glm.hpp>

#include "renderer/scene.h"

namespace mcnr {

// (cos 2 pi u, sin 2 pi u) for u in [0, 1), by odd/even minimax polynomials on a quarter
// turn: absolute error below 2e-7, no libm call, the same bits on every platform. Inline and
// branch-free: it runs once per shadow ray, in loops that vectorise.
inline glm::vec2 cosSinTwoPi(float u) {
    // Reduce to x in [-pi/4, pi/4] around the nearest quarter turn q, then rotate by q.
    const float quarters = u * 4.0f;
    const float q = std::floor(quarters + 0.5f);
    const float x = (quarters - q) * float(M_PI / 2);
    const float x2 = x * x;
    // Taylor-minimax coefficients, ample for |x| <= pi/4.
    const float s =
        x * (1.0f + x2 * (-1.6666667e-1f +
                          x2 * (8.3333310e-3f + x2 * (-1.9840874e-4f + x2 * 2.7525562e-6f))));
    const float c =
        1.0f + x2 * (-0.5f + x2 * (4.1666638e-2f + x2 * (-1.3888397e-3f + x2 * 2.4760495e-5f)));
    // Quarter turns 0 to 3 give (c, s), (-s, c), (-c, -s), (s, -c).
    const int quarter = int(q) & 3;
    const bool odd = quarter & 1;
    const float a = odd ? s : c, b = odd ? c : s;
    return {quarter == 1 || quarter == 2 ? -a : a, quarter >= 2 ? -b : b};
}

struct LightSample {
    glm::vec3 direction;  // unit, from the shading point towards the light
    float distance;       // to the light's surface along direction
};

// The cone of directions from one shading point to one light; built once per point and
// sampled many times. Inline and branch-free, so that the integrator's loops over the samples
// of all lights vectorise.
class SphereLightCone {
  public:
    SphereLightCone(const WorldSphereLight& light, const glm::vec3& point)
        : toCenter_(light.center - point),
          d2_(glm::dot(toCenter_, toCenter_)),
          r2_(light.radius * light.radius) {
        w_ = toCenter_ / std::sqrt(d2_);
        // 1 - cos(theta_max) written as sin^2 / (1 + cos) keeps precision for small lights.
        const float sin2Max = r2_ / d2_;
        const float cosMax = std::sqrt(std::max(0.0f, 1.0f - sin2Max));
        oneMinusCosMax_ = sin2Max / (1.0f + cosMax);
        solidAngle_ = 2.0f * float(M_PI) * oneMinusCosMax_;
        // Orthonormal basis around w (Duff et al. 2017).
        const float sign = std::copysign(1.0f, w_.z);
        const float a = -1.0f / (sign + w_.z);
        const float b = w_.x * w_.y * a;
        t1_ = glm::vec3(1.0f + sign * w_.x * w_.x * a, sign * b, -sign * w_.x);
        t2_ = glm::vec3(b, sign + w_.y * w_.y * a, -w_.y);
    }

    // False when the point is inside the light: there is no cap to sample (and the rest of the
    // cone is meaningless).
    bool valid() const { return !(d2_ <= r2_); }
    // True when no direction of the cap is above the plane with normal n:
    // n.w <= -sin(theta_max), i.e. n.(c - p) <= -r. Cheap, so it is tested before building a cone.
    static bool belowHorizon(const WorldSphereLight& light, const glm::vec3& point,
                             const glm::vec3& n) {
        return glm::dot(n, light.center - point) <= -light.radius;
    }
    float solidAngle() const { return solidAngle_; }
    LightSample sample(const glm::vec2& u) const {
        const float oneMinusCos = u.x * oneMinusCosMax_;
        const float cosTheta = 1.0f - oneMinusCos;
        const float sinTheta = std::sqrt(std::max(0.0f, oneMinusCos * (2.0f - oneMinusCos)));
        const glm::vec2 cs = cosSinTwoPi(u.y);
        LightSample s;
        s.direction = (sinTheta * cs.x) * t1_ + (sinTheta * cs.y) * t2_ + cosTheta * w_;
        // Nearest intersection with the sphere along the direction.
        const float b = glm::dot(toCenter_, s.direction);
        s.distance = b - std::sqrt(std::max(0.0f, b * b - (d2_ - r2_)));
        return s;
    }

  private:
    template <int>
    friend class SphereLightConeLanes;
    SphereLightCone() = default;

    glm::vec3 toCenter_;
    float d2_, r2_;
    glm::vec3 w_, t1_, t2_;
    float oneMinusCosMax_, solidAngle_;
};

// The cones of up to kWidth lights from one point, a lane each (structure of arrays): built
// once per light in one loop and sampled many times in others, loops that all vectorise.
template <int kWidth>
class SphereLightConeLanes {
  public:
    void set(int i, const SphereLightCone& c) {
        toCenterX_[i] = c.toCenter_.x;
        toCenterY_[i] = c.toCenter_.y;
        toCenterZ_[i] = c.toCenter_.z;
        d2_[i] = c.d2_;
        r2_[i] = c.r2_;
        wX_[i] = c.w_.x;
        wY_[i] = c.w_.y;
        wZ_[i] = c.w_.z;
        t1X_[i] = c.t1_.x;
        t1Y_[i] = c.t1_.y;
        t1Z_[i] = c.t1_.z;
        t2X_[i] = c.t2_.x;
        t2Y_[i] = c.t2_.y;
        t2Z_[i] = c.t2_.z;
        oneMinusCosMax_[i] = c.oneMinusCosMax_;
        solidAngle_[i] = c.solidAngle_;
    }
    SphereLightCone get(int i) const {
        SphereLightCone c;
        c.toCenter_ = {toCenterX_[i], toCenterY_[i], toCenterZ_[i]};
        c.d2_ = d2_[i];
        c.r2_ = r2_[i];
        c.w_ = {wX_[i], wY_[i], wZ_[i]};
        c.t1_ = {t1X_[i], t1Y_[i], t1Z_[i]};
        c.t2_ = {t2X_[i], t2Y_[i], t2Z_[i]};
        c.oneMinusCosMax_ = oneMinusCosMax_[i];
        c.solidAngle_ = solidAngle_[i];
        return c;
    }

  private:
    float toCenterX_[kWidth], toCenterY_[kWidth], toCenterZ_[kWidth], d2_[kWidth], r2_[kWidth];
    float wX_[kWidth], wY_[kWidth], wZ_[kWidth], t1X_[kWidth], t1Y_[kWidth], t1Z_[kWidth];
    float t2X_[kWidth], t2Y_[kWidth], t2Z_[kWidth], oneMinusCosMax_[kWidth], solidAngle_[kWidth];
};

// Irradiance at a point with normal n from an unoccluded sphere light, estimated from `count`
// samples with the estimator above (for tests: the closed form is pi L (r/d)^2 overhead).
glm::vec3 estimateIrradiance(const WorldSphereLight& light, const glm::vec3& point,
                             const glm::vec3& n, int count, uint64_t seed);

}  // namespace mcnr
