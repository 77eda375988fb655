// Denoiser speed: milliseconds per frame for a full window of n frames, at 320x243 and
// 1920x1080 (n = 3, 5, 9; 1 and 2 threads for n = 9), on rendered paper-wood frames. Per frame is
// what a steady stream costs: one push prepares the new frame and denoises the one n/2 behind it.
// per_render is a push's time over that of rendering as many pixels at the paper's sampling,
// timed beside it (the median of the repetition's pairs).
//   build/mcnr_bench_denoise --benchmark_repetitions=5
// The floors of a push, memory included, are in bench_push_floor.cpp.
#include "tools/bench_denoise.h"

#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>

#include "denoise/denoiser.h"
#include "renderer/integrator.h"
#include "renderer/scene_json.h"
#include "tools/memory.h"

namespace {

using namespace mcnr;

Scene paperWood(int width, int height) {
    Scene scene = loadScene(std::string(MCNR_SOURCE_DIR) + "/scenes/paper-wood.json");
    scene.settings.width = width;
    scene.settings.height = height;
    return scene;
}

const std::vector<Frame>& frames(int width, int height) {
    static std::map<std::pair<int, int>, std::vector<Frame>> cache;
    auto& v = cache[{width, height}];
    if (v.empty()) {
        Renderer renderer(paperWood(width, height));
        for (int f = 11; f < 20; ++f) v.push_back(renderer.renderFrame(f));
    }
    return v;
}

}  // namespace

namespace mcnr::bench {
double renderSecondsPerPixel() {
    static Renderer renderer(paperWood(320, 243));
    static Frame f;
    const auto start = std::chrono::steady_clock::now();
    renderer.renderFrame(15, f);
    const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
    return took.count() / (320.0 * 243.0);
}

double medianOf(std::vector<double>& values) {
    std::nth_element(values.begin(), values.begin() + ptrdiff_t(values.size() / 2), values.end());
    return values[values.size() / 2];
}
}  // namespace mcnr::bench

namespace {
using mcnr::bench::medianOf;
using mcnr::bench::renderSecondsPerPixel;

void BM_DenoiseFrame(benchmark::State& state) {
    const int width = int(state.range(0)), height = int(state.range(1)), n = int(state.range(2));
    const auto& input = frames(width, height);
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                size_t(state.range(3)));
    DenoiseOptions options;
    options.window = n;
    const int centre = 4;
    // Minor page faults of the timed pushes: on this VM a push that maps fresh memory (the
    // first repetitions at 1080p) runs 20-25% slower, so a median should come from pushes
    // without them.
    double faults = 0;
    // Each push beside a render of as many pixels at the paper's sampling (the 0.3x),
    // timed just before it: the machine's speed drifts by up to 2x within minutes here, and
    // the ratio of two runs moments apart drifts far less than either.
    std::vector<double> perRender;
    for (auto _ : state) {
        state.PauseTiming();
        // Built and torn down untimed: a steady stream frees one frame per push, not a window.
        auto d = std::make_unique<Denoiser>(options);
        for (int f = centre - n / 2; f < centre + n / 2; ++f) d->push(input[size_t(f)]);
        Frame last = input[size_t(centre + n / 2)];
        const double render = renderSecondsPerPixel() * double(width) * double(height);
        rusage before, after;
        getrusage(RUSAGE_SELF, &before);
        state.ResumeTiming();
        const auto start = std::chrono::steady_clock::now();
        auto out = d->push(std::move(last));  // prepares the newest frame, denoises the centre one
        benchmark::DoNotOptimize(out.data());
        const std::chrono::duration<double> push = std::chrono::steady_clock::now() - start;
        state.PauseTiming();
        perRender.push_back(push.count() / render);
        getrusage(RUSAGE_SELF, &after);
        faults += double(after.ru_minflt - before.ru_minflt);
        d.reset();
        out.clear();
        state.ResumeTiming();
    }
    state.counters["Mpixel_per_s"] = benchmark::Counter(
        double(width) * height * 1e-6 * double(state.iterations()), benchmark::Counter::kIsRate);
    state.counters["faults_per_push"] = faults / double(state.iterations());
    state.counters["per_render"] = medianOf(perRender);  // the target: 0.3
}

