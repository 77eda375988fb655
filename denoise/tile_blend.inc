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

// A tile's results as finishPixel() makes them, per plane and pixel, written to the frame's
// planes a row of the tile at a time: one pixel at a time they were 35 scattered stores, whose
// misses filled the store buffer (a tenth of the tile kernel's samples at 1080p; rows: -4%).
struct TileResults {
    alignas(64) glm::vec3 field[kFieldCount][kMaxTilePixels];
    uint8_t accepted[kFieldCount][kMaxTilePixels];
    uint8_t unpredictable[kFieldCount][kMaxTilePixels];
    // The pixel's drop reasons, the same for every field.
    uint8_t idMismatch[kMaxTilePixels], offscreen[kMaxTilePixels], singular[kMaxTilePixels],
        occluded[kMaxTilePixels];
};

[[gnu::always_inline]] inline void finishPixel(const PreparedFrame& cur, const TilePixel& t, int i,
                                               TileResults& r) {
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
        r.field[k][i] = (k == int(Field::Shadow) && t.count[l] == 1) || t.still
                            ? f.fields[k][t.p]
                            : glm::vec3(result[l], result[l + 1], result[l + 2]);
        r.accepted[k][i] = uint8_t(t.count[l]);
        r.unpredictable[k][i] = uint8_t(t.unpredictable[l]);
    }
    r.idMismatch[i] = uint8_t(t.idMismatch);
    r.offscreen[i] = uint8_t(t.offscreen);
    r.singular[i] = uint8_t(t.singular);
    r.occluded[i] = uint8_t(t.occluded);
}

// `count` values of `from` to `to`; a tile's full row (kTileWidth values) as a copy of known size.
template <class T>
[[gnu::always_inline]] inline void copyRow(const T* from, int count, T* to) {
    if (count == kTileWidth)
        std::memcpy(to, from, sizeof(T) * kTileWidth);
    else
        for (int x = 0; x < count; ++x) to[x] = from[x];
}

// The results of the tile's pixels (x0 <= x < x1, y0 <= y < y1), into the frame's planes.
[[gnu::always_inline]] inline void finishTile(const PreparedFrame& cur, const TilePixel* tile,
                                              int x0, int y0, int x1, int y1, DenoisedFrame& out) {
    TileResults r;
    const int width = x1 - x0, count = width * (y1 - y0);
    for (int i = 0; i < count; ++i) finishPixel(cur, tile[i], i, r);
    const bool reasons = !out.acceptance[0].idMismatch.empty();  // DenoiseOptions::dropReasons
    for (int y = y0; y < y1; ++y) {
        const int i = (y - y0) * width;
        const size_t p = size_t(y) * size_t(cur.frame.width) + size_t(x0);
        for (int k = 0; k < kFieldCount; ++k) {
            copyRow(&r.field[k][i], width, &out.frame.fields[k][p]);
            FieldAcceptance& acc = out.acceptance[size_t(k)];
            copyRow(&r.accepted[k][i], width, &acc.accepted[p]);
            if (!reasons) continue;
            copyRow(&r.idMismatch[i], width, &acc.idMismatch[p]);
            copyRow(&r.offscreen[i], width, &acc.offscreen[p]);
            copyRow(&r.singular[i], width, &acc.singular[p]);
            copyRow(&r.occluded[i], width, &acc.occluded[p]);
            copyRow(&r.unpredictable[k][i], width, &acc.unpredictable[p]);
        }
    }
}
