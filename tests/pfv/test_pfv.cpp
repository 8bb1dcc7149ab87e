// Tests of the pfv module: geometric kernels against closed forms, and invariants of the pore
// network and of the solve (volume partition, mass balance, momentum balance, periodicity).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <cmath>
#include <numeric>
#include <thread>

#include "core/constants.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"
#include "core/team.hpp"
#include "io/packing_file.hpp"
#include "pfv/flow.hpp"
#include "pfv/geometry.hpp"
#include "pfv/solver.hpp"
#include "pfv/tessellation.hpp"
#include "tests/pfv/packings.hpp"

namespace fluidize::pfv {
namespace {

constexpr double kD = 0.0166;

Packing small_packing(std::uint64_t seed = 7) {
  return testing::fcc_packing(5, 4, 3, kD, 1.06, 0.01, seed);  // 240 spheres
}

double sphere_volume(const Packing& p) {
  double v = 0;
  for (double r : p.radii) v += 4.0 / 3.0 * kPi * r * r * r;
  return v;
}

TEST(PfvKernels, SolidAngleOfOctant) {
  EXPECT_NEAR(detail::solid_angle({1, 0, 0}, {0, 1, 0}, {0, 0, 1}), 4 * kPi / 8, 1e-14)
      << "an octant subtends 4 pi / 8";
  // regular tetrahedron vertex: 3 acos(23/27) - pi
  const Vec3 a{1, 1, 1}, b{1, -1, -1}, c{-1, 1, -1}, d{-1, -1, 1};
  EXPECT_NEAR(detail::solid_angle(b - a, c - a, d - a), std::acos(23.0 / 27.0), 1e-12)
      << "solid angle at a vertex of a regular tetrahedron = acos(23/27)";
}

TEST(PfvKernels, PowerCenterEqualWeightsIsCircumcenter) {
  const std::array<Vec3, 4> p = {Vec3{0, 0, 0}, Vec3{2, 0, 0}, Vec3{0, 2, 0}, Vec3{0, 0, 2}};
  Vec3 c;
  ASSERT_TRUE(detail::power_center(p, {0.3, 0.3, 0.3, 0.3}, c)) << "non-degenerate tetrahedron";
  EXPECT_NEAR(c.x, 1.0, 1e-14) << "circumcentre of the corner tetrahedron is (1,1,1)";
  EXPECT_NEAR(c.y, 1.0, 1e-14) << "circumcentre y";
  EXPECT_NEAR(c.z, 1.0, 1e-14) << "circumcentre z";
  // larger weight on p0 pushes the centre away from it: power equal => |c-p0|^2 - w0 = |c-p1|^2 - w1
  ASSERT_TRUE(detail::power_center(p, {1.0, 0.1, 0.2, 0.3}, c)) << "non-degenerate";
  const double pw0 = norm2(c - p[0]) - 1.0, pw1 = norm2(c - p[1]) - 0.1;
  const double pw2 = norm2(c - p[2]) - 0.2, pw3 = norm2(c - p[3]) - 0.3;
  EXPECT_NEAR(pw0, pw1, 1e-12) << "equal power to p0 and p1";
  EXPECT_NEAR(pw0, pw2, 1e-12) << "equal power to p0 and p2";
  EXPECT_NEAR(pw0, pw3, 1e-12) << "equal power to p0 and p3";
  Vec3 q;
  ASSERT_TRUE(detail::power_center_on_plane({p[1], p[2] + Vec3{0, 0, 1}, p[3]}, {0.1, 0.2, 0.3}, 0.0, q))
      << "non-degenerate projection";
  EXPECT_NEAR(q.y, 0.0, 1e-15) << "centre lies on the plane";
  EXPECT_NEAR(norm2(q - p[1]) - 0.1, norm2(q - p[3]) - 0.3, 1e-12) << "equal power on the plane";
}

TEST(PfvKernels, ApertureAreaOfTriangle) {
  const std::array<Vec3, 3> tri = {Vec3{0, 0, 0}, Vec3{2, 0, 0}, Vec3{0, 0, 2}};
  Injection band{Aperture::band, 0.5, 0.0, 1.0, 1.0};  // 0 <= x < 1
  // area of the triangle x + z < 2 with x in [0, 1]: integral (2 - x) dx = 1.5
  EXPECT_NEAR(detail::aperture_area(tri, band, 10.0, 10.0), 1.5, 1e-12)
      << "triangle clipped by the band 0 < x < 1";
  band.x0 = 9.5;  // periodic image of the band at x in [-1, 0] and [9, 10]: no overlap
  EXPECT_NEAR(detail::aperture_area(tri, band, 10.0, 10.0), 0.0, 1e-12) << "band away";
  band.x0 = 10.5;  // image at [0, 1]
  EXPECT_NEAR(detail::aperture_area(tri, band, 10.0, 10.0), 1.5, 1e-12) << "periodic band image";
  Injection disc{Aperture::disc, 0.0, 0.0, 0.2, 1.0};  // quarter disc of radius 0.1 inside
  EXPECT_NEAR(detail::aperture_area(tri, disc, 10.0, 10.0), kPi * 0.01 / 4, 2e-4 * kPi * 0.01)
      << "quarter disc pi r^2 / 4";
}

TEST(PfvKernels, ThroatOfEqualSpheresTouching) {
  // three touching spheres of radius 1: facet area sqrt(3), cross sections pi/2 in total
  const double r = 1.0;
  std::array<Vec3, 3> pts = {Vec3{0, 0, 0}, Vec3{2, 0, 0}, Vec3{1, std::sqrt(3.0), 0}};
  std::array<double, 3> rad = {r, r, r};
  const Vec3 c1{1, 1 / std::sqrt(3.0), 1}, c2{1, 1 / std::sqrt(3.0), -1};
  const auto tg = detail::throat_geometry(pts, rad, c1, c2, {0, 0, 1});
  EXPECT_NEAR(tg.area, std::sqrt(3.0), 1e-12) << "equilateral triangle of side 2";
  EXPECT_NEAR(tg.fluid_area, std::sqrt(3.0) - kPi / 2, 1e-12) << "area - 3 * (pi/3)/2 r^2";
  EXPECT_GT(tg.area_vector.z, 0.0) << "oriented like the hint";
  EXPECT_GT(tg.hydraulic_radius, 0.0) << "positive hydraulic radius";
  EXPECT_LT(tg.hydraulic_radius, r) << "hydraulic radius smaller than the spheres";
}

TEST(PfvNetwork, TriangulationValidAndVolumesPartitionTheBox) {
  const Packing p = small_packing();
  FlowSolver flow(FlowParams{});
  flow.remesh(p.centers, p.radii, {p.period_x, p.period_z, 0.0});
  EXPECT_TRUE(flow.triangulation_valid()) << "CGAL Regular_triangulation_3::is_valid()";
  const double box = p.period_x * p.period_z * flow.top();
  EXPECT_NEAR(flow.total_volume(), box, 1e-9 * box) << "pores tile l * s * H";
  const double n_spheres = 1.0 - sphere_volume(p) / box;
  EXPECT_NEAR(flow.porosity(), n_spheres, 1e-9)
      << "fluid volume (pores minus sphere sectors) = box - sphere volume";
  EXPECT_GT(flow.throats(), 2 * flow.pores() - 2 * p.size()) << "each tetrahedron has 4 facets";
}

TEST(PfvSolve, MassBalanceWithMovingSpheres) {
  const Packing p = small_packing();
  FlowSolver flow(FlowParams{});
  flow.remesh(p.centers, p.radii, {p.period_x, p.period_z, 0.0});
  flow.set_injection({Aperture::band, 0.3 * p.period_x, 0.0, 0.2 * p.period_x, 2e-5});
  Rng rng(3);
  std::vector<Vec3> v(p.size());
  for (auto& x : v) x = Vec3{rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3)};
  flow.set_velocities(v);
  flow.solve();
  const MassBalance b = flow.mass_balance();
  EXPECT_NEAR(b.injected, 2e-5, 1e-18) << "injected flux = Q";
  EXPECT_NEAR(b.injected, b.outflow_top + b.volume_rate, 1e-10 * 2e-5)
      << "mass balance: sum Q = top outflow + sum dV/dt";
  EXPECT_LT(b.max_residual, 1e-10 * 2e-5) << "continuity residual of every pore";
  const MassBalance gb = flow.global_balance();
  EXPECT_NEAR(gb.outflow_top, b.outflow_top, 1e-12 * 2e-5) << "global balance: same top outflow";
  EXPECT_EQ(gb.injected, b.injected) << "global balance: sum Q_i over the free pores, same order";
  EXPECT_NEAR(gb.volume_rate, b.volume_rate, 1e-12 * b.injected)
      << "global balance: the same sum of dV/dt, kept by set_velocities (additions in two halves)";
  // a flux schedule on the same aperture rescales the sources
  flow.set_injection({Aperture::band, 0.3 * p.period_x, 0.0, 0.2 * p.period_x, 4e-5});
  flow.solve();
  EXPECT_NEAR(flow.mass_balance().injected, 4e-5, 1e-18) << "injected flux follows a new Q";
  // total pore volume is fixed by the box: sum of all rates (free and p = 0 pores) is zero
  flow.set_injection({Aperture::none, 0, 0, 0, 0});
  flow.solve();
  const MassBalance b0 = flow.mass_balance();
  EXPECT_NEAR(b0.outflow_top + b0.volume_rate, 0.0, 1e-9 * 2e-5)
      << "no injection: top outflow balances the volume change";
}

TEST(PfvSolve, PcgAgreesWithCholmod) {
  const Packing p = small_packing();
  FlowParams pc;
  pc.solver = LinearSolver::pcg;
  pc.pcg_tolerance = 1e-12;
  FlowSolver a(FlowParams{}), b(pc);
  for (FlowSolver* f : {&a, &b}) {
    f->remesh(p.centers, p.radii, {p.period_x, p.period_z, 0.0});
    f->set_injection({Aperture::band, 0.5 * p.period_x, 0.0, 0.2 * p.period_x, 1e-5});
    f->solve();
  }
  EXPECT_NEAR(b.inlet_pressure(), a.inlet_pressure(), 1e-8 * a.inlet_pressure())
      << "PCG and CHOLMOD solve the same system";
}

TEST(PfvForces, TwoThreadsGiveTheSameRatesPressuresAndForces) {
  const Packing p = small_packing();
  FlowParams one, two;
  one.threads = 1;
  two.threads = 2;
  FlowSolver a(one), b(two);
  Rng rng(8);
  std::vector<Vec3> v(p.size());
  for (auto& x : v) x = Vec3{rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3)};
  for (FlowSolver* f : {&a, &b}) {
    f->remesh(p.centers, p.radii, {p.period_x, p.period_z, 0.0});
    f->set_injection({Aperture::band, 0.5 * p.period_x, 0.0, 0.2 * p.period_x, 1e-5});
    f->set_velocities(v);
    f->solve();
    f->compute_forces();
  }
  EXPECT_TRUE(a.network().pore_pressure == b.network().pore_pressure) << "pressures bit for bit";
  auto same = [](const std::vector<Vec3>& x, const std::vector<Vec3>& y) {
    if (x.size() != y.size()) return false;
    for (std::size_t i = 0; i < x.size(); ++i)
      if (x[i].x != y[i].x || x[i].y != y[i].y || x[i].z != y[i].z) return false;
    return true;
  };
  EXPECT_TRUE(same(a.forces(), b.forces())) << "fluid forces bit for bit";
  EXPECT_TRUE(same(a.torques(), b.torques())) << "fluid torques bit for bit";
}

