// Google Benchmark of the PFV phases on a packing file (default: the YADE-made 5000-sphere
// paper packing). Usage: bench_pfv [packing.csv] [google-benchmark flags].
#include <benchmark/benchmark.h>

#include <cstdint>
#include <string>
#include <vector>

#include "core/rng.hpp"
#include "io/packing_file.hpp"
#include "pfv/flow.hpp"

namespace {

std::string g_packing = FLUIDIZE_SOURCE_DIR "/studies/data/yade_periodic_5000.csv";

const fluidize::Packing& packing() {
  static const fluidize::Packing p = fluidize::io::read_packing(g_packing);
  return p;
}

void BM_Remesh(benchmark::State& state) {
  const auto& p = packing();
  fluidize::pfv::FlowSolver flow(fluidize::pfv::FlowParams{});
  for (auto _ : state) flow.remesh(p.centers, p.radii, {p.period_x, p.period_z, 0.0});
  const auto& t = flow.timings();
  state.counters["triangulate_s"] = t.triangulate_s;
  state.counters["geometry_s"] = t.geometry_s;
  state.counters["factorize_s"] = t.factorize_s;
  state.counters["pores"] = static_cast<double>(flow.pores());
}
BENCHMARK(BM_Remesh)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_Step(benchmark::State& state) {
  const auto& p = packing();
  fluidize::pfv::FlowParams params;
  params.solver = state.range(0) ? fluidize::pfv::LinearSolver::pcg : fluidize::pfv::LinearSolver::cholmod;
  fluidize::pfv::FlowSolver flow(params);
  flow.remesh(p.centers, p.radii, {p.period_x, p.period_z, 0.0});
  flow.set_injection({fluidize::pfv::Aperture::band, 0.5 * p.period_x, 0, 0.1 * p.period_x, 1e-4});
  std::vector<fluidize::Vec3> v(p.size());
  fluidize::Rng rng(1);
  for (auto& x : v) x = {rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3)};
  for (auto _ : state) {
    flow.set_velocities(v);
    flow.solve();
    flow.compute_forces();
  }
}
BENCHMARK(BM_Step)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The memory floor of a back-substitution: read a buffer the size of the paper packing's factor
// (3.36 M doubles = 27 MB; one solve reads it twice) with eight independent sums. Arg: MB.
void BM_StreamRead(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0)) * 1000000 / sizeof(double);
  std::vector<double> a(n, 1.0);
  for (auto _ : state) {
    double s[8] = {};
    for (std::size_t i = 0; i + 8 <= n; i += 8)
      for (std::size_t l = 0; l < 8; ++l) s[l] += a[i + l];
    double t = 0.0;
    for (double x : s) t += x;
    benchmark::DoNotOptimize(t);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(n * sizeof(double)));
}
BENCHMARK(BM_StreamRead)->Arg(13)->Arg(27)->Arg(200)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && argv[1][0] != '-') {
    g_packing = argv[1];
    --argc;
    ++argv;
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
