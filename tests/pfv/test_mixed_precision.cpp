// The mixed-precision pressure solve (fluid.factor_precision = "single"): a float copy of the
// CHOLMOD factor preconditions a conjugate gradient in double, warm-started from the last
// pressure, stopped at ||b - A p||_2 <= solve_tolerance ||b||_2 (and the global mass balance). Checked against the double
// factor's direct solve on the paper packing (studies/data/deposit_5000.csv, 30,552 pores) and on
// a lattice with conductances over six decades.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "core/team.hpp"
#include "io/packing_file.hpp"
#include "pfv/flow.hpp"
#include "pfv/geometry.hpp"
#include "pfv/solver.hpp"
#include "tests/pfv/packings.hpp"

namespace fluidize::pfv {
namespace {

const std::string kPacking = FLUIDIZE_SOURCE_DIR "/studies/data/deposit_5000.csv";

/// (A p)_i = sum over the throats of pore i of g (p_i - p_j), for every pore (the p = 0 pores'
/// entries are not equations: callers skip them).
std::vector<double> matvec(const PoreNetwork& net, const std::vector<double>& p) {
  return testing::throat_sum(net.throat_pores, net.throat_conductance, p);
}

double norm2(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s);
}

/// ||A p||_2 over the free pores: the norm of the right-hand side p solves
double rhs_norm(const PoreNetwork& net, const std::vector<double>& p) {
  const auto b = matvec(net, p);
  double s = 0.0;
  for (std::size_t i = 0; i < b.size(); ++i)
    if (net.pore_kind[i] != 2) s += b[i] * b[i];
  return std::sqrt(s);
}

/// ||a - b||_2 / ||b||_2
double rel_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0, n = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    d += (a[i] - b[i]) * (a[i] - b[i]);
    n += b[i] * b[i];
  }
  return std::sqrt(d / n);
}

/// Relative residual ||A p - b|| / ||b|| over the free pores, with b = A p_ref (p_ref the double
/// factor's direct solution, whose own relative residual is round-off, ~1e-15).
double rel_residual(const PoreNetwork& net, const std::vector<double>& p, const std::vector<double>& p_ref) {
  const auto ap = matvec(net, p), b = matvec(net, p_ref);
  double r = 0.0, n = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (net.pore_kind[i] == 2) continue;
    r += (ap[i] - b[i]) * (ap[i] - b[i]);
    n += b[i] * b[i];
  }
  return std::sqrt(r / n);
}

struct Case {
  Packing packing;
  std::vector<Vec3> v;  // sphere velocities [m/s]
  explicit Case(std::uint64_t seed) : packing(io::read_packing(kPacking)), v(packing.size()) {
    Rng rng(seed);
    // grains creeping at up to 1e-4 m/s: volume rates of the order of the injected flux's share
    for (auto& x : v) x = Vec3{rng.uniform(-1e-4, 1e-4), rng.uniform(-1e-4, 1e-4), rng.uniform(-1e-4, 1e-4)};
  }
  void setup(FlowSolver& f) const {
    f.remesh(packing.centers, packing.radii, {packing.period_x, packing.period_z, 0.0});
    f.set_injection({Aperture::band, 0.5 * packing.period_x, 0.0, 0.1 * packing.period_x, 1e-4});
  }
  /// the velocities of the next solve: each changed by `change` of its range
  void perturb(double change, Rng& rng) {
    for (auto& x : v)
      x += Vec3{rng.uniform(-1e-4, 1e-4), rng.uniform(-1e-4, 1e-4), rng.uniform(-1e-4, 1e-4)} * change;
  }
};

FlowParams params(FactorPrecision precision, int threads, double tolerance = FlowParams{}.solve_tolerance) {
  FlowParams fp;
  fp.factor_precision = precision;
  fp.solve_tolerance = tolerance;
  fp.threads = threads;
  return fp;
}

