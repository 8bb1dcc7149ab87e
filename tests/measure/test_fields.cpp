// Per-particle porosity and Love–Weber stress, and the coarse-grained maps, against closed forms
// and the statics of settled layers.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

#include "core/constants.hpp"
#include "measure/bed.hpp"
#include "measure/coarse.hpp"
#include "measure/particles.hpp"
#include "pfv/flow.hpp"
#include "tests/measure/layers.hpp"

namespace fluidize::measure {
namespace {

using testing::kG;
using testing::kRhoF;
using testing::kRhoS;

double sphere_volume(double r) { return 4.0 / 3.0 * kPi * r * r * r; }

TEST(LoveWeber, TwoSpheresPressedTogether) {
  // i below j, overlap delta; j pushes i down with F: the force on i is -F y, the lever to the
  // contact point is (r - delta/2) y, so M_yy = -(-F)(r - delta/2) = F (r - delta/2) on both.
  const double r = 0.01, delta = 1e-4, F = 2.5;
  const std::vector<Vec3> x = {{0.05, 0.02, 0.05}, {0.05, 0.02 + 2 * r - delta, 0.05}};
  const std::vector<std::int32_t> i = {0}, j = {1};
  const std::vector<Vec3> f = {{0.0, -F, 0.0}}, pt = {{0.05, 0.02 + r - 0.5 * delta, 0.05}};
  const auto m = stress_moments(x, {i, j, f, pt}, 1.0, 1.0);
  EXPECT_NEAR(m[0].yy, F * (r - 0.5 * delta), 1e-15) << "M_yy = F (r - delta/2), compressive positive";
  EXPECT_NEAR(m[1].yy, F * (r - 0.5 * delta), 1e-15) << "same on the upper sphere (action-reaction)";
  EXPECT_EQ(m[0].xx, 0.0) << "no lateral component";
  EXPECT_EQ(m[0].xy, 0.0) << "no shear component";
}

TEST(LoveWeber, TangentialForceGivesSymmetricShear) {
  // a tangential force T along x at a contact straight above: the moment has xy = -T l / 2
  const double r = 0.01, T = 0.7;
  const std::vector<Vec3> x = {{0.5, 0.5, 0.5}};
  const std::vector<std::int32_t> i = {0}, j = {-1};
  const std::vector<Vec3> f = {{T, 0.0, 0.0}}, pt = {{0.5, 0.5 + r, 0.5}};
  const auto m = stress_moments(x, {i, j, f, pt}, 1.0, 1.0);
  EXPECT_NEAR(m[0].xy, -0.5 * T * r, 1e-16) << "sym(f x l)_xy = T r / 2, with the minus sign";
  EXPECT_EQ(m[0].yy, 0.0) << "no normal component";
}

TEST(LoveWeber, WalledAxisHasNoImage) {
  // a wall contact at x = 0 of a sphere at x = 0.004: the lever is -0.004, not wrapped (period 0)
  const std::vector<Vec3> x = {{0.004, 0.5, 0.5}};
  const std::vector<std::int32_t> i = {0}, j = {-3};
  const std::vector<Vec3> f = {{1.0, 0.0, 0.0}}, pt = {{0.0, 0.5, 0.5}};
  EXPECT_NEAR(stress_moments(x, {i, j, f, pt}, 0.0, 1.0)[0].xx, 0.004, 1e-15) << "M_xx = -(1)(-0.004)";
}

TEST(LoveWeber, LeverTakesTheMinimumImage) {
  // contact point written on the far side of the period: the lever is the short one
  const std::vector<Vec3> x = {{0.001, 0.5, 0.5}};
  const std::vector<std::int32_t> i = {0}, j = {-3};
  const std::vector<Vec3> f = {{1.0, 0.0, 0.0}}, pt = {{0.999 - 1.0 + 1.0, 0.5, 0.5}};  // x_c = 0.999
  const auto m = stress_moments(x, {i, j, f, pt}, 1.0, 1.0);
  EXPECT_NEAR(m[0].xx, 0.002, 1e-12) << "lever -0.002 across x = 0: M_xx = -(1)(-0.002)";
}

TEST(CoarseGrain, SolidFractionIntegratesToTheSolidVolume) {
  const Packing p = testing::smoke_packing();
  const double D = mean_diameter(p.radii);
  double top = 0.0, vs = 0.0;
  std::vector<double> v;
  for (std::size_t i = 0; i < p.size(); ++i) {
    top = std::max(top, p.centers[i].y + p.radii[i]);
    v.push_back(sphere_volume(p.radii[i]));
    vs += v.back();
  }
  for (double w : {0.5, 1.0, 2.0}) {
    const GridSpec g = make_grid(p.period_x, p.period_z, top, 0.5 * D);
    const auto nu = CoarseGrainer(g, w * D, p.centers).density(v);
    double integral = 0.0;
    for (double x : nu) integral += x * g.hx * g.hy * g.depth;
    EXPECT_NEAR(integral, vs, 1e-12 * vs) << "sum of cell averages x cell volume = sum of sphere volumes, w = " << w << " D";
  }
}

TEST(CoarseGrain, UniformLatticeAndUniformFieldAreReproduced) {
  // simple cubic lattice of spacing a, bottom row at a/2, top plane at ny a: the mirror images at
  // both walls continue the lattice, so the solid fraction is pi/6 in every cell (Poisson sum:
  // the first correction is exp(-2 pi^2 w^2 / a^2) = 3e-9 for w = a; the 5 w cut-off 6e-7)
  const double a = 0.01, r = 0.5 * a;
  const int nx = 8, ny = 6, nz = 3;
  std::vector<Vec3> c;
  std::vector<double> v, speed, ones;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) {
        c.push_back({(i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a});
        v.push_back(sphere_volume(r));
        speed.push_back(0.37);
        ones.push_back(1.0);
      }
  const GridSpec g = make_grid(nx * a, nz * a, ny * a, 0.25 * a);
  const CoarseGrainer cg(g, a, c);
  const auto nu = cg.density(v);
  double worst = 0.0;
  for (double x : nu) worst = std::max(worst, std::abs(x - kPi / 6.0));
  EXPECT_LT(worst, 2e-6) << "solid fraction of a simple cubic lattice = pi/6 in every cell";
  const auto s = cg.ratio(ones, speed, 1, -1.0);
  for (double x : s) ASSERT_NEAR(x, 0.37, 1e-14) << "a uniform particle value is reproduced exactly";
}

TEST(CoarseGrain, WalledBoxMirrorsTheKernelAtTheWalls) {
  // the same lattice between walls at x = 0 and x = 8 a: the mirror images continue it there too,
  // and nothing of the kernel folds across the box
  const double a = 0.01, r = 0.5 * a;
  std::vector<Vec3> c;
  std::vector<double> v;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < 3; ++k) {
        c.push_back({(i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a});
        v.push_back(sphere_volume(r));
      }
  const GridSpec g = make_grid(8 * a, 3 * a, 6 * a, 0.25 * a, false);
  const auto nu = CoarseGrainer(g, a, c).density(v);
  double worst = 0.0, integral = 0.0;
  for (double x : nu) {
    worst = std::max(worst, std::abs(x - kPi / 6.0));
    integral += x * g.hx * g.hy * g.depth;
  }
  EXPECT_LT(worst, 2e-6) << "solid fraction pi/6 in every cell between walls";
  EXPECT_NEAR(integral, 144 * sphere_volume(r), 1e-12 * 144 * sphere_volume(r)) << "integral = solid volume";
  // one sphere against the wall x = 0: its weight stays in the box (nothing folds to x = l)
  const std::vector<Vec3> one = {{0.2 * a, 3 * a, 1.5 * a}};
  const auto w1 = CoarseGrainer(g, a, one).density(std::vector<double>{1.0});
  EXPECT_EQ(w1[g.index(g.nx - 1, 12)], 0.0) << "no weight across the walled box";
}

TEST(CoarseGrain, BadWidthOrGridIsRefused) {
  const GridSpec g = make_grid(1.0, 1.0, 1.0, 0.1);
  const std::vector<Vec3> c = {{0.5, 0.5, 0.5}};
  EXPECT_THROW(CoarseGrainer(g, 0.0, c), std::invalid_argument) << "kernel width 0";
  EXPECT_THROW(CoarseGrainer(g, -1.0, c), std::invalid_argument) << "kernel width < 0";
  EXPECT_THROW(make_grid(1.0, 1.0, 1.0, 0.0), std::invalid_argument) << "grid spacing 0";
}

TEST(LaguerrePorosity, VolumeWeightedMeanEqualsSlabPorosity) {
  const Packing p = testing::smoke_packing();
  const std::vector<std::int32_t> none;
  const std::vector<Vec3> nonev;
  const ParticleFields f = particle_fields(p.centers, p.radii, {none, none, nonev, nonev}, p.period_x, p.period_z, 0.0);
  // whole box: the cells tile [0, top], and no sphere crosses y = 0 or the top plane
  const double n_all = cell_porosity_in_band(p.centers, p.radii, f.cell_volume, p.period_x, 0.5 * p.period_x,
                                             p.period_x, -1.0, 1e9);
  EXPECT_NEAR(n_all, slab_porosity(p.centers, p.radii, p.period_x, p.period_z, 0.0, f.top), 1e-12)
      << "1 - sum V_sphere / sum V_cell = slab porosity of [0, top]";
  // an inner slab: the cells of the centres inside it approximate the slab (boundary effect of
  // the cells that straddle its faces: measured 0.0013 here, 0.0001 for [3D, 5D])
  const double D = mean_diameter(p.radii);
  const double y0 = 2 * D, y1 = 6 * D;
  const double n_in = cell_porosity_in_band(p.centers, p.radii, f.cell_volume, p.period_x, 0.5 * p.period_x,
                                            p.period_x, y0, y1);
  EXPECT_NEAR(n_in, slab_porosity(p.centers, p.radii, p.period_x, p.period_z, y0, y1), 0.005)
      << "Laguerre porosity of the centres in [2D, 6D] = slab porosity of [2D, 6D]";
  for (double n : f.porosity) {
    ASSERT_GT(n, 0.0) << "a particle porosity is positive";
    ASSERT_LT(n, 1.0) << "a particle porosity is below one";
  }
}

/// Row means of the coarse-grained sigma_yy of a System's contacts.
std::vector<double> sigma_yy_rows(const dem::System& sys, double top, double w, GridSpec& g) {
  const testing::Contacts c(sys);
  const BranchMoments bm = branch_moments(sys.positions(), c.view(), sys.period_x(), sys.period_z());
  const double D = mean_diameter(sys.radii());
  g = make_grid(sys.period_x(), sys.period_z(), top, 0.5 * D);
  std::vector<double> myy;
  for (const auto& m : bm.moment) myy.push_back(m.yy);
  const auto s = CoarseGrainer(g, w * D, bm.point).density(myy);
  std::vector<double> rows(static_cast<std::size_t>(g.ny), 0.0);
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) rows[static_cast<std::size_t>(j)] += s[g.index(i, j)];
    rows[static_cast<std::size_t>(j)] /= g.nx;
  }
  return rows;
}

