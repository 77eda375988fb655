// The tile kernel (filterTile), built by predict.cpp once per instruction set
// (denoise/isa_builds.inc): the code is written once over simd::kLanes, and MCNR_ISA_LEVEL
// chooses how a gather is made. Not a header: it includes nothing and is not included elsewhere.

namespace {
// The plain 4x4 kernel over kLanes pixels of a tile at once (denoise/simd.h): placement,
// weights and the id, purity and depth tests in lanes, then each pixel's taps summed as
// vectors. The warped kernel, rare at the default thresholds, stays one pixel at a time.
using simd::Floats;
using simd::Ints;
using simd::kLanes;
using simd::Mask;

#include "denoise/tile_blend.inc"

// A placement status beside PredictStatus's: placed, for the warped kernel.
constexpr int32_t kWarped = 16;

// The tile's pixels as lanes, padded to whole groups with pixels that are not predicted.
struct TileLanes {
    alignas(64) float point[3][4][kMaxTilePixels];  // X, X1, X2 (PixelPoint)
    alignas(64) int32_t id[kMaxTilePixels];
    alignas(64) int32_t live[kMaxTilePixels];    // all bits: a valid point to predict
    alignas(64) int32_t purity[kMaxTilePixels];  // kPure where the pixel is pure
};

// One pair's placement of the tile's pixels (Placement, as lanes).
struct PlacedLanes {
    alignas(64) float pjx[kMaxTilePixels], pjy[kMaxTilePixels];
    alignas(64) float depth[kMaxTilePixels], slopeX[kMaxTilePixels], slopeY[kMaxTilePixels];
    alignas(64) float tolerance[kMaxTilePixels];  // +inf for the background: no depth test
    alignas(64) int32_t status[kMaxTilePixels];   // PredictStatus, or kWarped
};

// base[index] per lane: one gather instruction per register where the region has them (the
// lane-by-lane loop is not made into one by GCC, and costs the kernel half its time).
template <class T>
[[gnu::always_inline]] inline auto gather(const T* base, Ints index) {
    using Lanes = std::conditional_t<std::is_same_v<T, float>, Floats, Ints>;
    Lanes r;
#if MCNR_ISA_LEVEL == 4
    static_assert(kLanes == 16);
    if constexpr (std::is_same_v<T, float>)
        r = Lanes(_mm512_mask_i32gather_ps(_mm512_setzero_ps(), 0xffff, __m512i(index), base, 4));
    else
        r = Lanes(
            _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), 0xffff, __m512i(index), base, 4));
#elif MCNR_ISA_LEVEL == 3
    static_assert(kLanes == 16);
    for (int h = 0; h < 2; ++h) {
        __m256i half;
        std::memcpy(&half, reinterpret_cast<const char*>(&index) + 32 * h, 32);
        __m256i got;
        if constexpr (std::is_same_v<T, float>) {
            const __m256 v = _mm256_mask_i32gather_ps(
                _mm256_setzero_ps(), base, half, _mm256_castsi256_ps(_mm256_set1_epi32(-1)), 4);
            std::memcpy(&got, &v, 32);
        } else {
            got = _mm256_mask_i32gather_epi32(_mm256_setzero_si256(),
                                              reinterpret_cast<const int*>(base), half,
                                              _mm256_set1_epi32(-1), 4);
        }
        std::memcpy(reinterpret_cast<char*>(&r) + 32 * h, &got, 32);
    }
#else
    for (int l = 0; l < kLanes; ++l) r[l] = decltype(r[0] + 0)(base[index[l]]);
#endif
    return r;
}

// Each lane's tap depth: the bfloat16 in the upper half of a tap's last 32-bit word.
[[gnu::always_inline]] inline Floats gatherDepths(const TapValues* taps, Ints q) {
#if MCNR_ISA_LEVEL >= 3
    const auto* words = reinterpret_cast<const uint32_t*>(reinterpret_cast<const char*>(taps) +
                                                          sizeof(TapValues) - 4);
    const Ints word = gather(words, q * int32_t(sizeof(TapValues) / 4));
    return half::detail::asFloat(word & int32_t(0xffff0000));
#else
    Floats r;
    for (int l = 0; l < kLanes; ++l) r[l] = tapDepth(taps[q[l]]);
    return r;
#endif
}