TEST(MixedPrecision, ColdAndWarmSolvesMatchTheDoubleFactor) {
  if (!std::filesystem::exists(kPacking)) GTEST_SKIP() << "packing not found: " << kPacking;
  Case c(3);
  for (const double tol : {1e-10, FlowParams{}.solve_tolerance}) {
    FlowSolver ref(params(FactorPrecision::double_, 1)), mixed(params(FactorPrecision::single, 1, tol));
    c.setup(ref);
    c.setup(mixed);
    EXPECT_EQ(mixed.timings().factor_nnz, ref.timings().factor_nnz) << "the same factor, stored in float";
    Rng rng(11);
    // the error of an iterate is bounded by its residual times the condition number, but the
    // residual left is in the pores whose pressure it hardly moves: measured on this packing, a
    // relative difference <= 3.3e-10 at tol = 1e-5 (solve 4: one iteration, residual 8.6e-7) and
    // <= 3.3e-13 at 1e-10
    const double bound = 1e-8;
    // solve 0 from x0 = 0 (after a remesh), 1-3 after 1 % changes of the velocities, 4 after a
    // change as large as the velocities (the right-hand side moves by a large fraction of its
    // norm: one iteration then leaves the largest residual of the sequence, 8.6e-7 at 1e-5)
    for (int solve = 0; solve < 5; ++solve) {
      if (solve > 0) c.perturb(solve < 4 ? 1e-2 : 1.0, rng);
      for (FlowSolver* f : {&ref, &mixed}) {
        f->set_velocities(c.v);
        f->solve();
      }
      const auto& pr = ref.pressures();
      const auto& pm = mixed.pressures();
      const double diff = rel_diff(pm, pr);
      const double res = rel_residual(mixed.network(), pm, pr);
      const int it = mixed.timings().solve_iterations;
      RecordProperty(fmt::format("tol_{:g}_solve_{}", tol, solve),
                     fmt::format("iterations {} residual {:.2e} difference {:.2e}", it, res, diff));
      EXPECT_LE(diff, bound) << "||p_single - p_double||_2 / ||p_double||_2 <= 1e-8, tol = " << tol << ", solve "
                             << solve << " (0: cold start), " << it << " iterations";
      // the stopping rule holds for the true residual (the CG's recursive one, to round-off)
      EXPECT_LE(res, tol * (1.0 + 1e-3)) << "||b - A p|| / ||b|| <= tol = " << tol << ", solve " << solve;
      EXPECT_GE(it, 1) << "a changed right-hand side takes at least one iteration";
      // the global mass balance: sum of the residual = injected - outflow - sum dV/dt
      const MassBalance mb = mixed.global_balance();
      const double imbalance = std::abs(mb.injected - mb.outflow_top - mb.volume_rate);
      const double scale = std::max({std::abs(mb.injected), std::abs(mb.volume_rate), 1e-4 * rhs_norm(mixed.network(), pr)});
      EXPECT_LE(imbalance, std::min(tol, 1e-6) * scale * (1.0 + 1e-3))
          << "|injected - outflow - sum dV/dt| <= min(tol, 1e-6) max(|injected|, |sum dV/dt|, 1e-4 ||b||), solve "
          << solve;
      if (solve > 0 && solve < 4) {
        // what makes it pay: from the last pressure, velocities changed by 1 % take one or two
        // passes of the float factor (measured: 1 at the default tolerance, 2 at 1e-10)
        EXPECT_LE(it, tol >= 1e-7 ? 1 : 2) << "warm start after a 1 % change of the velocities, tol " << tol;
      }
    }
  }
}

/// Three solves of the same case on a one-thread and a two-thread solver, the velocities perturbed
/// by `change` between solves with the same random sequence; check(one, two, solve) after each.
template <typename Check>
void on_one_and_two_threads(FactorPrecision precision, std::uint64_t case_seed, std::uint64_t rng_seed, double change,
                            Check&& check) {
  Case a(case_seed), b(case_seed);
  FlowSolver one(params(precision, 1)), two(params(precision, 2));
  a.setup(one);
  b.setup(two);
  Rng ra(rng_seed), rb(rng_seed);
  for (int solve = 0; solve < 3; ++solve) {
    if (solve > 0) {
      a.perturb(change, ra);
      b.perturb(change, rb);
    }
    one.set_velocities(a.v);
    two.set_velocities(b.v);
    one.solve();
    two.solve();
    check(one, two, solve);
  }
}

