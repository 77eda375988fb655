// Times the stages of rendering one scene file: loading it, building its Embree scenes (one per
// mesh, instanced), and rendering frames. For the glTF scale measurement (docs/bench/):
//
//   /usr/bin/time -v build/mcnr_scene_timing SCENE [FRAMES] [SPP]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <set>

#include "renderer/integrator.h"
#include "renderer/scene_json.h"

namespace {
double since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}
}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: mcnr_scene_timing SCENE [FRAMES] [SPP]\n");
        return 2;
    }
    try {
        const int frames = argc > 2 ? std::atoi(argv[2]) : 2;
        auto t = std::chrono::steady_clock::now();
        mcnr::Scene scene = mcnr::loadScene(argv[1]);
        if (argc > 3) scene.settings.samplesPerPixel = std::atoi(argv[3]);
        const double load = since(t);
        size_t triangles = 0, unique = 0;
        std::set<const mcnr::TriangleMesh*> meshes;
        for (const mcnr::Object& o : scene.objects)
            if (const auto* m = std::get_if<mcnr::SharedMeshShape>(&o.shape)) {
                triangles += m->mesh->triangles.size();
                if (meshes.insert(m->mesh.get()).second) unique += m->mesh->triangles.size();
            }
        t = std::chrono::steady_clock::now();
        mcnr::Renderer renderer(std::move(scene));
        const double build = since(t);
        std::printf("%s: %zu objects, %zu meshes, %zu unique triangles, %zu rendered\n", argv[1],
                    renderer.scene().objects.size(), meshes.size(), unique, triangles);
        std::printf("load %.3f s, build %.3f s\n", load, build);
        for (int f = 0; f < frames && f < renderer.scene().settings.frameCount; ++f) {
            mcnr::FrameStats stats;
            t = std::chrono::steady_clock::now();
            renderer.renderFrame(f, &stats);
            std::printf("frame %d (%dx%d, %d spp): %.3f s, %.2f Mrays\n", f,
                        renderer.scene().settings.width, renderer.scene().settings.height,
                        renderer.scene().settings.samplesPerPixel, since(t),
                        double(stats.rays()) * 1e-6);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "mcnr_scene_timing: %s\n", e.what());
        return 2;
    }
    return 0;
}