// Each lane's block code (PreparedFrame::blockCodes): the byte at `q`, by a gather of the 32-bit
// words that start there (the plane has 3 bytes to spare).
[[gnu::always_inline]] inline Ints gatherCodes(const uint8_t* codes, Ints q) {
    Ints r;
#if MCNR_ISA_LEVEL == 4
    r = Ints(_mm512_mask_i32gather_epi32(_mm512_setzero_si512(), 0xffff, __m512i(q), codes, 1));
#elif MCNR_ISA_LEVEL == 3
    for (int h = 0; h < 2; ++h) {
        __m256i half;
        std::memcpy(&half, reinterpret_cast<const char*>(&q) + 32 * h, 32);
        const __m256i got =
            _mm256_mask_i32gather_epi32(_mm256_setzero_si256(), reinterpret_cast<const int*>(codes),
                                        half, _mm256_set1_epi32(-1), 1);
        std::memcpy(reinterpret_cast<char*>(&r) + 32 * h, &got, 32);
    }
#else
    for (int l = 0; l < kLanes; ++l) r[l] = codes[q[l]];
#endif
    return r & 0xff;
}

// acc += w * a tap's values (Taps16::addScaled), by F16C's conversion where the build has it.
[[gnu::always_inline]] inline void accumulateTap(Taps16& acc, float w, const TapValues& t) {
#if MCNR_ISA_LEVEL == 4
    static_assert(Taps16::kChunks == 1);
    __m256i halves;
    std::memcpy(&halves, t.v.data(), sizeof halves);
    acc.acc[0] += w * Floats(_mm512_maskz_cvtph_ps(0x7fff, halves));  // the depth's slot: 0
#elif MCNR_ISA_LEVEL == 3
    static_assert(Taps16::kChunks == 1);
    __m128i lo, hi;
    std::memcpy(&lo, t.v.data(), sizeof lo);
    std::memcpy(&hi, t.v.data() + 8, sizeof hi);
    const __m256 a = _mm256_cvtph_ps(lo);
    const __m256 b = _mm256_blend_ps(_mm256_cvtph_ps(hi), _mm256_setzero_ps(), 0x80);
    Floats v;
    std::memcpy(&v, &a, sizeof a);
    std::memcpy(reinterpret_cast<char*>(&v) + sizeof a, &b, sizeof b);
    acc.acc[0] += w * v;
#else
    acc.addScaled(w, t);
#endif
}