TEST(MixedPrecision, OneAndTwoThreadsGiveTheSamePressuresBitForBit) {
  if (!std::filesystem::exists(kPacking)) GTEST_SKIP() << "packing not found: " << kPacking;
  on_one_and_two_threads(FactorPrecision::single, 5, 2, 0.05, [](const FlowSolver& one, const FlowSolver& two, int solve) {
    EXPECT_TRUE(one.pressures() == two.pressures()) << "solve " << solve << ": 1 and 2 threads, bit for bit";
    EXPECT_EQ(one.timings().solve_iterations, two.timings().solve_iterations);
  });
}

TEST(MixedPrecision, TheDoubleFactorGivesTheSamePressuresOnOneAndTwoThreads) {
  // The direct solve with the double factor runs the same two-way schedule as the preconditioner
  // (solver.cpp, schedule(): on this packing the largest subtree under the root opened, its chain
  // shared by the two threads, and the dense root of 737 columns in column blocks on both): the
  // pressures must not depend on the thread count, and solve A p = b to round-off.
  if (!std::filesystem::exists(kPacking)) GTEST_SKIP() << "packing not found: " << kPacking;
  on_one_and_two_threads(FactorPrecision::double_, 9, 4, 0.5, [](const FlowSolver& one, const FlowSolver& two, int solve) {
    EXPECT_TRUE(one.pressures() == two.pressures()) << "solve " << solve << ": 1 and 2 threads, bit for bit";
    const MassBalance mb = two.mass_balance();
    EXPECT_LE(mb.max_residual, 1e-9 * std::abs(mb.injected))
        << "continuity sum_j g_ij (p_i - p_j) = Q_i - dV_i/dt in every pore, to round-off of the injected flux, solve "
        << solve;
  });
}

TEST(MixedPrecision, ASharedTeamRunsTheRatesTheSolveAndTheForcesWithTheSameResults) {
  // The coupled run hands the DEM's team (run.threads threads; here three) to the fluid
  // (FlowSolver::share_team): the volume rates, the substitution and the forces then run on two
  // of its threads, one job each, and give what one thread gives, bit for bit; so do they when
  // the team runs them alone (a busy machine, core/team.hpp).
  if (!std::filesystem::exists(kPacking)) GTEST_SKIP() << "packing not found: " << kPacking;
  Case a(7), b(7);
  FlowSolver one(params(FactorPrecision::single, 1)), two(params(FactorPrecision::single, 2));
  auto team = std::make_shared<ThreadTeam>(3);
  team->allow_alone(false);  // alone only where the test says
  two.share_team(team);
  a.setup(one);
  b.setup(two);
  Rng ra(3), rb(3);
  for (int solve = 0; solve < 3; ++solve) {
    if (solve > 0) {
      a.perturb(1e-2, ra);
      b.perturb(1e-2, rb);
    }
    if (solve == 1) team->run_alone_for(3);  // as on a busy machine: this solve's three jobs alone
    const long before = team->jobs();
    for (FlowSolver* f : {&one, &two}) {
      f->set_velocities(f == &one ? a.v : b.v);
      f->solve();
      f->compute_forces();
    }
    EXPECT_EQ(team->jobs() - before, 3) << "rates, solve and forces: one job each on the shared team, solve " << solve;
    EXPECT_EQ(team->jobs_alone(), solve >= 1 ? 3 : 0) << "solve " << solve;
    EXPECT_TRUE(one.pressures() == two.pressures()) << "solve " << solve << ": 1 thread and the shared team, bit for bit";
    auto same = [](const std::vector<Vec3>& x, const std::vector<Vec3>& y) {
      if (x.size() != y.size()) return false;
      for (std::size_t i = 0; i < x.size(); ++i)
        if (x[i].x != y[i].x || x[i].y != y[i].y || x[i].z != y[i].z) return false;
      return true;
    };
    EXPECT_TRUE(same(one.forces(), two.forces()) && same(one.torques(), two.torques()))
        << "solve " << solve << ": forces and torques, bit for bit";
  }
}