/// Buoyant weight of the solid above y per unit bottom area [Pa].
double weight_above(const dem::System& sys, double y, double top) {
  const double solid = (1.0 - slab_porosity(sys.positions(), sys.radii(), sys.period_x(), sys.period_z(), y, top)) * (top - y);
  return (kRhoS - kRhoF) * kG * solid;
}

double top_of(const dem::System& sys) {
  double top = 0.0;
  for (std::size_t i = 0; i < sys.size(); ++i) top = std::max(top, sys.positions()[i].y + sys.radii()[i]);
  return top;
}

TEST(LoveWeber, StaticLayerCarriesTheBuoyantWeightAbove) {
  dem::System sys(testing::smoke_packing(), testing::settle_config());
  sys.run(3000);
  ASSERT_LT(sys.translational_kinetic_energy(), 1e-8) << "the layer is at rest";
  const double top = top_of(sys), D = mean_diameter(sys.radii());
  const double H = bed_height(sys.positions(), sys.radii(), sys.period_x(), sys.period_z(), D);
  for (double w : {0.5, 1.0}) {
    GridSpec g;
    const auto rows = sigma_yy_rows(sys, top, w, g);
    int checked = 0;
    for (int j = 0; j < g.ny; ++j) {
      const double y = g.y_centre(j);
      if (y < 2 * D || y > H - 2 * D) continue;
      const double expect = weight_above(sys, y, top);
      EXPECT_NEAR(rows[static_cast<std::size_t>(j)], expect, 0.05 * expect)
          << "horizontal mean sigma'_yy(y) = (1 - n)(rho_s - rho_f) g (H - y) (buoyant weight above y), y = "
          << y / D << " D, w = " << w << " D";
      ++checked;
    }
    EXPECT_GE(checked, 7) << "rows between 2 D and H - 2 D";
  }
}