// The arithmetic floor of the paper's kernel: per pixel, n - 1 predictions of 16 taps, each tap
// a 16-float multiply and add summed pairwise as the denoiser's interior 4x4 does (no FMA, as
// there), then added to the pixel's sum. Every tap comes from a table that stays in L1, and
// there is no placement, weight, id test or normalisation: no implementation of the paper's
// kernel over the 15 floats of five fields can cost less per frame.
using Float16 = float __attribute__((vector_size(64)));
__attribute__((target_clones("avx512f", "avx2", "avx", "default"), noinline)) void kernelArithmetic(
    const Float16* taps, const float* weights, size_t begin, size_t end, int predictions,
    Float16& out) {
    Float16 total{};
    for (size_t p = begin; p < end; ++p) {
        Float16 sum{};
        for (int k = 0; k < predictions; ++k) {
            const Float16* t = taps + ((p + 5 * size_t(k)) & 31);  // 48 entries: 3 KB
            const float* w = weights + ((p + size_t(k)) & 15) * 16;
            Float16 rows[4];
            for (int j = 0; j < 4; ++j)
                rows[j] = (w[4 * j] * t[4 * j] + w[4 * j + 1] * t[4 * j + 1]) +
                          (w[4 * j + 2] * t[4 * j + 2] + w[4 * j + 3] * t[4 * j + 3]);
            sum += (rows[0] + rows[1]) + (rows[2] + rows[3]);
        }
        total += sum;
    }
    out = total;
}

void BM_KernelArithmeticFloor(benchmark::State& state) {
    const size_t pixels = size_t(state.range(0)) * size_t(state.range(1));
    const int n = int(state.range(2));
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                size_t(state.range(3)));
    std::vector<Float16> taps(48);
    std::vector<float> weights(16 * 16);
    for (size_t i = 0; i < taps.size(); ++i)
        for (int c = 0; c < 16; ++c) taps[i][c] = float((i * 16 + size_t(c)) % 97) / 97.0f;
    for (size_t i = 0; i < weights.size(); ++i) weights[i] = float(i % 13) / 13.0f - 0.25f;
    for (auto _ : state) {
        tbb::parallel_for(
            tbb::blocked_range<size_t>(0, pixels, 4096), [&](const tbb::blocked_range<size_t>& r) {
                Float16 out;
                kernelArithmetic(taps.data(), weights.data(), r.begin(), r.end(), n - 1, out);
                benchmark::DoNotOptimize(out);
            });
    }
    state.counters["Mpixel_per_s"] = benchmark::Counter(
        double(pixels) * 1e-6 * double(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_RenderFrameAtPaperSampling(benchmark::State& state) {
    const int width = int(state.range(0)), height = int(state.range(1));
    Renderer renderer(paperWood(width, height));
    Frame f;
    for (auto _ : state) renderer.renderFrame(15, f);
}

}  // namespace

BENCHMARK(BM_RenderFrameAtPaperSampling)
    ->Args({320, 243})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_DenoiseFrame)
    ->ArgNames({"w", "h", "n", "threads"})
    ->Args({320, 243, 9, 2})
    ->Args({320, 243, 5, 2})
    ->Args({320, 243, 3, 2})
    ->Args({320, 243, 9, 1})
    ->Args({1920, 1080, 9, 2})
    ->Args({1920, 1080, 5, 2})
    ->Args({1920, 1080, 3, 2})
    ->Args({1920, 1080, 9, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK(BM_KernelArithmeticFloor)
    ->ArgNames({"w", "h", "n", "threads"})
    ->Args({320, 243, 9, 2})
    ->Args({320, 243, 9, 1})
    ->Args({1920, 1080, 9, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

int main(int argc, char** argv) {
    mcnr::keepFreedMemory();
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