TEST(MixedPrecision, ZeroRightHandSideGivesZeroAtOnce) {
  if (!std::filesystem::exists(kPacking)) GTEST_SKIP() << "packing not found: " << kPacking;
  Case c(7);
  FlowSolver f(params(FactorPrecision::single, 1));
  f.remesh(c.packing.centers, c.packing.radii, {c.packing.period_x, c.packing.period_z, 0.0});
  // no injection, no motion: b = 0 from x0 = 0
  f.solve();
  EXPECT_EQ(f.timings().solve_iterations, 0);
  EXPECT_TRUE(std::all_of(f.pressures().begin(), f.pressures().end(), [](double p) { return p == 0.0; }))
      << "b = 0, x0 = 0: p = 0 exactly";
  // from a nonzero last pressure, b = 0 again: p = 0 exactly, not an iterate near it
  f.set_velocities(c.v);
  f.solve();
  EXPECT_GT(norm2(f.pressures()), 0.0);
  f.clear_volume_rates();
  f.solve();
  EXPECT_EQ(f.timings().solve_iterations, 0);
  EXPECT_TRUE(std::all_of(f.pressures().begin(), f.pressures().end(), [](double p) { return p == 0.0; }))
      << "b = 0 from a warm start: p = 0 exactly";
}

TEST(MixedPrecision, HighContrastLatticeConvergesToTheTolerance) {
  // the 24^3 lattice of test_pfv.cpp (conductances 10^U(-6, 0)): the float factor of a badly
  // conditioned matrix still preconditions well; the residual of A p = b against the matrix
  Rng rng(5);
  const detail::Geometry g = testing::high_contrast_lattice(24, rng);
  const double tol = 1e-10;
  detail::PressureSolver solver;
  solver.setup(g, params(FactorPrecision::single, 2, tol), nullptr);
  std::vector<double> source(g.pores(), 0.0), rate(g.pores()), p(g.pores(), 0.0);
  for (auto& r : rate) r = rng.uniform(-1.0, 1.0);
  for (int solve = 0; solve < 2; ++solve) {
    if (solve > 0)
      for (auto& r : rate) r += 1e-3 * rng.uniform(-1.0, 1.0);
    solver.solve(source, rate, p);
    const std::vector<double> out = testing::throat_outflow(g, p);
    double r2 = 0.0, b2 = 0.0;
    for (std::size_t c = 0; c < g.pores(); ++c) {
      if (g.kind[c] == detail::PoreKind::top) continue;
      const double bc = source[c] - rate[c];
      r2 += (out[c] - bc) * (out[c] - bc);
      b2 += bc * bc;
    }
    const double res = std::sqrt(r2 / b2);
    RecordProperty(fmt::format("solve_{}", solve), fmt::format("iterations {} residual {:.2e}", solver.last_iterations(), res));
    EXPECT_LE(res, tol * (1.0 + 1e-3)) << "||b - A p|| / ||b|| <= " << tol << ", solve " << solve;
    EXPECT_LE(solver.last_iterations(), 6) << "six decades of conductance, solve " << solve;
  }
}

TEST(MixedPrecision, KeptSourcesGiveTheSamePressuresAsGatheredOnes) {
  // SolveHints::same_source lets the solve keep the sources in the factor's order: the same
  // values, so the same pressures bit for bit; a new source with same_source = false is taken
  Rng rng(8);
  const detail::Geometry g = testing::high_contrast_lattice(16, rng);
  detail::PressureSolver kept, gathered;
  kept.setup(g, params(FactorPrecision::single, 2, 1e-8), nullptr);
  gathered.setup(g, params(FactorPrecision::single, 1, 1e-8), nullptr);
  std::vector<double> source(g.pores(), 0.0), rate(g.pores()), pk(g.pores(), 0.0), pg(g.pores(), 0.0);
  for (auto& r : rate) r = rng.uniform(-1.0, 1.0);
  ThreadTeam team(2);
  for (int solve = 0; solve < 5; ++solve) {
    bool same_source = true;
    if (solve > 0)
      for (auto& r : rate) r += 1e-2 * rng.uniform(-1.0, 1.0);
    if (solve == 2 || solve == 4) {  // an injection into the first pores
      for (std::size_t c = 0; c < 10; ++c) source[c] += 0.5;
      same_source = false;
    }
    kept.solve(source, rate, pk, {solve > 0 && same_source, false}, &team);
    gathered.solve(source, rate, pg);
    EXPECT_TRUE(pk == pg) << "solve " << solve << ": kept sources (2 threads) against gathered (1 thread), bit for bit";
    EXPECT_EQ(kept.last_iterations(), gathered.last_iterations()) << "solve " << solve;
  }
  EXPECT_GE(team.jobs(), 5) << "the two-thread solves ran on the team";
}