TEST(LoveWeber, FrozenLayerUnderUniformFluxLosesTheFluidForce) {
  // Uniform upward flux through the bottom of the settled layer; the pore pressure drop is
  // dp = q*_k sigma'0 (q*_k with the layer's own K, pfv::measure_permeability). The grains settle
  // again under their weight and the fluid forces. Statics: sigma'_yy(y) = weight above y - fluid
  // force on the grains above y, per unit area; at the bottom the whole drop acts, so
  // sigma'_yy / sigma'_yy,0 = 1 - q*_k there (zero at q*_k = 1: the layer then lifts, so the
  // frozen check stops at 0.5).
  dem::System sys(testing::smoke_packing(), testing::settle_config());
  sys.run(3000);
  const double top = top_of(sys), D = mean_diameter(sys.radii());
  const double H = bed_height(sys.positions(), sys.radii(), sys.period_x(), sys.period_z(), D);
  const double area = sys.period_x() * sys.period_z();
  GridSpec g;
  const auto rows0 = sigma_yy_rows(sys, top, 1.0, g);
  double vs = 0.0;
  for (double r : sys.radii()) vs += sphere_volume(r);
  const double sigma0 = (kRhoS - kRhoF) * kG * vs / area;
  const pfv::FlowParams fp;
  const auto perm = pfv::measure_permeability(sys.positions(), sys.radii(), sys.period_x(), sys.period_z(), fp);
  const auto frozen = sys.packing();
  for (double qk : {0.25, 0.5}) {
    dem::System s(frozen, testing::settle_config());
    pfv::FlowSolver flow(fp);
    flow.remesh(s.positions(), s.radii(), pfv::FlowBox{s.period_x(), s.period_z(), 0.0});
    const double U = qk * perm.K * sigma0 / perm.height;  // superficial velocity
    flow.set_injection({pfv::Aperture::uniform, 0.0, 0.0, 0.0, U * area});
    flow.solve();
    ASSERT_NEAR(flow.inlet_pressure() / sigma0, qk, 1e-9) << "dp / sigma'0 = q*_k with the layer's K";
    flow.compute_forces();
    const auto& ff = flow.forces();
    std::copy(ff.begin(), ff.end(), s.external_forces().begin());
    s.run(3000);
    ASSERT_LT(s.translational_kinetic_energy(), 1e-7) << "the layer is at rest again at q*_k = " << qk;
    const auto rows = sigma_yy_rows(s, top, 1.0, g);
    for (int j = 0; j < g.ny; ++j) {
      const double y = g.y_centre(j);
      const auto uj = static_cast<std::size_t>(j);
      if (y < 1.5 * D) {
        EXPECT_NEAR(rows[uj] / rows0[uj], 1.0 - qk, 0.05 * (1.0 - qk))
            << "sigma'_yy / sigma'_yy,0 = 1 - q*_k at the bottom, y = " << y / D << " D, q*_k = " << qk;
      }
      if (y < 2 * D || y > H - 2 * D) continue;
      double fluid = 0.0;
      for (std::size_t i = 0; i < s.size(); ++i)
        if (s.positions()[i].y > y) fluid += ff[i].y;
      const double expect = weight_above(s, y, top) - fluid / area;
      EXPECT_NEAR(rows[uj], expect, 0.05 * rows0[uj])
          << "sigma'_yy = weight above - fluid force above (per area), y = " << y / D << " D, q*_k = " << qk;
    }
  }
}

}  // namespace
}  // namespace fluidize::measure