TEST(PfvForces, MomentumBalanceUnderUniformFlow) {
  const Packing p = small_packing();
  FlowSolver flow(FlowParams{});
  flow.remesh(p.centers, p.radii, {p.period_x, p.period_z, 0.0});
  const double area = p.period_x * p.period_z;
  flow.set_injection({Aperture::uniform, 0, 0, 0, 1e-3 * area});
  flow.solve();
  flow.compute_forces();
  Vec3 total{};
  for (const Vec3& f : flow.forces()) total += f;
  const Vec3 wall = flow.bottom_wall_force();
  // the pressure under the bed pushes the particles up and the wall down by the same amount
  EXPECT_NEAR(total.y, -wall.y, 1e-9 * std::abs(wall.y))
      << "sum of vertical fluid forces on spheres = integral of the bottom pressure";
  // horizontally the spheres and the wall's viscous share balance
  EXPECT_NEAR(total.x + wall.x, 0.0, 1e-9 * std::abs(wall.y)) << "no net horizontal force (x)";
  EXPECT_NEAR(total.z + wall.z, 0.0, 1e-9 * std::abs(wall.y)) << "no net horizontal force (z)";
  const double dp_area = flow.inlet_pressure() * area;
  EXPECT_NEAR(total.y, dp_area, 1e-9 * dp_area)
      << "vertical force = inlet pressure drop x section area";
}

