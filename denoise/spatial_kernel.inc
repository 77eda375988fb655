// The spatial stage's kernels, built once per instruction set by spatial_filter.cpp
// (denoise/isa_builds.inc): no include guard, no includes.

// The weights of a block's 25 taps that do not depend on the field: the B3 kernel, the id (0
// across ids, off the image and on mixed pixels), the normals (max(0, cos)^e, by squaring
// when e is the default 128) and the depth.
[[gnu::always_inline]] inline void geometryWeights(const Pass& pass, size_t p0, bool powerOf128,
                                                   Floats (&out)[kTaps]) {
    const Guide& g = pass.guide;
    const SpatialFilterOptions& o = pass.options;
    const ptrdiff_t stride = g.grid.stride;
    const Ints id = simd::loadInts(&g.id[p0]);
    const Floats nx = simd::load(&g.nx[p0]), ny = simd::load(&g.ny[p0]), nz = simd::load(&g.nz[p0]),
                 z = simd::load(&g.z[p0]), gradX = simd::load(&g.gradX[p0]),
                 gradY = simd::load(&g.gradY[p0]);
    const simd::Mask centreIsTap = id != Ints{} + int32_t(kNoTap);
    // The depth's scale depends on the tap only through |dx| and |dy|: 9 divisions, not 25.
    Floats inverseScale[3][3];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            const float along = float(i * pass.step), across = float(j * pass.step);
            inverseScale[i][j] =
                1.0f / simd::max(o.sigmaDepth * (gradX * along + gradY * across) + 1e-3f * z,
                                 simd::broadcast(1e-30f));
        }
    for (int t = 0; t < kTaps; ++t) {
        const int dy = t / 5 - 2, dx = t % 5 - 2;
        const size_t q = size_t(ptrdiff_t(p0) + (dy * stride + dx) * pass.step);
        const float kernel = kB3[dy + 2] * kB3[dx + 2];
        const Floats cosine =
            nx * simd::load(&g.nx[q]) + ny * simd::load(&g.ny[q]) + nz * simd::load(&g.nz[q]);
        Floats power = simd::min(cosine, simd::broadcast(1.0f));
        if (powerOf128)
            for (int i = 0; i < 7; ++i) power *= power;
        else
            for (int l = 0; l < kLanes; ++l) power[l] = std::pow(power[l], o.sigmaNormal);
        const Floats depthTerm =
            simd::abs(z - simd::load(&g.z[q])) * inverseScale[std::abs(dx)][std::abs(dy)];
        const Floats weight = kernel * power * simd::negativeExp(depthTerm);
        const simd::Mask tap = (simd::loadInts(&g.id[q]) == id) & centreIsTap & (cosine > 0.0f);
        out[t] = simd::select(tap, weight, Floats{});
    }
}

// One field's a-trous step for a block. The variance is propagated as the sum of the squared
// normalised weights times the taps' variances (SVGF), which takes the taps as independent.
// After the first pass they are not: neighbours share the earlier passes' taps, and on a flat
// field that rule has five passes remove 430000x the variance where the cascade's kernel (near
// a Gaussian of variance sum(step^2) per axis) removes 4300x. So it is corrected by the area
// the cascade has spread the value over: a pass whose weights would divide the variance by g
// for independent taps adds (g - 1) step^2 to the area, and divides the variance by the ratio
// of the areas, which is exact for one pass and for the Gaussian limit.
[[gnu::always_inline]] inline void filterBlock(const Pass& pass, size_t p0,
                                               const Floats (&geometry)[kTaps], FieldState& s) {
    using simd::load;
    const Planes& in = s.a;
    const ptrdiff_t stride = pass.guide.grid.stride;
    const Floats r = load(&in.r[p0]), g = load(&in.g[p0]), b = load(&in.b[p0]),
                 variance = load(&in.variance[p0]), area = load(&in.area[p0]);
    const Floats valueScale = 1.0f / (pass.options.sigmaValue * simd::sqrt(variance) + 1e-6f);
    Floats sumR{}, sumG{}, sumB{}, weights{}, squared{}, weightedVariance{};
    for (int t = 0; t < kTaps; ++t) {
        const size_t q = size_t(ptrdiff_t(p0) + ((t / 5 - 2) * stride + t % 5 - 2) * pass.step);
        const Floats tr = load(&in.r[q]), tg = load(&in.g[q]), tb = load(&in.b[q]);
        const Floats dr = r - tr, dg = g - tg, db = b - tb;
        const Floats distance = simd::sqrt(dr * dr + dg * dg + db * db);
        const Floats w =
            geometry[t] * load(&s.usable[q]) * simd::negativeExp(distance * valueScale);
        sumR += w * tr;
        sumG += w * tg;
        sumB += w * tb;
        weights += w;
        squared += w * w;
        weightedVariance += w * w * load(&in.variance[q]);
    }
    const simd::Mask filter = (load(&s.filtered[p0]) != 0.0f) & (weights > 0.0f);
    const Floats one = simd::broadcast(1.0f);
    const Floats inverse = 1.0f / simd::select(filter, weights, one);
    const Floats gain = weights * weights / simd::select(filter, squared, one);
    const Floats spread = area + (gain - 1.0f) * (float(pass.step) * float(pass.step));
    const Floats correlation = simd::max(one, gain * area / simd::select(filter, spread, one));
    Planes& out = s.b;
    simd::store(&out.r[p0], simd::select(filter, sumR * inverse, r));
    simd::store(&out.g[p0], simd::select(filter, sumG * inverse, g));
    simd::store(&out.b[p0], simd::select(filter, sumB * inverse, b));
    simd::store(&out.variance[p0],
                simd::select(filter, weightedVariance * inverse * inverse * correlation, variance));
    simd::store(&out.area[p0], simd::select(filter, spread, area));
}

