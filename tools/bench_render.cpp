// Renderer throughput on paper-wood at 320x243: rays per second for the full render, and the
// same rays cast through Embree with no shading (the cost floor). Run with repetitions and
// read the medians; the ratio is printed at the end. On a machine shared with other work,
// BM_RenderAndFloorOneThread's ratio (fastest of each by thread CPU time) moves less.
//   build/mcnr_bench --benchmark_repetitions=5
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>

#include "renderer/integrator.h"
#include "renderer/scene_json.h"
#include "tools/frame_io.h"
#include "tools/memory.h"

namespace {

using namespace mcnr;

constexpr int kFrame = 15;

Renderer& paperWood() {
    static Renderer renderer(loadScene(std::string(MCNR_SOURCE_DIR) + "/scenes/paper-wood.json"));
    return renderer;
}

void renderFrames(benchmark::State& state) {
    Renderer& renderer = paperWood();
    uint64_t rays = 0;
    Frame f;  // reused, as a render loop reuses its frame buffers
    for (auto _ : state) {
        FrameStats stats;
        renderer.renderFrame(kFrame, f, &stats);
        benchmark::DoNotOptimize(f.beauty.data());
        rays += stats.rays();
    }
    state.counters["rays_per_s"] = benchmark::Counter(double(rays), benchmark::Counter::kIsRate);
    state.counters["rays_per_frame"] = double(rays) / double(state.iterations());
}

void BM_RenderFrame(benchmark::State& state) {
    renderFrames(state);
}

// The same on one worker thread: the scaling from 1 to all cores.
void BM_RenderFrameOneThread(benchmark::State& state) {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    renderFrames(state);
}

// Casts the recorded rays again in the same calls (single rays, then the shadow-ray batches),
// with no shading.
void castRecorded(const EmbreeScene& embree, const RayRecording& rec) {
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, rec.tiles.size(), 1),
        [&](const tbb::blocked_range<size_t>& range) {
            RayStats stats;
            alignas(16) RTCRay rays[kMaxOcclusionBatch];
            uint32_t blockers[kMaxOcclusionBatch];
            for (size_t t = range.begin(); t != range.end(); ++t) {
                const RayLog& log = rec.tiles[t];
                uint32_t sink = 0;
                for (const Ray& r : log.intersect) sink += embree.intersect(r, stats).objectId;
                uint32_t begin = 0;
                for (uint32_t end : log.occlusionBatchEnds) {
                    // Each ray written once in Embree's form, as the renderer writes them.
                    for (uint32_t i = begin; i < end; ++i)
                        rays[i - begin] = toRTCRay(log.occlusion[i]);
                    embree.occluders(std::span(rays, end - begin), std::span(blockers, end - begin),
                                     stats);
                    sink += blockers[0];
                    begin = end;
                }
                benchmark::DoNotOptimize(sink);
            }
        },
        tbb::simple_partitioner());
}

uint64_t rayCount(const RayRecording& rec) {
    uint64_t rays = 0;
    for (const RayLog& t : rec.tiles) rays += t.intersect.size() + t.occlusion.size();
    return rays;
}

void BM_RayCastFloor(benchmark::State& state) {
    Renderer& renderer = paperWood();
    RayRecording rec;
    renderer.renderFrame(kFrame, nullptr, {}, &rec);  // leaves the Embree scene at kFrame
    const uint64_t raysPerFrame = rayCount(rec);
    for (auto _ : state) castRecorded(renderer.embree(), rec);
    state.counters["rays_per_s"] = benchmark::Counter(
        double(raysPerFrame) * double(state.iterations()), benchmark::Counter::kIsRate);
    state.counters["rays_per_frame"] = double(raysPerFrame);
}