// The packing translated by (tx, tz) = (0.37, 0.61) of the periods and relabelled in reverse
// (sphere i of p is sphere n - 1 - i of the copy), and the band injection moved with it.
constexpr double kShiftX = 0.37, kShiftZ = 0.61, kBandX0 = 0.2;
Packing shifted_and_relabelled(const Packing& p) {
  Packing q = p;
  for (auto& c : q.centers) {
    c.x = std::fmod(c.x + kShiftX * p.period_x, p.period_x);
    c.z = std::fmod(c.z + kShiftZ * p.period_z, p.period_z);
  }
  std::reverse(q.centers.begin(), q.centers.end());
  std::reverse(q.radii.begin(), q.radii.end());
  return q;
}

/// The fluid forces and torques per sphere under a band injection at x0 (a quarter of the period wide).
struct SphereLoads {
  std::vector<Vec3> force, torque;
};
SphereLoads band_loads(const Packing& pk, double x0) {
  FlowSolver f(FlowParams{});
  f.remesh(pk.centers, pk.radii, {pk.period_x, pk.period_z, 0.0});
  f.set_injection({Aperture::band, x0, 0, 0.25 * pk.period_x, 1e-5});
  f.solve();
  f.compute_forces();
  return {f.forces(), f.torques()};
}

