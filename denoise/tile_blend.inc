// The blend of a prediction into its pixel and the pixel's result, for the tile kernel:
// included by tile_kernel.inc, so that they are built within each instruction set's region
// (denoise/isa.h: inlined from outside it, GCC 12 built their comparisons lane by lane). Not a
// header: it includes nothing and is not included elsewhere.

// Adds an accepted prediction's predictable fields (`take`, bits by field; a field absent here
// and in the prediction averages to zero either way, so it is taken too), each weighted
// against the pixel's own value by the variance-aware rule of DenoiseOptions::blendThreshold.
#if defined(__GNUC__) && !defined(__clang__)
// As one 16-float vector (GCC's vector extensions, in each build of the tile kernel); lane l
// works on field l / 3, and lane 15 on nothing.
template <class V>
[[gnu::always_inline]] inline V channelOfField(V v, int c) {
    static_assert(simd::kLanes == kTapFloats);
    const simd::Ints first = {0, 0, 0, 3, 3, 3, 6, 6, 6, 9, 9, 9, 12, 12, 12, 15};
    const simd::Ints step = {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0};
    return __builtin_shuffle(v, first + c * step);
}

__attribute__((always_inline)) inline void blendPrediction(const Prediction& pr, unsigned take,
                                                           float threshold, TilePixel& t) {
    using simd::Floats;
    using simd::Ints;
    const Ints fieldOfLane = {0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3, 4, 4, 4, 5};
    const Floats v = simd::load(pr.values);
    const Ints zero = v == 0.0f;
    const Ints absent = simd::loadInts(reinterpret_cast<const uint32_t*>(t.ownZero)) &
                        channelOfField(zero, 0) & channelOfField(zero, 1) & channelOfField(zero, 2);
    const Ints taken = ((((Ints{} + int32_t(take)) >> fieldOfLane) & 1) != 0) | absent;
    Floats w = simd::broadcast(1.0f);
    if (threshold > 0.0f) {
        const Floats d = v - simd::load(t.own), squared = d * d;
        const Floats d2 =
            (channelOfField(squared, 0) + channelOfField(squared, 1)) + channelOfField(squared, 2);
        const Floats variance = simd::load(t.variance), excess = d2 - threshold * 2.0f * variance;
        w = simd::select(excess > 0.0f, variance / (variance + excess), w);
    }
    w = simd::select(taken, w, Floats{});
    simd::store(t.sum, simd::load(t.sum) + w * v);
    simd::store(t.weight, simd::load(t.weight) + w);
    const Ints count = simd::loadInts(reinterpret_cast<const uint32_t*>(t.count)) - taken;
    const Ints unpredictable =
        simd::loadInts(reinterpret_cast<const uint32_t*>(t.unpredictable)) + 1 + taken;
    std::memcpy(t.count, &count, sizeof count);
    std::memcpy(t.unpredictable, &unpredictable, sizeof unpredictable);
}
#else
// One field at a time (clang's build, whose vectors are 4 lanes wide).
__attribute__((always_inline)) inline void blendPrediction(const Prediction& pr, unsigned take,
                                                           float threshold, TilePixel& t) {
    for (int k = 0; k < kFieldCount; ++k) {
        const int l = 3 * k;
        const bool absent = t.ownZero[l] && pr.values[l] == 0.0f && pr.values[l + 1] == 0.0f &&
                            pr.values[l + 2] == 0.0f;
        if (!(take >> k & 1) && !absent) {
            for (int c = 0; c < 3; ++c) ++t.unpredictable[l + c];
            continue;
        }
        float w = 1.0f;
        if (threshold > 0.0f) {
            float d2 = 0.0f;
            for (int c = 0; c < 3; ++c)
                d2 += (pr.values[l + c] - t.own[l + c]) * (pr.values[l + c] - t.own[l + c]);
            const float v = t.variance[l], excess = d2 - threshold * 2.0f * v;
            if (excess > 0.0f) w = v / (v + excess);
        }
        for (int c = 0; c < 3; ++c) {
            t.sum[l + c] += w * pr.values[l + c];
            t.weight[l + c] += w;
            ++t.count[l + c];
        }
    }
}
#endif

[[gnu::always_inline]] inline void finishPixel(const PreparedFrame& cur, const TilePixel& t,
                                               DenoisedFrame& out) {
    const Frame& f = cur.frame;
    // Every value at once, as the blend adds them (Taps16's chunks of simd::Floats).
    alignas(64) float result[kTapFloats];
    for (int h = 0; h < Taps16::kChunks; ++h) {
        const int o = h * simd::kLanes;
        using simd::load;
        const simd::Floats w = load(t.weight + o), v = load(t.variance + o),
                           bias2 = load(t.bias2 + o), own = load(t.own + o);
        // The weight of the predictions' mean against the pixel: W / (1 + W), their share by
        // noise alone, is v / (v + v / W); their bias adds to the second term.
        const simd::Floats mix =
            simd::select((bias2 > 0.0f) & (v > 0.0f), v / (v + v / w + bias2), w / (1.0f + w));
        simd::store(result + o,
                    simd::select(w > 0.0f, own + mix * (load(t.sum + o) / w - own), own));
    }
    for (int k = 0; k < kFieldCount; ++k) {
        const int l = 3 * k;
        // The shadow field's spatial filter belongs to its filtering: where no other frame
        // could be averaged the field passes through as rendered.
        out.frame.fields[k][t.p] = (k == int(Field::Shadow) && t.count[l] == 1) || t.still
                                       ? f.fields[k][t.p]
                                       : glm::vec3(result[l], result[l + 1], result[l + 2]);
        FieldAcceptance& acc = out.acceptance[size_t(k)];
        acc.accepted[t.p] = uint8_t(t.count[l]);
        if (acc.idMismatch.empty()) continue;  // DenoiseOptions::dropReasons off
        acc.idMismatch[t.p] = uint8_t(t.idMismatch);
        acc.offscreen[t.p] = uint8_t(t.offscreen);
        acc.singular[t.p] = uint8_t(t.singular);
        acc.occluded[t.p] = uint8_t(t.occluded);
        acc.unpredictable[t.p] = uint8_t(t.unpredictable[l]);
    }
}
