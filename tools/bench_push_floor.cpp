// Floors of one denoiser push at the frame's size (issue 15), built into mcnr_bench_denoise:
// what the paper's window mean costs on this machine with none of the work around it (no
// placement, no test but one key compare, no blend, no spatial stage, no frame preparation),
// over planes as large as a push's. Each floor touches the bytes a push must touch at least:
// the newest frame's five fields read and written as one 32-byte half-float tap; per pixel, for
// each of the n - 1 predictor frames, its tap and 4-byte key read; the current pixel's fields
// read and its five fields, acceptance counts and drop reasons (6 bytes a field), effective
// counts and beauty written.
//   BM_PushStreamFloor: one tap per prediction, in pixel order: the memory traffic alone.
//   BM_PushKernelFloor: the plain 4x4 per prediction (16 taps multiplied and added with fixed
//     Keys weights), by 8x8 tiles as the tile kernel goes, each predictor frame's footprint of
//     the tile converted to floats once, the next tile's footprint prefetched; per_read:1
//     converts each tap at each read instead (as the tile kernel does).
// AVX-512 only (vcvtph2ps and vcvtps2ph on 16 lanes, as the tile kernel's build).
#include <benchmark/benchmark.h>
#include <immintrin.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <glm/glm.hpp>
#include <type_traits>
#include <vector>

#include "tools/bench_denoise.h"

namespace {

struct alignas(32) HalfTap {
    uint16_t v[16];
};

struct FloorPlanes {
    static constexpr int kApron = 2;           // as PreparedFrame's taps
    int width = 0, height = 0, stride = 0;     // stride: the padded width
    std::vector<std::vector<HalfTap>> taps;    // per frame of the window (padded), the newest last
    std::vector<std::vector<uint32_t>> keys;   // per predictor frame
    std::array<std::vector<glm::vec3>, 5> in;  // the fields of the current and the newest frame
    std::array<std::vector<glm::vec3>, 5> out;
    std::vector<glm::vec3> beauty;
    std::array<std::vector<uint8_t>, 30> counts;  // per field: accepted, 5 drop reasons
    std::array<std::vector<float>, 5> effective;