/// max_i |a_i - b_(n-1-i)| and max_i |a_i|: the largest difference under the relabelling.
std::pair<double, double> relabelled_difference(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double amax = 0, err = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    amax = std::max(amax, norm(a[i]));
    err = std::max(err, norm(a[i] - b[a.size() - 1 - i]));
  }
  return {err, amax};
}

TEST(PfvNetwork, InvariantUnderPeriodicTranslationAndRelabelling) {
  const Packing p = small_packing();
  const auto base = measure_permeability(p.centers, p.radii, p.period_x, p.period_z, FlowParams{});
  const Packing q = shifted_and_relabelled(p);
  const auto moved = measure_permeability(q.centers, q.radii, q.period_x, q.period_z, FlowParams{});
  EXPECT_EQ(moved.cells, base.cells) << "same number of pores";
  EXPECT_EQ(moved.throats, base.throats) << "same number of throats";
  EXPECT_NEAR(moved.K, base.K, 1e-9 * base.K) << "K invariant under translation and relabelling";

  // forces per sphere under the same band injection (band moved with the packing)
  const auto f0 = band_loads(p, kBandX0 * p.period_x).force;
  const auto f1 = band_loads(q, std::fmod((kBandX0 + kShiftX) * p.period_x, p.period_x)).force;
  const auto [err, fmax] = relabelled_difference(f0, f1);
  EXPECT_LT(err, 1e-8 * fmax) << "per-sphere force invariant under translation and relabelling";
}

