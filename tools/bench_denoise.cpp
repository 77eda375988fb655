// Denoiser speed: milliseconds per frame for a full window of n frames, at 320x243 and
// 1920x1080 (n = 3, 5, 9; 1 and 2 threads for n = 9), on rendered paper-wood frames. Per frame is
// what a steady stream costs: one push prepares the new frame and denoises the one n/2 behind it.
//   build/mcnr_bench_denoise --benchmark_repetitions=5
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <map>
#include <memory>

#include "denoise/denoiser.h"
#include "renderer/integrator.h"
#include "renderer/scene_json.h"
#include "tools/memory.h"

namespace {

using namespace mcnr;

const std::vector<Frame>& frames(int width, int height) {
    static std::map<std::pair<int, int>, std::vector<Frame>> cache;
    auto& v = cache[{width, height}];
    if (v.empty()) {
        Scene scene = loadScene(std::string(MCNR_SOURCE_DIR) + "/scenes/paper-wood.json");
        scene.settings.width = width;
        scene.settings.height = height;
        Renderer renderer(scene);
        for (int f = 11; f < 20; ++f) v.push_back(renderer.renderFrame(f));
    }
    return v;
}

void BM_DenoiseFrame(benchmark::State& state) {
    const int width = int(state.range(0)), height = int(state.range(1)), n = int(state.range(2));
    const auto& input = frames(width, height);
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                size_t(state.range(3)));
    DenoiseOptions options;
    options.window = n;
    const int centre = 4;
    for (auto _ : state) {
        state.PauseTiming();
        // Built and torn down untimed: a steady stream frees one frame per push, not a window.
        auto d = std::make_unique<Denoiser>(options);
        for (int f = centre - n / 2; f < centre + n / 2; ++f) d->push(input[size_t(f)]);
        Frame last = input[size_t(centre + n / 2)];
        state.ResumeTiming();
        auto out = d->push(std::move(last));  // prepares the newest frame, denoises the centre one
        benchmark::DoNotOptimize(out.data());
        state.PauseTiming();
        d.reset();
        out.clear();
        state.ResumeTiming();
    }
    state.counters["Mpixel_per_s"] = benchmark::Counter(
        double(width) * height * 1e-6 * double(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_RenderFrameAtPaperSampling(benchmark::State& state) {
    const int width = int(state.range(0)), height = int(state.range(1));
    Scene scene = loadScene(std::string(MCNR_SOURCE_DIR) + "/scenes/paper-wood.json");
    scene.settings.width = width;
    scene.settings.height = height;
    Renderer renderer(scene);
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

int main(int argc, char** argv) {
    mcnr::keepFreedMemory();
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
