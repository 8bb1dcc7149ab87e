// Smoke and physics checks of real coupled runs (dem + pfv) on the small committed packing
// studies/inject/smoke_packing.csv (576 spheres). Label "smoke".
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.hpp"
#include "coupling/adapters.hpp"
#include "coupling/config.hpp"
#include "coupling/inject_run.hpp"
#include "io/packing_file.hpp"

using namespace fluidize;
using namespace fluidize::coupling;

namespace {

std::filesystem::path study(const char* f) { return std::filesystem::path(FLUIDIZE_SOURCE_DIR) / "studies/inject" / f; }
std::filesystem::path experiment(const char* f) {
  return std::filesystem::path(FLUIDIZE_SOURCE_DIR) / "studies/experiment" / f;
}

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
  EXPECT_EQ(header.rfind("q_star,Q_m3_per_s,p_star,p_star_std,p_inlet_Pa,qk_star,height_m,porosity_volume,steady,sim_time_s,wall_time_s", 0), 0u)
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

TEST(InjectSmoke, WalledBoxWithDiscOrificeRuns) {
  // the experiment's walled box (walls from the packing header) and its 14 mm disc orifice
  const auto c = load_inject_config(experiment("smoke.toml"));
  InjectOptions o;
  o.out = out_dir("walled");
  o.quiet = true;
  const auto res = run_inject(c, o);
  EXPECT_EQ(res.json["walls"], "xz") << "the walled packing gives a walled run";
  const auto& L = res.summary.levels;
  ASSERT_EQ(L.size(), 3u) << "three levels";
  for (const auto& r : L) {
    EXPECT_TRUE(std::isfinite(r.p_inlet_pa)) << "finite inlet pressure at Q = " << r.Q;
    EXPECT_GT(r.p_inlet_pa, 0.0) << "positive inlet pressure at Q = " << r.Q;
  }
  EXPECT_GT(L[1].p_inlet_pa, L[0].p_inlet_pa) << "more flux, more inlet pressure";
  EXPECT_LT(res.summary.max_mass_residual, 1e-6) << "mass balance of every solve, walls included";
}

TEST(InjectSmoke, BoxKeysMustMatchTheLayer) {
  auto c = load_inject_config(experiment("smoke.toml"));
  c.granular.boundaries.periodic_x = true;  // the smoke layer was deposited between walls in x and z
  InjectOptions o;
  o.out = out_dir("walled_mismatch");
  o.quiet = true;
  std::string msg;
  try {
    (void)run_inject(c, o);
  } catch (const InputError& e) {
    msg = e.what();
  }
  EXPECT_EQ(msg, c.box_origin_x + ": box.periodic_x = true: must be false: the layer " +
                     experiment("smoke_packing.csv").string() +
                     " is made between walls along x (a packing header names its walled axes: "
                     "walls=x, z or xz)")
      << "a periodic run on a walled layer is refused, naming the scenario, key, value and rule";
  EXPECT_FALSE(std::filesystem::exists(o.out)) << "nothing written before the check";
}

TEST(InjectSmoke, DemAndPoreWallsHoldTheLayerAndFeelTheFlow) {
  // the adapters on the walled layer: the DEM walls keep every centre inside (the pore model
  // refuses a centre beyond a wall), and the pore model's lateral walls feel the flow
  const Packing p = io::read_packing(experiment("smoke_packing.csv"));
  ASSERT_FALSE(p.periodic_x || p.periodic_z) << "walled smoke layer";
  dem::SystemConfig sc;
  sc.fluid_density = 850.0;
  sc.contact.friction_deg = 5.0;
  sc.boundaries.periodic_x = sc.boundaries.periodic_z = false;
  DemGranular g(p, sc);
  EXPECT_FALSE(g.periodic_x() || g.periodic_z()) << "the granular model reports its walls";
  pfv::Injection inlet{pfv::Aperture::disc, 0.5 * p.period_x, 0.5 * p.period_z, 0.014, 0.0};
  pfv::FlowParams fp;
  fp.threads = 1;  // as run.threads = 1 in the scenarios
  PfvFlow f(fp, inlet, {p.period_x, p.period_z, 0.0, false, false});
  f.remesh(g.positions(), g.radii());
  f.set_injection(2e-3);  // above the smoke layer's fluidization: the grains over the orifice move
  std::vector<Vec3> force, torque;
  for (int k = 0; k < 400; ++k) {
    if (k % 100 == 0) f.remesh(g.positions(), g.radii());
    (void)f.solve(g.positions(), g.velocities());
    f.forces(force, torque);
    g.set_external(force, torque);
    g.step();
  }
  f.remesh(g.positions(), g.radii());
  (void)f.solve(g.positions(), g.velocities());
  f.forces(force, torque);
  for (const Vec3& x : g.positions()) {
    ASSERT_GT(x.x, 0.0) << "centre inside the wall x = 0";
    ASSERT_LT(x.x, p.period_x) << "centre inside the wall x = L";
    ASSERT_GT(x.z, 0.0) << "centre inside the wall z = 0";
    ASSERT_LT(x.z, p.period_z) << "centre inside the wall z = S";
  }
  const auto& s = f.solver();
  EXPECT_LT(s.wall_force(pfv::Wall::x0).x, 0.0) << "pressure pushes the wall x = 0 outwards";
  EXPECT_GT(s.wall_force(pfv::Wall::x1).x, 0.0) << "pressure pushes the wall x = L outwards";
  EXPECT_LT(s.wall_force(pfv::Wall::z0).z, 0.0) << "pressure pushes the wall z = 0 outwards";
  EXPECT_GT(s.wall_force(pfv::Wall::z1).z, 0.0) << "pressure pushes the wall z = S outwards";
  EXPECT_LT(f.mass_residual(), 1e-9) << "mass balance of the last solve";
}

// remesh.min_displacement: the count trigger waits until some grain has moved that far. On levels
// where the bed is at rest (low flux) the mesh is then kept; where it expands (q* = 1.4e-3 on
// this layer) it is still rebuilt. Level p* within 0.5 % of remeshing at every interval (the
// tolerance the paper scenarios rely on: studies/inject/paper.toml sets 0.02 D).
TEST(InjectSmoke, RemeshFloorKeepsLevelPressures) {
  auto every = low_flux_config(4), floor = low_flux_config(4);
  every.schedule.levels = floor.schedule.levels = {1e-4, 2e-4, 1.4e-3};
  every.remesh.interval = floor.remesh.interval = 100;
  every.remesh.max_displacement = floor.remesh.max_displacement = 1.0;
  every.remesh.min_displacement = 0.0;
  floor.remesh.min_displacement = 0.02;
  InjectOptions oe, of;
  oe.out = out_dir("remesh_every");
  of.out = out_dir("remesh_floor");
  oe.quiet = of.quiet = true;
  const auto a = run_inject(every, oe);
  const auto b = run_inject(floor, of);
  ASSERT_EQ(a.summary.levels.size(), b.summary.levels.size());
  for (std::size_t i = 0; i < a.summary.levels.size(); ++i)
    EXPECT_NEAR(b.summary.levels[i].p_star, a.summary.levels[i].p_star, 0.005 * a.summary.levels[i].p_star)
        << "interval remesh only past 0.02 D: level p* within 0.5 % of remeshing every 100 steps (level " << i << ")";
  EXPECT_EQ(a.summary.timings.remeshes_deferred, 0) << "no floor, no deferred remesh";
  EXPECT_GT(b.summary.timings.remeshes_deferred, 0) << "a bed at rest keeps its mesh";
  EXPECT_LT(b.summary.timings.remeshes, a.summary.timings.remeshes) << "fewer remeshes with the floor";
}

// Solving the fluid every 8 DEM steps (issue 14: half the solves of the paper scenarios' 4): on a
// static and an expanding level (as in the test above) the level p* stays within 2 % of solving
// every step, the tolerance the 4-step setting has, and within 0.5 % of the 4-step setting (on the
// paper layer's increasing branch to q* = 7.98e-4 the two differ by at most 0.08 %,
// docs/benchmarks.md).
TEST(InjectSmoke, SolvingEveryEighthStepKeepsLevelPressures) {
  auto c1 = low_flux_config(1), c4 = low_flux_config(4), c8 = low_flux_config(8);
  c1.schedule.levels = c4.schedule.levels = c8.schedule.levels = {1e-4, 1.4e-3};
  InjectOptions o1, o4, o8;
  o1.out = out_dir("fi1_8");
  o4.out = out_dir("fi4_8");
  o8.out = out_dir("fi8");
  o1.quiet = o4.quiet = o8.quiet = true;
  const auto a = run_inject(c1, o1);
  const auto b = run_inject(c4, o4);
  const auto e = run_inject(c8, o8);
  ASSERT_EQ(a.summary.levels.size(), e.summary.levels.size());
  ASSERT_EQ(b.summary.levels.size(), e.summary.levels.size());
  for (std::size_t i = 0; i < e.summary.levels.size(); ++i) {
    const double p1 = a.summary.levels[i].p_star, p4 = b.summary.levels[i].p_star, p8 = e.summary.levels[i].p_star;
    EXPECT_NEAR(p8, p1, 0.02 * p1) << "fluid solved every 8 steps: level p* within 2 % of every-step solving (level " << i << ")";
    EXPECT_NEAR(p8, p4, 0.005 * p4) << "fluid solved every 8 steps: level p* within 0.5 % of every 4 steps (level " << i << ")";
  }
  EXPECT_LT(e.summary.timings.solves, b.summary.timings.solves * 6 / 10) << "about half the solves of every 4 steps";
}

// Building each next mesh in the background (remesh.background_lag, issue 14): the run goes on
// with the current mesh for `lag` steps after a remesh is due. On the smoke cycle (remesh every
// 200 steps or 0.1 D) the level p* of lags 50, 100 and 150 differed from the in-line remesh by at
// most 1.6e-4 (at p* = 1.007, q* = 1.2e-3); the tolerance is 2e-3 in p* (0.2 % of sigma'0, the
// size of one level's p* standard deviation here). Lag 0 is the in-line remesh bit for bit.
TEST(InjectSmoke, BackgroundRemeshKeepsLevelPressures) {
  auto inline_c = load_inject_config(study("smoke.toml"));
  inline_c.output.vtk_levels = 0;
  inline_c.measure.fields = inline_c.measure.snapshots = false;  // the level p* is what is compared
  auto lagged = inline_c;
  lagged.remesh.background_lag = 150;
  InjectOptions oi, ol;
  oi.out = out_dir("remesh_inline");
  ol.out = out_dir("remesh_lag150");
  oi.quiet = ol.quiet = true;
  const auto a = run_inject(inline_c, oi);
  const auto b = run_inject(lagged, ol);
  ASSERT_EQ(a.summary.levels.size(), b.summary.levels.size());
  for (std::size_t i = 0; i < a.summary.levels.size(); ++i)
    EXPECT_NEAR(b.summary.levels[i].p_star, a.summary.levels[i].p_star, 2e-3)
        << "background remesh, lag 150 steps: level p* within 2e-3 of the in-line remesh (level " << i << ")";
  EXPECT_GT(b.summary.timings.remeshes, 10) << "the lagged run remeshes";
  EXPECT_NE(b.summary.levels[3].p_star, a.summary.levels[3].p_star) << "the lag changes the run (it is on)";
  EXPECT_LT(b.summary.max_mass_residual, 1e-6) << "mass balance of every solve, on the meshes built in the background";
}