TEST(PfvNetwork, TorquesInvariantUnderPeriodicTranslationAndRelabelling) {
  // The fluid torques (the moment of each throat's viscous share about the sphere's centre) of
  // the packing above and of its translated, relabelled copy. The force operator keeps their
  // coefficients in float (flow.cpp, ForceEntry: summed in double at the build, then rounded),
  // so each torque sums ~24 terms rounded to 2^-24 relative, which partly cancel: measured
  // 2.4e-7 of the largest torque apart, against 4.6e-12 with double coefficients (the forces stay
  // in double: 1e-8 in the test above).
  const Packing p = small_packing();
  const Packing q = shifted_and_relabelled(p);
  const auto t0 = band_loads(p, kBandX0 * p.period_x).torque;
  const auto t1 = band_loads(q, std::fmod((kBandX0 + kShiftX) * p.period_x, p.period_x)).torque;
  const auto [err, tmax] = relabelled_difference(t0, t1);
  RecordProperty("relative_torque_difference", fmt::format("{:.2e}", err / tmax));
  EXPECT_GT(tmax, 0.0) << "the viscous shares give torques";
  EXPECT_LT(err, 1e-6 * tmax) << "per-sphere torque invariant under translation and relabelling to the float "
                                 "rounding of its coefficients (2^-24 relative per term, ~24 terms)";
}

TEST(PfvPermeability, DensePackingWithinFactor15OfKozenyCarman) {
  for (std::uint64_t seed : {11u, 12u}) {
    const Packing p = testing::fcc_packing(6, 5, 3, kD, 1.06, 0.01, seed);
    const FlowParams params;
    const auto r = measure_permeability(p.centers, p.radii, p.period_x, p.period_z, params);
    const double n = r.porosity;
    const double kkc = kD * kD * n * n * n / (180.0 * params.viscosity * (1 - n) * (1 - n));
    EXPECT_GT(r.K, kkc / 1.5) << "K within 1.5x of Kozeny-Carman D^2 n^3/(180 mu (1-n)^2), n = " << n;
    EXPECT_LT(r.K, kkc * 1.5) << "K within 1.5x of Kozeny-Carman D^2 n^3/(180 mu (1-n)^2), n = " << n;
  }
}

TEST(PfvParams, BadParametersAreInputErrors) {
  FlowParams p;
  p.viscosity = -1;
  EXPECT_THROW(FlowSolver{p}, InputError) << "viscosity must be > 0";
  try {
    FlowSolver f{p};
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fluid.viscosity = -1: must be a finite number in (0, inf)"), std::string::npos)
        << "message names key, value and range: " << e.what();
  }
  p = FlowParams{};
  p.ghost_band = 0.2;
  EXPECT_THROW(FlowSolver{p}, InputError) << "ghost_band must be in [1, 40]";
}

TEST(PfvSolve, SupernodalBackSubstitutionSolvesAHighContrastLattice) {
  // A 24^3 lattice pore graph (6 neighbours, periodic in x and z, top layer at p = 0) with
  // conductances spread over six decades: METIS gives supernodes of every width, so every
  // branch of the blocked kernel runs. Residual of A p = b against the matrix itself.
  Rng rng(5);
  const detail::Geometry g = testing::high_contrast_lattice(24, rng);
  detail::PressureSolver solver;
  FlowParams one;
  one.threads = 1;
  one.factor_precision = FactorPrecision::double_;  // the direct solve (test_mixed_precision.cpp: the other)
  solver.setup(g, one, nullptr);
  std::vector<double> source(g.pores(), 0.0), rate(g.pores()), p(g.pores());
  for (auto& r : rate) r = rng.uniform(-1.0, 1.0);
  solver.solve(source, rate, p);
  // residual of every free pore: sum_j g (p_i - p_j) + rate_i = source_i
  const std::vector<double> out = testing::throat_outflow(g, p);
  double worst = 0.0;
  for (std::size_t c = 0; c < g.pores(); ++c)
    if (g.kind[c] != detail::PoreKind::top) worst = std::max(worst, std::abs(out[c] + rate[c] - source[c]));
  EXPECT_LT(worst, 1e-11) << "continuity sum_j g_ij (p_i - p_j) = Q_i - dV_i/dt in every pore, to round-off (|rate| <= 1; measured 3.5e-13)";
  RecordProperty("worst_residual", fmt::format("{:.3e}", worst));
  EXPECT_GT(solver.factor_nnz(), 1e5) << "a 3D lattice fills in: large supernodes exercised";
  // the two halves of the elimination tree on two threads: the same arithmetic, bit for bit
  FlowParams two = one;
  two.threads = 2;
  detail::PressureSolver parallel;
  parallel.setup(g, two, nullptr);
  std::vector<double> p2(g.pores());
  ThreadTeam team(2);
  parallel.solve(source, rate, p2, {}, &team);
  EXPECT_EQ(team.jobs(), 1) << "the substitution ran on the team";
  EXPECT_TRUE(p2 == p) << "back-substitution on 2 threads equals 1 thread bit for bit";
}