// eq. 3, J, the singular-value test and the choice of kernel for one group of lanes, as
// place() does for one pixel.
[[gnu::always_inline]] inline void placeGroup(const TileLanes& tile, const PairPredictor& pair,
                                              const DenoiseOptions& options, float maxSkew, int g,
                                              PlacedLanes& out) {
    const int o = g * kLanes;
    const PairMotion& m = pair.motion;
    const Ints id = simd::loadInts(reinterpret_cast<const uint32_t*>(tile.id + o));
    Floats X[3][4], s[3][4] = {};
    for (int p = 0; p < 3; ++p)
        for (int c = 0; c < 4; ++c) X[p][c] = simd::load(tile.point[p][c] + o);
    // Each distinct id's map to the predictor's screen (a tile has one or two).
    Mask todo = simd::loadInts(reinterpret_cast<const uint32_t*>(tile.live + o)), known{};
    while (simd::any(todo)) {
        int lane = 0;
        while (!todo[lane]) ++lane;
        const uint32_t u = uint32_t(id[lane]);
        const Mask same = todo & (id == int32_t(u));
        todo &= ~same;
        if (!m.hasId(u)) continue;
        known |= same;
        const glm::mat4& S = m.worldToScreen[u];
        for (int p = 0; p < 3; ++p)
            for (int r = 0; r < 4; ++r) {
                const Floats v =
                    S[0][r] * X[p][0] + S[1][r] * X[p][1] + S[2][r] * X[p][2] + S[3][r] * X[p][3];
                s[p][r] = simd::select(same, v, s[p][r]);
            }
    }
    const float w = float(pair.predictor->frame.width), h = float(pair.predictor->frame.height);
    Mask ok = known & (s[0][3] > 0.0f) & (s[1][3] > 0.0f) & (s[2][3] > 0.0f);
    const Floats pjx = s[0][0] / s[0][3], pjy = s[0][1] / s[0][3];
    ok &= (pjx >= 0.0f) & (pjx < w) & (pjy >= 0.0f) & (pjy < h);
    // J's columns (a, b) and (c, d), as place() makes them.
    const Floats a = s[1][0] / s[1][3] - pjx, b = s[1][1] / s[1][3] - pjy;
    const Floats c = s[2][0] / s[2][3] - pjx, d = s[2][1] / s[2][3] - pjy;
    const Floats b11 = a * a + b * b, b22 = c * c + d * d, b12 = a * c + b * d;
    const Floats root = simd::sqrt((b11 - b22) * (b11 - b22) + 4.0f * b12 * b12);
    const Floats sx = simd::sqrt(0.5f * (b11 + b22 + root));
    const Floats sy = simd::sqrt(simd::max(0.5f * (b11 + b22 - root), Floats{}));
    const Mask sharp = sy >= 1.0f / options.svThreshold;
    const Floats trace = a + d, skew = b - c, det = a * d - c * b;
    const Mask turns = ~(trace > 0.0f) | (det <= 0.0f) |
                       (simd::abs(skew) > maxSkew * simd::sqrt(trace * trace + skew * skew));
    const Mask plain = (sx <= options.unwarpedMagnification) & ~turns;
    Ints status = simd::select(plain, Ints{} + int32_t(PredictStatus::Accepted), Ints{} + kWarped);
    status = simd::select(sharp, status, Ints{} + int32_t(PredictStatus::Singular));
    status = simd::select(ok, status, Ints{} + int32_t(PredictStatus::Offscreen));
    std::memcpy(out.status + o, &status, sizeof status);
    simd::store(out.pjx + o, pjx);
    simd::store(out.pjy + o, pjy);
    // Camera depth is clip w; its slope per predictor pixel is J^-T times its change per
    // current pixel. The background is not depth-tested.
    const Floats e1 = s[1][3] - s[0][3], e2 = s[2][3] - s[0][3], inv = 1.0f / det;
    const Floats slopeX = (d * e1 - b * e2) * inv, slopeY = (a * e2 - c * e1) * inv;
    const Mask object = id != int32_t(kBackgroundId);
    const Floats tolerance =
        options.depthTolerance * s[0][3] + simd::abs(slopeX) + simd::abs(slopeY);
    simd::store(out.depth + o, simd::select(object, s[0][3], Floats{}));
    simd::store(out.slopeX + o, simd::select(object, slopeX, Floats{}));
    simd::store(out.slopeY + o, simd::select(object, slopeY, Floats{}));
    simd::store(out.tolerance + o, simd::select(object, tolerance, Floats{} + INFINITY));
}

// The plain 4x4's weights and tests for one group of lanes: per pixel its 16 weights (0 where
// a tap does not count), its first tap's index, and whether a tap failed the id or the depth
// test; the move bits every counted tap had.
struct PlainLanes {
    alignas(64) float weight[16][kMaxTilePixels];
    alignas(64) int32_t base[kMaxTilePixels];
    alignas(64) int32_t mismatch[kMaxTilePixels], hidden[kMaxTilePixels];
    alignas(64) int32_t moves[kMaxTilePixels];
    alignas(64) float weightSum[kMaxTilePixels];  // of the 16 weights
};