    FloorPlanes(int w, int h, int n) : width(w), height(h), stride(w + 2 * kApron) {
        const size_t pixels = size_t(w) * size_t(h);
        taps.assign(size_t(n), std::vector<HalfTap>(size_t(stride) * size_t(h + 2 * kApron)));
        keys.assign(size_t(n - 1), std::vector<uint32_t>(pixels, 7u));
        for (auto& plane : in) plane.assign(pixels, glm::vec3(0.25f));
        for (auto& plane : out) plane.assign(pixels, glm::vec3(0.0f));
        beauty.assign(pixels, glm::vec3(0.0f));
        for (auto& plane : counts) plane.assign(pixels, 0);
        for (auto& plane : effective) plane.assign(pixels, 0.0f);
    }
    size_t pixel(int x, int y) const { return size_t(y) * size_t(width) + size_t(x); }
    size_t tap(int x, int y) const {
        return size_t(y + kApron) * size_t(stride) + size_t(x + kApron);
    }
};

#define MCNR_FLOOR_TARGET __attribute__((target("arch=x86-64-v4"), always_inline)) inline

MCNR_FLOOR_TARGET __m512 loadTap(const HalfTap* t) {
    return _mm512_maskz_cvtph_ps(0xffff, _mm256_load_si256(reinterpret_cast<const __m256i*>(t)));
}

// The newest frame's tap of pixel (x, y), from its fields.
MCNR_FLOOR_TARGET void writeNewestTap(FloorPlanes& f, int x, int y) {
    alignas(64) float t[16] = {};
    for (size_t k = 0; k < 5; ++k) std::memcpy(t + 3 * k, &f.in[k][f.pixel(x, y)], 12);
    _mm256_store_si256(reinterpret_cast<__m256i*>(&f.taps.back()[f.tap(x, y)]),
                       _mm512_maskz_cvtps_ph(0xffff, _mm512_load_ps(t), _MM_FROUND_TO_NEAREST_INT));
}

// Pixel p's output planes from the sum of its predictions.
MCNR_FLOOR_TARGET void writeOutputs(FloorPlanes& f, size_t p, __m512 sum, uint32_t accepted) {
    alignas(64) float s[16];
    _mm512_store_ps(s, sum);
    glm::vec3 beauty(0.0f);
    for (size_t k = 0; k < 5; ++k) {
        const glm::vec3 v = f.in[k][p] + glm::vec3(s[3 * k], s[3 * k + 1], s[3 * k + 2]);
        f.out[k][p] = v;
        beauty += v;
        f.effective[k][p] = float(accepted);
        for (size_t r = 0; r < 6; ++r) f.counts[6 * k + r][p] = uint8_t(accepted + r);
    }
    f.beauty[p] = beauty;
}

__attribute__((target("arch=x86-64-v4"), noinline)) void streamFloorRow(FloorPlanes& f, int y) {
    for (int x = 0; x < f.width; ++x) writeNewestTap(f, x, y);
    for (int x = 0; x < f.width; ++x) {
        const size_t p = f.pixel(x, y);
        __m512 sum = _mm512_setzero_ps();
        uint32_t accepted = 1;
        for (size_t k = 0; k < f.keys.size(); ++k) {
            const bool same = f.keys[k][p] == f.keys[0][p];
            sum = _mm512_add_ps(
                sum, _mm512_maskz_mov_ps(same ? 0xffff : 0, loadTap(&f.taps[k][f.tap(x, y)])));
            accepted += same;
        }
        writeOutputs(f, p, sum, accepted);
    }
}

// Keys weights (a = -0.75) at the fraction 0.3.
constexpr std::array<float, 4> kKeys = {-0.1102f, 0.8587f, 0.2818f, -0.0303f};
constexpr int kTile = 8, kFootprint = kTile + 3;

// The sum of one prediction of the plain 4x4 whose first tap is `first`, `stride` taps a row.
template <class Tap>
MCNR_FLOOR_TARGET __m512 sum4x4(const Tap* first, size_t stride) {
    __m512 rows[4];
    for (size_t j = 0; j < 4; ++j) {
        rows[j] = _mm512_setzero_ps();
        for (size_t i = 0; i < 4; ++i) {
            const Tap* t = first + j * stride + i;
            __m512 v;
            if constexpr (std::is_same_v<Tap, HalfTap>)
                v = loadTap(t);
            else
                v = _mm512_load_ps(t->v);
            rows[j] = _mm512_fmadd_ps(v, _mm512_set1_ps(kKeys[i] * kKeys[j]), rows[j]);
        }
    }
    return _mm512_add_ps(_mm512_add_ps(rows[0], rows[1]), _mm512_add_ps(rows[2], rows[3]));
}

struct alignas(64) FloatTap {
    float v[16];
};

// The tile's predictions. Each predictor frame's footprint of the tile is converted to floats
// once (a tap is read by up to 16 of the tile's 4x4s), or, with perRead, at each read.
__attribute__((target("arch=x86-64-v4"), noinline)) void kernelFloorTile(FloorPlanes& f, int x0,
                                                                         int y0, bool perRead) {
    const int x1 = std::min(x0 + kTile, f.width), y1 = std::min(y0 + kTile, f.height);
    const size_t predictors = f.keys.size();
    // The next tile's footprint in every predictor frame, asked for now (the next tile in the
    // row; tiles of a row are handed out together).
    const int nx = x1 < f.width ? x1 : 0, ny = x1 < f.width ? y0 : y1;
    if (ny < f.height)
        for (size_t k = 0; k < predictors; ++k)
            for (int y = ny - 1; y < std::min(ny + kTile + 2, f.height + 1); ++y)
                for (int x = nx - 1; x < nx + kTile + 2; x += 2)
                    _mm_prefetch(reinterpret_cast<const char*>(&f.taps[k][f.tap(x, y)]),
                                 _MM_HINT_T0);
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) writeNewestTap(f, x, y);
    static thread_local std::vector<FloatTap> footprints;
    if (!perRead) {
        // The taps the tile's 4x4s read: one before the tile and two after, within the apron.
        const int w = x1 - x0 + 3, h = y1 - y0 + 3;
        footprints.resize(predictors * kFootprint * kFootprint);
        for (size_t k = 0; k < predictors; ++k)
            for (int j = 0; j < h; ++j)
                for (int i = 0; i < w; ++i)
                    _mm512_store_ps(
                        footprints[(k * kFootprint + size_t(j)) * kFootprint + size_t(i)].v,
                        loadTap(&f.taps[k][f.tap(x0 - 1 + i, y0 - 1 + j)]));
    }
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
            const size_t p = f.pixel(x, y);
            __m512 sum = _mm512_setzero_ps();
            uint32_t accepted = 1;
            for (size_t k = 0; k < predictors; ++k) {
                const __m512 prediction =
                    perRead ? sum4x4(&f.taps[k][f.tap(x - 1, y - 1)], size_t(f.stride))
                            : sum4x4(&footprints[(k * kFootprint + size_t(y - y0)) * kFootprint +
                                                 size_t(x - x0)],
                                     kFootprint);
                const bool same = f.keys[k][p] == f.keys[0][p];
                sum = _mm512_add_ps(sum, _mm512_maskz_mov_ps(same ? 0xffff : 0, prediction));
                accepted += same;
            }
            writeOutputs(f, p, sum, accepted);
        }
}