// The CPU time of the calling thread, which does all the work when TBB may use one thread.
double threadSeconds() {
    timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// The render and the floor in turn on one thread, each iteration one of each, timed by the
// thread's CPU time: the fastest of each gives the ratio least disturbed by other work on the
// machine (time sliced away is not counted).
void BM_RenderAndFloorOneThread(benchmark::State& state) {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    Renderer& renderer = paperWood();
    RayRecording rec;
    renderer.renderFrame(kFrame, nullptr, {}, &rec);
    Frame f;
    double render = 1e30, floor = 1e30;
    for (auto _ : state) {
        const double start = threadSeconds();
        renderer.renderFrame(kFrame, f);
        benchmark::DoNotOptimize(f.beauty.data());
        const double between = threadSeconds();
        castRecorded(renderer.embree(), rec);
        render = std::min(render, between - start);
        floor = std::min(floor, threadSeconds() - between);
    }
    state.counters["render_ms"] = render * 1e3;
    state.counters["floor_ms"] = floor * 1e3;
    state.counters["ratio"] = render / floor;
}

// Writing a rendered frame's two EXRs (OpenEXR compresses on its own threads), colour in half
// (arg 0: what denoised/ and final/ hold) or float (arg 1: noisy/). The CPU time of all threads
// is what `mcnr run`'s writer takes from rendering and denoising.
void BM_WriteFrameExr(benchmark::State& state) {
    Renderer& renderer = paperWood();
    Frame f;
    renderer.renderFrame(kFrame, f);
    ExrHeader header = exrHeaderFor(renderer, "0123456789abcdef",
                                    state.range(0) ? ColourDepth::Float : ColourDepth::Half);
    const std::string path = std::filesystem::temp_directory_path() /
                             ("mcnr_bench_write_" + std::to_string(getpid()) + ".exr");
    for (auto _ : state) writeFrameExr(path, f, header);
    std::filesystem::remove(path);
    std::filesystem::remove(bookkeepingPath(path));
    state.counters["Mpixel_per_s"] = benchmark::Counter(
        double(f.pixelCount()) * double(state.iterations()) * 1e-6, benchmark::Counter::kIsRate);
}

// CPU times are of the whole process (all worker threads): on a machine shared with other work
// they change less than the real times, so the ratio is printed for both.
BENCHMARK(BM_RenderFrame)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->MinTime(2.0);
BENCHMARK(BM_RayCastFloor)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->MinTime(2.0);
BENCHMARK(BM_RenderFrameOneThread)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->MinTime(2.0);
BENCHMARK(BM_WriteFrameExr)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->MinTime(2.0);
BENCHMARK(BM_RenderAndFloorOneThread)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(4.0);

// Prints the results as usual and remembers each benchmark's median (or only) real and CPU time.
class RatioReporter : public benchmark::ConsoleReporter {
  public:
    void ReportRuns(const std::vector<Run>& runs) override {
        ConsoleReporter::ReportRuns(runs);
        for (const Run& r : runs) {
            const bool median = r.run_type == Run::RT_Aggregate && r.aggregate_name == "median";
            if (median ||
                (r.run_type == Run::RT_Iteration && !medians_.count(r.run_name.function_name))) {
                medians_[r.run_name.function_name] = r.GetAdjustedRealTime();
                cpuMedians_[r.run_name.function_name] = r.GetAdjustedCPUTime();
            }
        }
    }
    std::map<std::string, double> medians_, cpuMedians_;
};

}  // namespace

int main(int argc, char** argv) {
    keepFreedMemory();
    benchmark::Initialize(&argc, argv);
    RatioReporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
    const auto& m = reporter.medians_;
    if (m.count("BM_RenderFrame") && m.count("BM_RayCastFloor"))
        std::printf(
            "\nshading cost on top of the ray-cast floor: render / floor = %.3f (median times %.2f "
            "ms / %.2f ms)\n",
            m.at("BM_RenderFrame") / m.at("BM_RayCastFloor"), m.at("BM_RenderFrame"),
            m.at("BM_RayCastFloor"));
    const auto& cpu = reporter.cpuMedians_;
    if (cpu.count("BM_RenderFrame") && cpu.count("BM_RayCastFloor"))
        std::printf("the same in CPU time of all threads: %.3f (%.2f ms / %.2f ms)\n",
                    cpu.at("BM_RenderFrame") / cpu.at("BM_RayCastFloor"), cpu.at("BM_RenderFrame"),
                    cpu.at("BM_RayCastFloor"));
    if (m.count("BM_RenderFrame") && m.count("BM_RenderFrameOneThread"))
        std::printf("render scaling from 1 thread to all cores: %.2fx (%.2f ms / %.2f ms)\n",
                    m.at("BM_RenderFrameOneThread") / m.at("BM_RenderFrame"),
                    m.at("BM_RenderFrameOneThread"), m.at("BM_RenderFrame"));
    benchmark::Shutdown();
    return 0;
}