// A group's tests, as PlainLanes holds them.
[[gnu::always_inline]] inline void storeTested(PlainLanes& out, int o, Ints base, Mask bad,
                                               Mask hidden, Ints moves, Floats weightSum) {
    simd::store(out.weightSum + o, weightSum);
    std::memcpy(out.base + o, &base, sizeof base);
    std::memcpy(out.mismatch + o, &bad, sizeof bad);
    std::memcpy(out.hidden + o, &hidden, sizeof hidden);
    std::memcpy(out.moves + o, &moves, sizeof moves);
}

// Whether every plain lane's 4x4 is one block of one class (blockCode()) whose taps all pass
// the depth test: the lane is the background's (never depth-tested), fails the id test on the
// class's key (its depth then decides nothing), or its taps' depths, within the block's spread
// of the first tap's, are within the tolerance of every expected depth. The margin (0.1% of the
// tolerance) covers the rounding of the expected depths. `key` is set to the first taps' keys.
[[gnu::always_inline]] inline bool uniformGroup(const PreparedFrame& pred, Mask plain, Ints base,
                                                const uint32_t* keys, Ints id, Ints purity,
                                                Floats depth, Floats slopeX, Floats slopeY,
                                                Floats tol, const Floats (&dx)[4],
                                                const Floats (&dy)[4], Ints& key) {
    const Ints code = gatherCodes(pred.blockCodes.data(), base);
    if (simd::any(plain & (code == int32_t(kMixedBlock)))) return false;
    key = gather(keys, base);
    const Ints tapId = (key >> kKeyShift) & 0x0fffffff;
    const Mask mismatch = (tapId != id) | ((key & purity) != purity);
    const Mask background = id == int32_t(kBackgroundId);
    Mask undecided = plain & ~background & ~mismatch;
    if (!simd::any(undecided)) return true;
    const Floats z = gatherDepths(pred.taps.data(), base);
    const Floats spread = z * (__builtin_convertvector(code - 1, Floats) * kBlockSpreadUnit);
    const Floats lowX = simd::min(slopeX * dx[0], slopeX * dx[3]),
                 highX = simd::max(slopeX * dx[0], slopeX * dx[3]);
    const Floats lowY = simd::min(slopeY * dy[0], slopeY * dy[3]),
                 highY = simd::max(slopeY * dy[0], slopeY * dy[3]);
    const Floats lowest = depth + lowX + lowY, highest = depth + highX + highY;
    const Floats margin = 0.999f * tol;
    const Mask within = (code != int32_t(kUnknownSpread)) & (tol < INFINITY) &
                        (z + spread - lowest <= margin) & (highest - z + spread <= margin);
    return !simd::any(undecided & ~within);
}