bool skipWithoutAvx512(benchmark::State& state) {
    if (__builtin_cpu_supports("avx512f")) return false;
    state.SkipWithError("the push floors are built for AVX-512 only");
    return true;
}

// Runs `push` once per iteration, each time beside a render of as many pixels at the paper's
// sampling (as BM_DenoiseFrame does), and sets the rate and per_render (the target: 0.3).
template <class Push>
void runPushes(benchmark::State& state, const FloorPlanes& f, Push&& push) {
    const double pixels = double(f.width) * double(f.height);
    std::vector<double> perRender;
    for (auto _ : state) {
        state.PauseTiming();
        const double render = mcnr::bench::renderSecondsPerPixel() * pixels;
        state.ResumeTiming();
        const auto start = std::chrono::steady_clock::now();
        push();
        benchmark::ClobberMemory();
        const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
        perRender.push_back(took.count() / render);
    }
    state.counters["Mpixel_per_s"] =
        benchmark::Counter(pixels * 1e-6 * double(state.iterations()), benchmark::Counter::kIsRate);
    state.counters["per_render"] = mcnr::bench::medianOf(perRender);
}

void BM_PushStreamFloor(benchmark::State& state) {
    if (skipWithoutAvx512(state)) return;
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                size_t(state.range(3)));
    FloorPlanes f(int(state.range(0)), int(state.range(1)), int(state.range(2)));
    runPushes(state, f,
              [&] { tbb::parallel_for(0, f.height, [&](int y) { streamFloorRow(f, y); }); });
}

void BM_PushKernelFloor(benchmark::State& state) {
    if (skipWithoutAvx512(state)) return;
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                size_t(state.range(3)));
    FloorPlanes f(int(state.range(0)), int(state.range(1)), int(state.range(2)));
    const bool perRead = state.range(4) != 0;
    const int tilesX = (f.width + kTile - 1) / kTile, tilesY = (f.height + kTile - 1) / kTile;
    runPushes(state, f, [&] {
        tbb::parallel_for(
            tbb::blocked_range<int>(0, tilesX * tilesY), [&](const tbb::blocked_range<int>& r) {
                for (int t = r.begin(); t != r.end(); ++t)
                    kernelFloorTile(f, (t % tilesX) * kTile, (t / tilesX) * kTile, perRead);
            });
    });
}

}  // namespace

BENCHMARK(BM_PushStreamFloor)
    ->ArgNames({"w", "h", "n", "threads"})
    ->Args({320, 243, 9, 2})
    ->Args({1920, 1080, 9, 2})
    ->Args({1920, 1080, 9, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_PushKernelFloor)
    ->ArgNames({"w", "h", "n", "threads", "per_read"})
    ->Args({320, 243, 9, 2, 0})
    ->Args({320, 243, 9, 2, 1})
    ->Args({1920, 1080, 9, 2, 0})
    ->Args({1920, 1080, 9, 2, 1})
    ->Args({1920, 1080, 9, 1, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
