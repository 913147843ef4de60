// Google Benchmark of headless rendering (issue 5 targets: a 1024x1024 slice of 8000 spheres
// under 1 s, a chart under 0.5 s), through the OSMesa canvas the packlab command uses.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vtkContextView.h>
#include <vtkNew.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>

#include "offscreen.hpp"
#include "packlab/render/chart.hpp"
#include "packlab/render/slice_view.hpp"

namespace {

constexpr double um = 1e-6;

// 20^3 = 8000 spheres on a jittered lattice (deterministic), two species.
packlab::Frame lattice_frame() {
    packlab::Frame f;
    const int n = 20;
    f.reference_radius = 0.5 * um;
    f.box_edge = n * 1.0 * um;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k) {
                const double jit = 0.1 * std::sin(1.7 * i + 2.3 * j + 3.1 * k);
                f.x.push_back((i + 0.5 + jit) * um);
                f.y.push_back((j + 0.5 - jit) * um);
                f.z.push_back((k + 0.5) * um);
                f.radius.push_back(0.45 * um);
                f.species.push_back((i + j + k) % 2);
            }
    f.species_names = {"A", "B"};
    return f;
}

// A whole-box slab (all 8000 spheres) to PNG bytes, context creation included.
void slice_1024_8000(benchmark::State& state) {
    const packlab::Frame f = lattice_frame();
    packlab::render::SliceOptions o;
    o.thickness = 20;
    for (auto _ : state) {
        packlab::headless::OffscreenCanvas canvas(1024, 1024);
        vtkNew<vtkRenderer> renderer;
        canvas.window()->AddRenderer(renderer);
        state.counters["drawn"] = static_cast<double>(packlab::render::add_slice(renderer, f, o));
        benchmark::DoNotOptimize(canvas.png_bytes());
    }
}

void chart_800x600(benchmark::State& state) {
    packlab::render::Curve c;
    c.label = "data";
    for (int k = 0; k < 200; ++k) {
        c.x.push_back(0.01 * k);
        c.y.push_back(std::exp(-0.01 * k));
    }
    packlab::render::ChartOptions co;
    co.title = "speed";
    for (auto _ : state) {
        packlab::headless::OffscreenCanvas canvas(800, 600);
        vtkNew<vtkContextView> view;
        view->SetRenderWindow(canvas.window());
        packlab::render::add_chart(view, {c}, co);
        benchmark::DoNotOptimize(canvas.png_bytes());
    }
}

}  // namespace

BENCHMARK(slice_1024_8000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(chart_800x600)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