[[gnu::always_inline]] inline void testGroup(const TileLanes& tile, const PlacedLanes& placed,
                                             const PairPredictor& pair, float kernelA, int g,
                                             PlainLanes& out) {
    const int o = g * kLanes;
    const Ints status = simd::loadInts(reinterpret_cast<const uint32_t*>(placed.status + o));
    const Mask plain = status == int32_t(PredictStatus::Accepted);
    if (!simd::any(plain)) return;
    const PreparedFrame& pred = *pair.predictor;
    const int a = PreparedFrame::kApron, stride = pred.stride;
    const Floats pjx = simd::load(placed.pjx + o), pjy = simd::load(placed.pjy + o);
    const Floats flx = simd::floor(simd::select(plain, pjx, Floats{}) - 0.5f);
    const Floats fly = simd::floor(simd::select(plain, pjy, Floats{}) - 0.5f);
    // Tap (i, j) of the 4x4 is at predictor pixel (floor(pj - 0.5) - 1) + (i, j).
    Floats dx[4], dy[4], wx[4], wy[4];
    for (int i = 0; i < 4; ++i) {
        dx[i] = (flx + float(i - 1) + 0.5f) - pjx;
        dy[i] = (fly + float(i - 1) + 0.5f) - pjy;
        wx[i] = keysCubic(dx[i], kernelA);
        wy[i] = keysCubic(dy[i], kernelA);
    }
    const Ints bx = __builtin_convertvector(flx, Ints) - 1 + a;
    const Ints by = __builtin_convertvector(fly, Ints) - 1 + a;
    const Ints base = simd::select(plain, by * stride + bx, Ints{});  // tap 0 is the apron's
    const Ints id = simd::loadInts(reinterpret_cast<const uint32_t*>(tile.id + o));
    const Ints purity =
        pair.sameView ? Ints{} : simd::loadInts(reinterpret_cast<const uint32_t*>(tile.purity + o));
    const Floats depth = simd::load(placed.depth + o), slopeX = simd::load(placed.slopeX + o),
                 slopeY = simd::load(placed.slopeY + o), tol = simd::load(placed.tolerance + o);
    const uint32_t* keys = pair.keys.data();
    Mask bad{}, hidden{};
    Ints moves = Ints{} + int32_t(kMoveBits);
    Floats weightSum{};
    if (Ints key; uniformGroup(pred, plain, base, keys, id, purity, depth, slopeX, slopeY, tol, dx,
                               dy, key)) {
        // Every plain lane's 16 taps have one key, and pass the depth test (or need not take
        // it): the same weights, counts and tests, from the first tap's key alone.
        const Ints tapId = (key >> kKeyShift) & 0x0fffffff;
        const Mask mismatch = (tapId != id) | ((key & purity) != purity);
        for (int t = 0; t < 16; ++t) {
            const Floats wt = wx[t & 3] * wy[t >> 2];
            const Mask counts = plain & (simd::abs(wt) >= 1e-4f) & (tapId != int32_t(kApronId));
            bad |= counts & mismatch;
            moves &= simd::select(counts, key, Ints{} + int32_t(kMoveBits));
            const Floats counted = simd::select(counts, wt, Floats{});
            simd::store(out.weight[t] + o, counted);
            weightSum += counted;
        }
        storeTested(out, o, base, bad, hidden, moves, weightSum);
        return;
    }
    for (int t = 0; t < 16; ++t) {
        const int i = t & 3, j = t >> 2;
        const Ints q = base + (j * stride + i);
        const Ints key = gather(keys, q), tapId = (key >> kKeyShift) & 0x0fffffff;
        const Floats wt = wx[i] * wy[j];
        const Mask counts = plain & (simd::abs(wt) >= 1e-4f) & (tapId != int32_t(kApronId));
        bad |= counts & ((tapId != id) | ((key & purity) != purity));
        const Floats expected = depth + slopeX * dx[i] + slopeY * dy[j];
        hidden |= counts & ~(simd::abs(gatherDepths(pred.taps.data(), q) - expected) <= tol);
        moves &= simd::select(counts, key, Ints{} + int32_t(kMoveBits));
        const Floats counted = simd::select(counts, wt, Floats{});
        simd::store(out.weight[t] + o, counted);
        weightSum += counted;
    }
    storeTested(out, o, base, bad, hidden, moves, weightSum);
}

// A tested plain 4x4's prediction: its taps summed, as predictPlaced does.
[[gnu::always_inline]] inline void sumPlain(const PlainLanes& plain, const PairPredictor& pair,
                                            int i, Prediction& r) {
    if (plain.mismatch[i]) {
        r.status = PredictStatus::IdMismatch;
        return;
    }
    if (plain.hidden[i]) {
        r.status = PredictStatus::Occluded;
        return;
    }
    const PreparedFrame& pred = *pair.predictor;
    const size_t base = size_t(plain.base[i]), stride = size_t(pred.stride);
    // One sum per row of the 4x4, added at the end: a single chain of 16 dependent FMAs was
    // the prediction's latency.
    Taps16 rows[4];
    for (int t = 0; t < 16; ++t)
        accumulateTap(rows[t >> 2], plain.weight[t][i],
                      pred.taps[base + size_t(t >> 2) * stride + size_t(t & 3)]);
    Taps16 acc = rows[0];
    acc.add(rows[1]);
    rows[2].add(rows[3]);
    acc.add(rows[2]);
    const float weight = plain.weightSum[i];
    if (!(weight > 1e-3f)) {
        r.status = PredictStatus::Offscreen;  // only cut-off taps: nothing to interpolate
        return;
    }
    r.status = PredictStatus::Accepted;
    acc.storeScaled(1.0f / weight, r.values);
    r.moves = uint32_t(plain.moves[i]);
}