TEST(MixedPrecision, CarriedProductStaysWithinItsDriftBoundAndTheRuleHolds) {
  // From its own last solution the solve carries A x (ax += alpha A d at each update) instead of
  // a new product, with a bound of its drift from the exact A x. Over a run of warm solves on the
  // paper packing: the carried product is within that bound of A p (computed here, to the
  // rounding of this product, gamma_m |A| |p|), the stopping rule holds for the true residual,
  // and the product is carried (its drift grows from solve to solve) most of the time.
  if (!std::filesystem::exists(kPacking)) GTEST_SKIP() << "packing not found: " << kPacking;
  Case c(12);
  const double tol = FlowParams{}.solve_tolerance;
  FlowSolver f(params(FactorPrecision::single, 2, tol)), ref(params(FactorPrecision::double_, 1));
  c.setup(f);
  c.setup(ref);
  Rng rng(4);
  double last_drift = 0.0;
  int grew = 0;
  constexpr int kSolves = 30;
  for (int solve = 0; solve < kSolves; ++solve) {
    c.perturb(0.05, rng);
    for (FlowSolver* g : {&f, &ref}) {
      g->set_velocities(c.v);
      g->solve();
    }
    const FlowSolver::Solution s = f.solution();
    const PoreNetwork net = f.network();
    ASSERT_EQ(s.product.size(), s.pressure.size()) << "solve " << solve << ": a product is carried";
    const auto ap = matvec(net, s.pressure);
    // the rounding of this test's own product: entry i sums the throat fluxes g (p_i - p_j),
    // each rounded, so it is within 32 u sum_t |g (p_i - p_j)| of the exact one (u = 2^-53;
    // 32 covers the pores' throat counts)
    std::vector<double> abs_flux(ap.size(), 0.0);
    for (std::size_t t = 0; t < net.throat_pores.size(); ++t) {
      const auto i = static_cast<std::size_t>(net.throat_pores[t][0]);
      const auto j = static_cast<std::size_t>(net.throat_pores[t][1]);
      const double q = std::abs(net.throat_conductance[t] * (s.pressure[i] - s.pressure[j]));
      abs_flux[i] += q;
      abs_flux[j] += q;
    }
    double dev = 0.0, own = 0.0;
    for (std::size_t i = 0; i < ap.size(); ++i) {
      if (net.pore_kind[i] == 2) continue;
      dev += (s.product[i] - ap[i]) * (s.product[i] - ap[i]);
      own += abs_flux[i] * abs_flux[i];
    }
    const double own_rounding = 32.0 * std::ldexp(1.0, -53) * std::sqrt(own);
    RecordProperty(fmt::format("solve_{}", solve), fmt::format("deviation {:.2e} drift bound {:.2e} own rounding {:.2e}",
                                                               std::sqrt(dev), s.product_drift, own_rounding));
    EXPECT_LE(std::sqrt(dev), s.product_drift + own_rounding)
        << "||carried A p - A p||_2 <= drift bound + 32 u ||sum_t |g (p_i - p_j)| ||_2 (this test's rounding), solve "
        << solve;
    // the stopping rule for the true residual, b = A p_ref of the double direct solve
    const double res = rel_residual(net, s.pressure, ref.pressures());
    EXPECT_LE(res, tol * (1.0 + 1e-3)) << "||b - A p|| / ||b|| <= tol = " << tol << ", solve " << solve;
    const MassBalance mb = f.global_balance();
    const double imbalance = std::abs(mb.injected - mb.outflow_top - mb.volume_rate);
    const double scale = std::max({std::abs(mb.injected), std::abs(mb.volume_rate), 1e-4 * rhs_norm(net, ref.pressures())});
    EXPECT_LE(imbalance, std::min(tol, 1e-6) * scale * (1.0 + 1e-3))
        << "|injected - outflow - sum dV/dt| <= min(tol, 1e-6) max(|injected|, |sum dV/dt|, 1e-4 ||b||), solve " << solve;
    if (s.product_drift > last_drift) ++grew;
    last_drift = s.product_drift;
  }
  EXPECT_GE(grew, kSolves / 2) << "the product is carried (its drift bound grows) in most solves";
}