TEST(PfvMesh, GhostBandIsWidenedWhereThePoresNeedIt) {
  // The ghost band (docs/pfv.md, "Ghost band"): 12 spheres of 1 cm scattered in a 0.4 m x 0.4 m
  // period have pores near the period boundaries that reach far beyond a band of one diameter.
  // The triangulation widens the band slab by slab until every base pore's orthosphere is inside
  // the ghosts, so remesh needs no retry and gives the mesh of the widest band (40 diameters).
  Rng rng(11);
  std::vector<Vec3> c;
  std::vector<double> r;
  for (int i = 0; i < 12; ++i) {
    c.push_back(Vec3{rng.uniform(0.0, 0.4), rng.uniform(0.01, 0.05), rng.uniform(0.0, 0.4)});
    r.push_back(0.005);
  }
  FlowParams narrow;
  narrow.ghost_band = 1.0;
  FlowSolver a(narrow);
  EXPECT_NO_THROW(a.remesh(c, r, {0.4, 0.4, 0.0})) << "a too narrow band is widened, not an error";
  EXPECT_EQ(a.ghost_widenings(), 0) << "widened inside the triangulation: no retry of the whole mesh";
  EXPECT_DOUBLE_EQ(a.ghost_band(), 1.0) << "the initial band is kept";
  FlowParams wide;
  wide.ghost_band = kGhostBandMax;
  FlowSolver b(wide);
  b.remesh(c, r, {0.4, 0.4, 0.0});
  EXPECT_EQ(a.pores(), b.pores()) << "the widened band gives the mesh of the widest band";
  EXPECT_EQ(a.throats(), b.throats()) << "the widened band gives the mesh of the widest band";
  EXPECT_NEAR(a.total_volume(), 0.4 * 0.4 * a.top(), 1e-12 * 0.4 * 0.4 * a.top())
      << "the pores tile the box: sum of pore volumes = l s H";
  // The power cells of the same cloud use the same triangulation: widened in more than one pass.
  const PowerCells cells = power_cells(c, r, FlowBox{0.4, 0.4, 0.0}, 1.0);
  EXPECT_GT(cells.ghost_passes, 1) << "the 1-diameter band had to be widened";
  EXPECT_GT(cells.ghost_band_max, 1.5) << "the 1-diameter band (1.5 in the top slab) had to be widened";
  EXPECT_DOUBLE_EQ(cells.ghost_band, 1.0) << "no retry of the whole mesh";
  EXPECT_EQ(wider_ghost_band(kGhostBandMax), 0.0) << "no band beyond kGhostBandMax";
  EXPECT_DOUBLE_EQ(wider_ghost_band(30.0), kGhostBandMax) << "the last step stops at 40";

  // A cloud whose pores reach beyond 40 diameters: the typed error, at the widest band.
  std::vector<Vec3> sparse;
  std::vector<double> rs;
  for (int i = 0; i < 6; ++i) {
    sparse.push_back(Vec3{rng.uniform(0.0, 2.0), rng.uniform(0.01, 0.02), rng.uniform(0.0, 2.0)});
    rs.push_back(0.005);
  }
  FlowSolver d(narrow);
  EXPECT_THROW(d.remesh(sparse, rs, {2.0, 2.0, 0.0}), GhostBandTooNarrow)
      << "6 spheres of 1 cm in a 2 m period: 40 diameters cannot close the boundary pores";
  EXPECT_DOUBLE_EQ(d.ghost_band(), 40.0) << "given up at the widest band only";
}

}  // namespace
}  // namespace fluidize::pfv