// One pass over row y, block by block.
void filterRow(const Pass& pass, int y) {
    const Grid& grid = pass.guide.grid;
    const bool powerOf128 = pass.options.sigmaNormal == 128.0f;
    Floats geometry[kTaps];
    for (int x0 = 0; x0 < grid.width; x0 += kLanes) {
        const size_t p0 = grid.at(x0, y);
        bool weighed = false;  // the geometry's weights, once a field of the pass needs them
        for (FieldState* s : pass.fields) {
            if (!s->region.at(y, x0 / kLanes) || !simd::any(simd::load(&s->filtered[p0]) != 0.0f))
                continue;
            if (!weighed) geometryWeights(pass, p0, powerOf128, geometry);
            weighed = true;
            filterBlock(pass, p0, geometry, *s);
        }
    }
}

// minimumErrorBlend() for kLanes pixels.
[[gnu::always_inline]] inline void minimumErrorBlendLanes(Floats vT, Floats vF,
                                                          Floats meanSquaredDifference,
                                                          Floats& blend, Floats& error) {
    const Floats one = simd::broadcast(1.0f), zero{};
    const simd::Mask noisy = vT > 0.0f;  // a noise-free temporal mean keeps its value
    const Floats ratio = vF / simd::select(noisy, vT, one);
    const Floats c = simd::min(2.0f * ratio, simd::sqrt(ratio)), covariance = c * vT;
    const Floats bias2 = simd::max(zero, meanSquaredDifference - vT - vF + 2.0f * covariance);
    const Floats errorF = vF + bias2;
    const Floats denominator = vT + errorF - 2.0f * covariance;
    const simd::Mask solvable = noisy & (denominator > 0.0f);
    const Floats b = simd::min(
        one, simd::max(zero, (vT - covariance) / simd::select(solvable, denominator, one)));
    blend = simd::select(solvable, b, zero);
    error = simd::select(
        solvable,
        (1.0f - b) * (1.0f - b) * vT + b * b * errorF + 2.0f * b * (1.0f - b) * covariance,
        simd::select(noisy, vT, zero));
}

// The MinimumError blend of kLanes pixels of row y from x0 on: the mean of |F - T|^2 over the
// filtered 5x5 neighbours with the pixel's id, then minimumErrorBlend().
[[gnu::always_inline]] inline void blendMinimumErrorBlock(const MinimumErrorRow& in, int y, int x0,
                                                          ResultRows::Row out) {
    using simd::load;
    const Grid& grid = in.grid;
    const FieldState& s = in.s;
    const ptrdiff_t stride = grid.stride;
    const size_t p0 = grid.at(x0, y);
    const simd::Ints id = simd::loadInts(&in.filteredId[p0]);
    const simd::Mask filtered = id != simd::Ints{} + int32_t(kNoTap);
    if (!simd::any(filtered)) return;
    Floats sum{}, count{};
    for (int t = 0; t < 25; ++t) {
        const size_t q = size_t(ptrdiff_t(p0) + (t / 5 - 2) * stride + t % 5 - 2);
        const simd::Mask same = simd::loadInts(&in.filteredId[q]) == id;
        sum += simd::select(same, load(&in.difference[q]), Floats{});
        count += simd::select(same, simd::broadcast(1.0f), Floats{});
    }
    const Floats vT = load(&s.temporalVariance[p0]), vF = load(&s.a.variance[p0]);
    Floats blend, error;
    minimumErrorBlendLanes(vT, vF, sum / simd::max(count, simd::broadcast(1.0f)), blend, error);
    const int lanes = std::min(kLanes, grid.width - x0);
    for (int l = 0; l < lanes; ++l) {
        if (!filtered[l]) continue;
        const int x = x0 + l;
        const size_t p = size_t(y) * size_t(grid.width) + size_t(x), q = p0 + size_t(l);
        const glm::vec3 F(s.a.r[q], s.a.g[q], s.a.b[q]), T = in.field[p];
        out.field[x] = T + blend[l] * (F - T);
        if (error[l] > 0.0f) out.effectiveCount[x] = float(in.accepted[p]) * vT[l] / error[l];
    }
}

// The MinimumError blend of row y, the blocks of the field's region (the planes hold nothing
// elsewhere).
void blendMinimumError(const MinimumErrorRow& in, int y, ResultRows::Row out) {
    in.s.region.forRuns(y, 0, in.grid.width, [&](int first, int last) {
        for (int x0 = first; x0 < last; x0 += kLanes) blendMinimumErrorBlock(in, y, x0, out);
    });
}
