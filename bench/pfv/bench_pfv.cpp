// Google Benchmark of the PFV phases on a packing file (default: the YADE-made 5000-sphere
// paper packing). Usage: bench_pfv [packing.csv] [google-benchmark flags].
#include <benchmark/benchmark.h>

#include <string>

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
