// The noise estimate's kernel, built once per instruction set by noise_estimate.cpp
// (denoise/isa_builds.inc): no include guard, no includes.

// The neighbourhood's sums for one channel of a block: over the same-id neighbours and over
// all of them, shifted by the centre's value.
struct Sums {
    Floats same{}, same2{}, all{}, all2{};
};

// pixelNoise() for kLanes pixels of a row from x0 on, of the fields whose bits `fields` has,
// written into `out`.
void noiseBlock(const Frame& f, const Planes& pl, int x0, int y, unsigned fields,
                std::array<Image3, kFieldCount>& out) {
    const size_t outRow = size_t(y - pl.firstRow) * size_t(f.width);
    const int r = pl.radius, side = 2 * r + 1, taps = side * side;
    const size_t p0 = pl.at(x0, y);
    const simd::Ints centreId = simd::loadInts(&pl.id[p0]);
    // Which neighbours share the centre's id, which are in the frame, and how many of each.
    Mask same[17 * 17], inside[17 * 17];
    Floats sameCount{}, allCount{};
    Mask allSame = simd::Ints{} - 1;
    for (int t = 0; t < taps; ++t) {
        const size_t q = size_t(ptrdiff_t(p0) + ptrdiff_t(t / side - r) * pl.stride + t % side - r);
        const simd::Ints id = simd::loadInts(&pl.id[q]);
        inside[t] = id != simd::Ints{} + int32_t(kOutside);
        same[t] = (id == centreId) & inside[t];
        sameCount += simd::select(same[t], simd::broadcast(1.0f), Floats{});
        allCount += simd::select(inside[t], simd::broadcast(1.0f), Floats{});
        allSame &= same[t];
    }
    // Inside an object every neighbour of every lane shares its id: then the sums over the
    // same-id neighbours and over all of them are the same sums, made once without masks.
    const bool uniform = !simd::any(~allSame);
    // localVariance() takes all neighbours when fewer than 4 share the id.
    const Mask useSame = sameCount >= 4.0f;
    const Floats count = simd::select(useSame, sameCount, allCount);
    const Floats inverse = 1.0f / simd::max(count, simd::broadcast(1.0f));
    const int lanes = std::min(kLanes, f.width - x0);
    for (int k = 0; k < kFieldCount; ++k) {
        if (!(fields >> k & 1)) continue;
        Image3& o = out[size_t(k)];
        if (pl.zeroAround(k, x0, y)) {  // every sum below would be zero
            for (int l = 0; l < lanes; ++l) o[outRow + size_t(x0 + l)] = glm::vec3(0.0f);
            continue;
        }
        // The three channels in one walk over the taps, which reads each tap's masks once.
        const UninitialisedVector<float>* planes[3] = {&pl.channel[size_t(3 * k)],
                                                       &pl.channel[size_t(3 * k + 1)],
                                                       &pl.channel[size_t(3 * k + 2)]};
        Floats centre[3];
        for (int c = 0; c < 3; ++c) centre[c] = simd::load(&(*planes[c])[p0]);
        Sums s[3];
        auto tap = [&](int t, int c) {
            const size_t q =
                size_t(ptrdiff_t(p0) + ptrdiff_t(t / side - r) * pl.stride + t % side - r);
            return simd::load(&(*planes[c])[q]) - centre[c];
        };
        if (uniform) {
            for (int t = 0; t < taps; ++t)
                for (int c = 0; c < 3; ++c) {
                    const Floats d = tap(t, c);
                    s[c].same += d;
                    s[c].same2 += d * d;
                }
        } else {
            for (int t = 0; t < taps; ++t)
                for (int c = 0; c < 3; ++c) {
                    const Floats d = tap(t, c);
                    const Floats a = simd::select(inside[t], d, Floats{}),
                                 b = simd::select(same[t], d, Floats{});
                    s[c].all += a;
                    s[c].all2 += a * a;
                    s[c].same += b;
                    s[c].same2 += b * b;
                }
        }
        Floats local[3];
        for (int c = 0; c < 3; ++c) {
            if (uniform) {
                s[c].all = s[c].same;
                s[c].all2 = s[c].same2;
            }
            const Floats sum = simd::select(useSame, s[c].same, s[c].all),
                         sum2 = simd::select(useSame, s[c].same2, s[c].all2);
            const Floats mean = sum * inverse;
            local[c] = simd::max(sum2 * inverse - mean * mean, Floats{});
        }
        Floats result[3] = {local[0], local[1], local[2]};
        if (!pl.own[size_t(k)].empty()) {
            Floats ownSame{}, ownAll{};
            auto own = [&](int t) {
                const size_t q =
                    size_t(ptrdiff_t(p0) + ptrdiff_t(t / side - r) * pl.stride + t % side - r);
                return simd::load(&pl.own[size_t(k)][q]);
            };
            if (uniform) {
                for (int t = 0; t < taps; ++t) ownSame += own(t);
                ownAll = ownSame;
            } else {
                for (int t = 0; t < taps; ++t) {
                    ownAll += simd::select(inside[t], own(t), Floats{});
                    ownSame += simd::select(same[t], own(t), Floats{});
                }
            }
            const Floats mine = simd::select(useSame, ownSame, ownAll) * inverse;
            const Floats shares = local[0] + local[1] + local[2];
            const Mask shared = shares > 0.0f;
            const Floats split = mine / simd::select(shared, shares, simd::broadcast(1.0f));
            for (int c = 0; c < 3; ++c)
                result[c] = simd::select(shared, split * local[c], mine * (1.0f / 3.0f));
        }
        for (int l = 0; l < lanes; ++l)
            o[outRow + size_t(x0 + l)] = glm::vec3(result[0][l], result[1][l], result[2][l]);
    }
}