// Starts tile pixel (x, y): its own values and the running sums, each array written once as
// one 16-value vector (GCC's vector extensions: field by field, scalar stores were half the
// cost of starting a tile).
[[gnu::always_inline]] inline void startPixel(const PreparedFrame& cur,
                                              const CameraUnprojection& camera,
                                              bool stillBackground, int frames, int x, int y,
                                              TilePixel& t) {
    using Values = float __attribute__((vector_size(4 * kTapFloats)));
    using Words = int32_t __attribute__((vector_size(4 * kTapFloats)));
    const Frame& f = cur.frame;
    const size_t p = size_t(y) * size_t(f.width) + size_t(x);
    t.p = p;
    t.id = f.id[p];
    t.pure = f.coverage.empty() || f.coverage[p] >= 1.0f;
    // Every prediction of such a pixel that passes the tests gives its own value: it counts as
    // averaged over all the window's frames, and is not predicted.
    t.still = stillBackground && t.id == kBackgroundId && t.pure;
    t.point = t.still ? PixelPoint{} : pixelPoint(cur, camera, x, y);
    const auto& fields = f.fields;
    static_assert(int(Field::Albedo) == 0 && int(Field::Emission) == 1 && int(Field::Shadow) == 2 &&
                  int(Field::Reflection) == 3 && int(Field::Spot) == 4 && kFieldCount == 5 &&
                  kTapFloats == 16);
    const glm::vec3 a = f.field(Field::Albedo)[p], e = f.field(Field::Emission)[p],
                    s = cur.filteredShadow[p], r = f.field(Field::Reflection)[p],
                    o = f.field(Field::Spot)[p];
    const Values own = {a.x, a.y, a.z, e.x, e.y, e.z, s.x, s.y,
                        s.z, r.x, r.y, r.z, o.x, o.y, o.z, 0.0f};
    int zero = 0;  // bit k: field k is zero as rendered
    for (int k = 0; k < kFieldCount; ++k) zero |= int(fields[k][p] == glm::vec3(0.0f)) << k;
    const Words fieldOfLane = {0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3, 4, 4, 4, 5};
    const Words ownZero = -(((Words{} + zero) >> fieldOfLane) & 1);
    float v[kFieldCount];
    for (int k = 0; k < kFieldCount; ++k) v[k] = cur.variance[size_t(k)][p];
    const Values variance = {v[0], v[0], v[0], v[1], v[1], v[1], v[2], v[2],
                             v[2], v[3], v[3], v[3], v[4], v[4], v[4], 0.0f};
    const int32_t c = t.still ? frames : 1;
    const Words count = {c, c, c, c, c, c, c, c, c, c, c, c, c, c, c, 0};
    std::memcpy(t.own, &own, sizeof own);
    std::memcpy(t.ownZero, &ownZero, sizeof ownZero);
    std::memcpy(t.variance, &variance, sizeof variance);
    std::memcpy(t.count, &count, sizeof count);
    const Values none{};
    std::memcpy(t.sum, &none, sizeof none);
    std::memcpy(t.weight, &none, sizeof none);
    std::memcpy(t.unpredictable, &none, sizeof none);
    std::memcpy(t.bias2, &none, sizeof none);
    t.offscreen = t.idMismatch = t.singular = t.occluded = 0;
}