namespace fluidize::pfv {
namespace {

TEST(PfvPermeability, YadeDensePackingWithinFactor15OfKozenyCarman) {
  const std::string path = FLUIDIZE_SOURCE_DIR "/studies/data/yade_periodic_1000_dense.csv";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "YADE packing not committed: " << path;
  const Packing p = io::read_packing(path);
  const FlowParams params;
  const auto r = measure_permeability(p.centers, p.radii, p.period_x, p.period_z, params);
  double rs = 0;
  for (double x : p.radii) rs += x;
  const double d = 2 * rs / static_cast<double>(p.size());
  const double n = r.porosity;
  const double kkc = d * d * n * n * n / (180.0 * params.viscosity * (1 - n) * (1 - n));
  EXPECT_GT(r.K, kkc / 1.5) << "YADE-made dense packing: K within 1.5x of Kozeny-Carman, n = " << n;
  EXPECT_LT(r.K, kkc * 1.5) << "YADE-made dense packing: K within 1.5x of Kozeny-Carman, n = " << n;
}

TEST(PfvSolve, DiscInjectionMassBalanceAndInletPressure) {
  const Packing p = testing::fcc_packing(5, 4, 3, 0.0166, 1.06, 0.01, 9);
  FlowSolver flow(FlowParams{});
  flow.remesh(p.centers, p.radii, {p.period_x, p.period_z, 0.0});
  flow.set_injection({Aperture::disc, 0.5 * p.period_x, 0.5 * p.period_z, 0.3 * p.period_z, 1e-5});
  flow.solve();
  const MassBalance b = flow.mass_balance();
  EXPECT_NEAR(b.outflow_top, 1e-5, 1e-10 * 1e-5) << "steady disc injection: top outflow = Q";
  double pmax = 0;
  for (double x : flow.network().pore_pressure) pmax = std::max(pmax, x);
  EXPECT_GT(flow.inlet_pressure(), 0.0) << "positive inlet pressure";
  EXPECT_LE(flow.inlet_pressure(), pmax * (1 + 1e-12)) << "flux-weighted mean <= max pressure";
}

}  // namespace
}  // namespace fluidize::pfv

namespace fluidize::pfv {
namespace {

// FlowParams::ordering_reuse: at a remesh after a small move the pores that persist keep the last
// factor's order. Any symmetric permutation factors the same matrix, so the pressures must agree
// with a fresh METIS ordering to round-off (relative 1e-9 of the largest pressure: the factor's
// round-off, ~1e-16 times its condition growth), the mapped order must be taken when the graph
// barely changed, and its fill stays within the allowed growth over the fresh fill per unknown.
// (factor_nnz counts the supernodal storage, the check inside the solver the true entries.)
TEST(PfvSolve, OrderingKeptAcrossRemeshesGivesTheSamePressures) {
  const Packing p = testing::fcc_packing(6, 5, 3, kD, 1.06, 0.01, 11);
  FlowParams fresh, kept;  // kept: the default allowed fill growth
  fresh.ordering_reuse = 0.0;
  const double allowed = kept.ordering_reuse;  // this near-FCC graph: ~2 % new pores per move, fill +4-7 %
  FlowSolver a(fresh), b(kept);
  Rng rng(12);
  std::vector<Vec3> c(p.centers.begin(), p.centers.end()), v(p.size());
  for (auto& x : v) x = Vec3{rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3)};
  int reused = 0;
  for (int r = 0; r < 4; ++r) {
    if (r > 0)
      for (auto& x : c) x += Vec3{rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3)} * kD;
    for (FlowSolver* f : {&a, &b}) {
      f->remesh(c, p.radii, {p.period_x, p.period_z, 0.0});
      f->set_injection({Aperture::band, 0.5 * p.period_x, 0.0, 0.2 * p.period_x, 1e-5});
      f->set_velocities(v);
      f->solve();
    }
    EXPECT_FALSE(a.timings().ordering_reused) << "ordering_reuse = 0 orders afresh";
    if (r == 0) {
      EXPECT_FALSE(b.timings().ordering_reused) << "nothing to keep at the first remesh";
    }
    if (r > 0) {
      EXPECT_GT(b.timings().pores_kept, 0.9) << "a 1e-3 D move keeps most pores (remesh " << r << ")";
      reused += b.timings().ordering_reused ? 1 : 0;
      // 1 + allowed: the allowed growth; 1.03: METIS's own fill varies by that between nearby meshes
      EXPECT_LE(b.timings().factor_nnz, (1.0 + allowed) * 1.03 * a.timings().factor_nnz)
          << "kept ordering: fill within the allowed " << allowed << " over a fresh ordering's (remesh " << r << ")";
    }
    const auto& pa = a.network().pore_pressure;
    const auto& pb = b.network().pore_pressure;
    ASSERT_EQ(pa.size(), pb.size()) << "the same mesh";
    double pmax = 0.0, dmax = 0.0;
    for (std::size_t i = 0; i < pa.size(); ++i) {
      pmax = std::max(pmax, std::abs(pa[i]));
      dmax = std::max(dmax, std::abs(pa[i] - pb[i]));
    }
    EXPECT_LE(dmax, 1e-9 * pmax) << "kept and fresh ordering: same pressures to round-off (remesh " << r << ")";
  }
  EXPECT_GE(reused, 2) << "the mapped ordering is taken at most remeshes after a 1e-3 D move";
}

}  // namespace
}  // namespace fluidize::pfv

