// Analytic model timings: a 400 x 400 p* field by each method, the full regime diagram
// (50 apertures) and the 3D disc thresholds. Run:
//   build/bench/analytic/bench_analytic --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <vector>

#include "analytic/band.hpp"
#include "analytic/disc.hpp"
#include "analytic/regime.hpp"

namespace an = fluidize::analytic;

namespace {

std::vector<double> nodes(int n, double lo, double hi) {
  std::vector<double> v(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) v[static_cast<std::size_t>(i)] = lo + (hi - lo) * i / (n - 1);
  return v;
}

void field(benchmark::State& st, an::Method m) {
  const an::Band b = an::make_band(0.1, 0.6, 1.0);
  const auto xs = nodes(400, -0.5, 0.5), ys = nodes(400, 0.0, 1.0);
  for (auto _ : st) benchmark::DoNotOptimize(an::band_pressure_grid(b, xs, ys, m));
  st.counters["points"] = 400.0 * 400.0;
}

void BM_Field400_Fourier(benchmark::State& st) { field(st, an::Method::fourier); }
void BM_Field400_Images(benchmark::State& st) { field(st, an::Method::images); }

void BM_RegimeDiagram50(benchmark::State& st) {
  const auto a = an::diagram_apertures(50);
  for (auto _ : st) benchmark::DoNotOptimize(an::regime_diagram(a, 0.6));
}

void BM_DiscThresholds(benchmark::State& st) {
  for (auto _ : st) {
    const an::DiscModel m{an::DiscSetup{}};
    benchmark::DoNotOptimize(m.thresholds());
  }
}

}  // namespace

BENCHMARK(BM_Field400_Fourier)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Field400_Images)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RegimeDiagram50)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DiscThresholds)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