TEST(MixedPrecision, RestoredPressuresAndNewInjectionsAreTheStartOfTheNextSolve) {
  // FlowSolver tells the solve what changed: after restore_solution the restored pressures are
  // the start (not the solver's copy of its last solution), with the restored carried product
  // when the solution has one, after set_injection the new sources. A solver that has solved and
  // one just meshed, both given the same restored state and injection, must then solve to the
  // same pressures bit for bit: with the product (a checkpoint) and without it (pressures set
  // from outside).
  if (!std::filesystem::exists(kPacking)) GTEST_SKIP() << "packing not found: " << kPacking;
  Case c(9);
  FlowSolver used(params(FactorPrecision::single, 2)), fresh(params(FactorPrecision::single, 2)),
      resumed(params(FactorPrecision::single, 1));
  c.setup(used);
  c.setup(fresh);
  c.setup(resumed);
  Rng rng(3);
  for (int solve = 0; solve < 3; ++solve) {
    c.perturb(0.05, rng);
    used.set_velocities(c.v);
    used.solve();
  }
  // a checkpoint: the solution with its carried product, put back in a solver just meshed
  FlowSolver::Solution saved = used.solution();
  ASSERT_FALSE(saved.product.empty()) << "the solve carries a product";
  resumed.restore_solution(saved);
  const FlowSolver::Solution again = resumed.solution();
  EXPECT_TRUE(again.product == saved.product && again.product_drift == saved.product_drift)
      << "a checkpoint taken before the next solve holds the restored product again";
  c.perturb(0.05, rng);
  for (FlowSolver* f : {&used, &resumed}) {
    f->set_velocities(c.v);
    f->solve();
  }
  EXPECT_TRUE(used.pressures() == resumed.pressures()) << "resumed from the solution and its product (1 and 2 threads), bit for bit";
  // pressures set from outside: no product (it belonged to the pressures before)
  FlowSolver::Solution s = used.solution();
  for (double& p : s.pressure) p *= 0.5;
  s.product.clear();
  used.restore_solution(s);
  fresh.restore_solution(s);
  c.perturb(0.05, rng);
  for (FlowSolver* f : {&used, &fresh}) {
    f->set_velocities(c.v);
    f->solve();
  }
  EXPECT_TRUE(used.pressures() == fresh.pressures()) << "after restore_solution, bit for bit";
  const Injection more{Aperture::band, 0.5 * c.packing.period_x, 0.0, 0.1 * c.packing.period_x, 2e-4};
  for (FlowSolver* f : {&used, &fresh}) {
    f->set_injection(more);
    f->solve();
  }
  EXPECT_TRUE(used.pressures() == fresh.pressures()) << "after set_injection (flux 1e-4 -> 2e-4), bit for bit";
  EXPECT_GT(used.inlet_pressure(), 0.0);
}

TEST(MixedPrecision, BadParametersAreInputErrors) {
  FlowParams fp;
  fp.factor_precision = FactorPrecision::single;
  fp.solve_tolerance = 0.0;
  EXPECT_THROW(FlowSolver{fp}, InputError) << "solve_tolerance must be in [1e-14, 1e-4]";
  fp.solve_tolerance = 1e-3;
  EXPECT_THROW(FlowSolver{fp}, InputError) << "solve_tolerance must be in [1e-14, 1e-4]";
  fp.solve_tolerance = 1e-8;
  EXPECT_NO_THROW(FlowSolver{fp});
}

}  // namespace
}  // namespace fluidize::pfv