namespace fluidize::pfv {
namespace {

// FlowSolver::build on a second thread while the solver keeps solving on its current mesh, then
// commit: the same pressures, forces and factor ordering, bit for bit, as remesh() in line, with
// the ordering kept from the mesh in use (the coupling's remesh.background_lag relies on both).
TEST(PfvSolve, BuildOnAnotherThreadWhileSolvingEqualsRemesh) {
  const Packing p = testing::fcc_packing(6, 5, 3, 0.01, 1.06, 0.01, 21);
  FlowParams fp;
  fp.ordering_reuse = 0.10;
  fp.threads = 2;
  FlowSolver a(fp), b(fp);
  const FlowBox box{p.period_x, p.period_z, 0.0};
  const Injection inj{Aperture::band, 0.5 * p.period_x, 0.0, 0.2 * p.period_x, 1e-5};
  Rng rng(22);
  std::vector<Vec3> c(p.centers.begin(), p.centers.end()), v(p.size());
  for (auto& x : v) x = Vec3{rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3)};
  for (FlowSolver* f : {&a, &b}) {
    f->remesh(c, p.radii, box);
    f->set_injection(inj);
  }
  int reused = 0;
  for (int r = 0; r < 3; ++r) {
    for (auto& x : c) x += Vec3{rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3)} * 0.01;
    a.remesh(c, p.radii, box);
    FlowMesh built;
    std::thread worker([&] { built = b.build(c, p.radii, box, 1); });
    for (int k = 0; k < 20; ++k) {  // the old mesh in use meanwhile
      b.set_velocities(v);
      b.solve();
      b.compute_forces();
    }
    worker.join();
    ASSERT_FALSE(built.empty());
    b.commit(std::move(built));
    EXPECT_TRUE(built.empty()) << "a committed mesh is moved from";
    for (FlowSolver* f : {&a, &b}) {
      f->set_velocities(v);
      f->solve();
      f->compute_forces();
    }
    EXPECT_EQ(a.pores(), b.pores()) << "the same mesh (remesh " << r << ")";
    EXPECT_EQ(a.pressures(), b.pressures()) << "build + commit: the pressures of remesh, bit for bit (remesh " << r << ")";
    ASSERT_EQ(a.forces().size(), b.forces().size());
    std::size_t differ = 0;
    for (std::size_t i = 0; i < a.forces().size(); ++i)
      for (int k = 0; k < 3; ++k) differ += a.forces()[i][k] != b.forces()[i][k] ? 1 : 0;
    EXPECT_EQ(differ, 0u) << "build + commit: the forces of remesh, bit for bit (remesh " << r << ")";
    EXPECT_EQ(a.ordering_state().permutation, b.ordering_state().permutation) << "the same factor ordering";
    EXPECT_EQ(a.timings().ordering_reused, b.timings().ordering_reused);
    reused += b.timings().ordering_reused ? 1 : 0;
  }
  EXPECT_GE(reused, 1) << "the build kept the ordering of the mesh in use at least once";
}

}  // namespace
}  // namespace fluidize::pfv