// The tile's pixels as lanes; the pixels past `count` and the still ones are not predicted.
[[gnu::always_inline]] inline TileLanes lanesOf(const TilePixel* tile, int count) {
    TileLanes lanes;
    for (int i = 0; i < kMaxTilePixels; ++i) {
        if (i >= count) {  // tile[i] is not started
            for (int c = 0; c < 4; ++c)
                lanes.point[0][c][i] = lanes.point[1][c][i] = lanes.point[2][c][i] = 0.0f;
            lanes.id[i] = lanes.live[i] = lanes.purity[i] = 0;
            continue;
        }
        const TilePixel& t = tile[i];
        const bool live = !t.still && t.point.valid;
        for (int c = 0; c < 4; ++c) {
            lanes.point[0][c][i] = t.point.X[c];
            lanes.point[1][c][i] = t.point.X1[c];
            lanes.point[2][c][i] = t.point.X2[c];
        }
        lanes.id[i] = live ? int32_t(t.id) : 0;
        lanes.live[i] = live ? -1 : 0;
        lanes.purity[i] = t.pure ? int32_t(kPure) : 0;
    }
    return lanes;
}

// Tile pixel i's prediction from the pair, once its group is placed and tested.
[[gnu::always_inline]] inline void predictPixel(const TilePixel& t, const PlacedLanes& placed,
                                                const PlainLanes& plain, const PairPredictor& pair,
                                                const DenoiseOptions& options, float maxSkew, int i,
                                                Prediction& pr) {
    const int32_t status = placed.status[i];
    if (status == int32_t(PredictStatus::Accepted)) {
        sumPlain(plain, pair, i, pr);
    } else if (status == kWarped) {  // placed again, one pixel, for its kernel's map
        Placement pl;
        pr.status = place(t.point, t.id, pair, options, maxSkew, pl);
        if (pr.status == PredictStatus::Accepted)
            predictPlaced(pl, t.id, t.pure, pair, options, pr);
    } else {
        pr.status = PredictStatus(status);
    }
}

// Starts the tile's pixels; returns how many it has.
[[gnu::always_inline]] inline int startTile(const PreparedFrame& cur,
                                            const CameraUnprojection& camera, bool stillBackground,
                                            int frames, int x0, int y0, int x1, int y1,
                                            TilePixel* tile) {
    const int count = (x1 - x0) * (y1 - y0);
    for (int i = 0; i < count; ++i)
        startPixel(cur, camera, stillBackground, frames, x0 + i % (x1 - x0), y0 + i / (x1 - x0),
                   tile[i]);
    return count;
}
}  // namespace

void predictTile(const PreparedFrame& cur, const PairPredictor& pair,
                 const CameraUnprojection& camera, const DenoiseOptions& options, int x0, int y0,
                 int x1, int y1, std::span<Prediction> out) {
    const float maxSkew = std::sin(glm::radians(options.unwarpedTurnDegrees));
    TilePixel tile[kMaxTilePixels];
    const int count = startTile(cur, camera, false, 2, x0, y0, x1, y1, tile);
    const TileLanes lanes = lanesOf(tile, count);
    PlacedLanes placed;
    PlainLanes plain;
    for (int g = 0; g * kLanes < count; ++g) {
        placeGroup(lanes, pair, options, maxSkew, g, placed);
        testGroup(lanes, placed, pair, options.kernelA, g, plain);
    }
    for (int i = 0; i < count; ++i)
        predictPixel(tile[i], placed, plain, pair, options, maxSkew, i, out[size_t(i)]);
}

