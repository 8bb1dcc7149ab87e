// Smoke and physics checks of real coupled runs (dem + pfv) on the small committed packing
// studies/inject/smoke_packing.csv (576 spheres). Label "smoke".
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "coupling/config.hpp"
#include "coupling/inject_run.hpp"

using namespace fluidize;
using namespace fluidize::coupling;

namespace {

std::filesystem::path study(const char* f) { return std::filesystem::path(FLUIDIZE_SOURCE_DIR) / "studies/inject" / f; }

std::filesystem::path out_dir(const char* name) {
  auto d = std::filesystem::path(FLUIDIZE_BINARY_DIR) / "tests/coupling/out" / name;
  std::filesystem::remove_all(d);
  return d;
}

InjectConfig low_flux_config(double fluid_interval) {
  auto c = load_inject_config(study("smoke.toml"));
  // Low fluxes, far below fluidization (the analytic cavity onset is q*_k ~ 1, q* ~ 1e-3):
  // the bed barely moves and the PFV answer is the Darcy answer of the frozen layer.
  c.schedule.levels = {5e-5, 1e-4, 2e-4};
  c.schedule.hold.mode = HoldSpec::Mode::Duration;
  c.schedule.hold.duration = 0.03;
  c.schedule.hold.window = 0.01;
  c.remesh.fluid_interval = static_cast<long>(fluid_interval);
  c.output.vtk_levels = 0;
  return c;
}

}  // namespace

TEST(InjectSmoke, StudySmokeRunWritesCompleteOutputs) {
  const auto c = load_inject_config(study("smoke.toml"));
  InjectOptions o;
  o.out = out_dir("smoke");
  o.quiet = true;
  const auto res = run_inject(c, o);
  const auto& levels = res.summary.levels;
  ASSERT_EQ(levels.size(), c.level_values().size()) << "one record per level";
  for (const char* f : {"levels.csv", "series.csv", "summary.json", "particles.pvd", "network.pvd",
                        "particles_0000.vtp", "network_0000.vtp"})
    EXPECT_TRUE(std::filesystem::exists(o.out / f)) << "output " << f;
  std::ifstream in(o.out / "levels.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("q_star,Q,p_star,p_star_std,p_inlet_pa,qk_star,height,porosity,steady,sim_time_s,wall_time_s", 0), 0u)
      << "levels.csv column order of the issue";
  for (const auto& r : levels) {
    EXPECT_TRUE(std::isfinite(r.p_star) && std::isfinite(r.qk_star) && std::isfinite(r.porosity)) << "no NaN";
    EXPECT_GT(r.porosity, 0.2) << "porosity of a granular layer";
    EXPECT_LT(r.porosity, 0.7) << "porosity of a granular layer";
  }
  EXPECT_GT(levels[3].p_star, levels[1].p_star) << "more flux, more inlet pressure";
  EXPECT_LT(std::abs(levels.back().p_star), 0.05) << "zero flux: excess pressure relaxes to ~0";
  EXPECT_LT(res.summary.max_mass_residual, 1e-6)
      << "mass balance of every solve: injected = outflow + sum dV/dt";
}

TEST(InjectSmoke, LowFluxIsLinearAndOnTheAnalyticLine) {
  InjectOptions o;
  o.out = out_dir("lowflux");
  o.quiet = true;
  const auto res = run_inject(low_flux_config(1), o);
  const auto& L = res.summary.levels;
  ASSERT_EQ(L.size(), 3u);
  // Linearity: p*/q* the same at the three levels within 3 %.
  const double s0 = L[0].p_star / L[0].q_star;
  for (const auto& r : L)
    EXPECT_NEAR(r.p_star / r.q_star, s0, 0.03 * s0) << "p* proportional to q* at low flux (Darcy)";
  // Analytic line p* = f(a*, H/l) q*_k (band inlet, flux-weighted mean), with q*_k from the
  // packing's own PFV permeability (qk_pfv_star). The small packing has about two pores across
  // the inlet, where the pore-scale and the Darcy pressures differ most (the paper reports up
  // to 30 % locally): tolerance 15 % on the inlet pressure.
  for (const auto& r : L)
    EXPECT_NEAR(r.p_star / r.qk_pfv_star, res.analytic_slope, 0.15 * res.analytic_slope)
        << "p*/q*_k(PFV K) vs analytic band inlet slope f(a*=" << res.aperture_star
        << ", H/l=" << res.aspect << ")";
}

TEST(InjectSmoke, SolvingEveryFourthStepKeepsLevelPressures) {
  // The paper scenarios solve the pressure every 4 DEM steps. Compare with every-step solving on
  // a static level and on one where the bed expands (q* = 1.4e-3, p* ~ 0.9 for a* = 0.2).
  auto c1 = low_flux_config(1), c4 = low_flux_config(4);
  c1.schedule.levels = c4.schedule.levels = {1e-4, 1.4e-3};
  InjectOptions o1, o4;
  o1.out = out_dir("fi1");
  o4.out = out_dir("fi4");
  o1.quiet = o4.quiet = true;
  const auto a = run_inject(c1, o1);
  const auto b = run_inject(c4, o4);
  ASSERT_EQ(a.summary.levels.size(), b.summary.levels.size());
  for (std::size_t i = 0; i < a.summary.levels.size(); ++i)
    EXPECT_NEAR(b.summary.levels[i].p_star, a.summary.levels[i].p_star, 0.02 * a.summary.levels[i].p_star)
        << "fluid solved every 4 steps: level p* within 2 % of every-step solving (level " << i << ")";
  EXPECT_LT(b.summary.timings.solves, a.summary.timings.solves / 3) << "about a quarter of the solves";
}