void filterTile(const PreparedFrame& cur, std::span<const PairPredictor> pairs,
                const CameraUnprojection& camera, const DenoiseOptions& options,
                bool stillBackground, int x0, int y0, int x1, int y1, DenoisedFrame& out) {
    const float maxSkew = std::sin(glm::radians(options.unwarpedTurnDegrees));
    TilePixel tile[kMaxTilePixels];
    const int count =
        startTile(cur, camera, stillBackground, int(pairs.size()) + 1, x0, y0, x1, y1, tile);
    int moving = 0;  // pixels that are predicted
    for (int i = 0; i < count; ++i) moving += !tile[i].still;
    if (moving == 0 || pairs.empty()) {
        finishTile(cur, tile, x0, y0, x1, y1, out);
        return;
    }
    const TileLanes lanes = lanesOf(tile, count);
    const int groups = (count + kLanes - 1) / kLanes;
    // Pair k + 1 is placed, and its footprint of the tile asked for, before pair k's kernels
    // run: the taps, two to a cache line, are the kernels' wait, and this gives them a pair's
    // work to arrive.
    PlacedLanes placements[2];
    auto placeAndPrefetch = [&](const PairPredictor& pair, PlacedLanes& placed)
        __attribute__((always_inline)) {
        for (int g = 0; g < groups; ++g) placeGroup(lanes, pair, options, maxSkew, g, placed);
        int fx0 = INT32_MAX, fx1 = INT32_MIN, fy0 = INT32_MAX, fy1 = INT32_MIN;
        for (int i = 0; i < count; ++i) {
            if (placed.status[i] != int32_t(PredictStatus::Accepted) && placed.status[i] != kWarped)
                continue;
            fx0 = std::min(fx0, int(placed.pjx[i]));
            fx1 = std::max(fx1, int(placed.pjx[i]));
            fy0 = std::min(fy0, int(placed.pjy[i]));
            fy1 = std::max(fy1, int(placed.pjy[i]));
        }
        const PreparedFrame& pred = *pair.predictor;
        // A footprint much larger than a tile's (a fast zoom) is not worth asking for at once.
        if (fx0 <= fx1 && (fx1 - fx0) * (fy1 - fy0) <= 32 * 32)
            for (int y = std::max(fy0 - 2, 0); y <= std::min(fy1 + 2, pred.frame.height - 1); ++y) {
                const int from = std::max(fx0 - 2, 0), to = std::min(fx1 + 2, pred.frame.width - 1);
                const char* first =
                    reinterpret_cast<const char*>(&pred.taps[pred.tapIndex(from, y)]);
                const char* last = reinterpret_cast<const char*>(&pred.taps[pred.tapIndex(to, y)]);
                for (const char* line = first; line < last; line += 64) __builtin_prefetch(line);
                __builtin_prefetch(last);
                // The keys: a row's may span a line more than 16 taps do.
                for (int x = from; x < to + 16; x += 16)
                    __builtin_prefetch(&pair.keys[pred.tapIndex(std::min(x, to), y)]);
            }
    };
    placeAndPrefetch(pairs[0], placements[0]);
    PlainLanes plain;
    Prediction pr;
    for (size_t k = 0; k < pairs.size(); ++k) {
        const PairPredictor& pair = pairs[k];
        const PlacedLanes& placed = placements[k & 1];
        if (k + 1 < pairs.size()) placeAndPrefetch(pairs[k + 1], placements[(k + 1) & 1]);
        for (int g = 0; g < groups; ++g) testGroup(lanes, placed, pair, options.kernelA, g, plain);
        for (int i = 0; i < count; ++i) {
            TilePixel& t = tile[i];
            if (t.still) continue;
            predictPixel(t, placed, plain, pair, options, maxSkew, i, pr);
            switch (pr.status) {
                case PredictStatus::Accepted:
                    blendPrediction(pr, predictableFields(cur, pair, pr, t), options.blendThreshold,
                                    t);
                    break;
                case PredictStatus::Offscreen:
                    ++t.offscreen;
                    break;
                case PredictStatus::Singular:
                    ++t.singular;
                    break;
                case PredictStatus::IdMismatch:
                    ++t.idMismatch;
                    break;
                case PredictStatus::Occluded:
                    ++t.occluded;
                    break;
            }
        }
    }
    if (options.blendThreshold > 0.0f) estimateSharedBias(cur, std::span(tile, size_t(count)));
    finishTile(cur, tile, x0, y0, x1, y1, out);
}
