// Per-particle porosity and Love–Weber stress, and the coarse-grained maps, against closed forms
// and the statics of settled layers.
#include <gtest/gtest.h>

#include <limits>

#include <cmath>
#include <numeric>
#include <vector>

#include "core/constants.hpp"
#include "measure/bed.hpp"
#include "measure/coarse.hpp"
#include "measure/level.hpp"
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

TEST(CoarseGrain, ErfBatchIsWithinTwoUlpOfStdErfAndIndependentOfItsPlace) {
  // the weights' erf (coarse.hpp erf_batch): every argument in [-6, 6] in steps of 1e-4, the
  // tails and signed zero; against std::erf (correctly rounded within 1 ulp by glibc's own
  // bound), and each value the same in a batch of 1 as in the long batch
  std::vector<double> x;
  for (int k = -60000; k <= 60000; ++k) x.push_back(k * 1e-4);
  for (double v : {-0.0, 1e-300, -1e-300, 7.0, -7.0, 30.0, -30.0}) x.push_back(v);
  std::vector<double> y(x.size());
  erf_batch(x.data(), y.data(), x.size());
  auto ulps = [](double a, double b) {
    return std::abs(a - b) / std::max(std::numeric_limits<double>::denorm_min(),
                                       std::abs(std::nextafter(b, 2.0 * b + 1.0) - b));
  };
  double worst = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    worst = std::max(worst, ulps(y[i], std::erf(x[i])));
    double one = 0.0;
    erf_batch(&x[i], &one, 1);
    ASSERT_EQ(one, y[i]) << "erf_batch(x) alone = within a batch, x = " << x[i];
  }
  EXPECT_LE(worst, 2.0) << "erf_batch within 2 ulp of std::erf";
  EXPECT_EQ(y[60000], 0.0) << "erf(0) = 0";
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

TEST(CoarseGrain, MapsAreTheSameOnOneTwoAndThreeThreadsAndMatchTheGaussianCellAverage) {
  // Random points in a periodic and in a walled box (some within the cut-off of every wall, a
  // kernel of 0.45 of the period folding onto itself): the threads split the points (weights) and
  // the rows (sums), and every cell is summed over the points in index order, so the maps must be
  // equal bit for bit. One interior point against the closed form: its cell average is
  // (erf(b_x) - erf(a_x)) (erf(b_y) - erf(a_y)) / 4 / (hx hy s) with a, b = (edge - centre) / (sqrt 2 w),
  // up to the 5 w cut-off's renormalisation (6e-7 of the mass).
  std::uint64_t state = 12345;
  auto uniform = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  const double l = 0.04, depth = 0.01, top = 0.05;
  std::vector<Vec3> pts;
  std::vector<double> v3, a, q2;
  for (int k = 0; k < 3000; ++k) {
    pts.push_back({l * uniform(), top * uniform(), depth * uniform()});
    for (int f = 0; f < 3; ++f) v3.push_back(uniform() - 0.3);
    a.push_back(0.5 + uniform());
    q2.push_back(uniform());
    q2.push_back(-uniform());
  }
  for (const bool periodic : {true, false})
    for (const double w : {0.002, 0.0036}) {  // the second: 5 w = 0.45 l
      const GridSpec g = make_grid(l, depth, top, 0.001, periodic);
      const CoarseGrainer one(g, w, pts, 1);
      const auto d1 = one.density(v3, 3);
      std::vector<double> wd1;
      const auto r1 = one.ratio(a, q2, 2, -7.0, &wd1);
      for (const int t : {2, 3}) {
        const CoarseGrainer many(g, w, pts, t);
        std::vector<double> wdt;
        const auto dt = many.density(v3, 3);
        const auto rt = many.ratio(a, q2, 2, -7.0, &wdt);
        ASSERT_EQ(dt.size(), d1.size());
        for (std::size_t c = 0; c < d1.size(); ++c)
          ASSERT_EQ(dt[c], d1[c]) << "density on " << t << " threads = on one thread, bit for bit (periodic " << periodic
                                  << ", w " << w << ", entry " << c << ")";
        for (std::size_t c = 0; c < r1.size(); ++c)
          ASSERT_EQ(rt[c], r1[c]) << "ratio on " << t << " threads = on one thread, bit for bit, entry " << c;
        for (std::size_t c = 0; c < wd1.size(); ++c)
          ASSERT_EQ(wdt[c], wd1[c]) << "weight density on " << t << " threads = on one thread, entry " << c;
      }
      double sum = 0.0, expect = 0.0;
      for (std::size_t c = 0; c < g.cells(); ++c) sum += d1[c] * g.hx * g.hy * g.depth;
      for (std::size_t k = 0; k < pts.size(); ++k) expect += v3[3 * k];
      EXPECT_NEAR(sum, expect, 1e-12 * 3000.0) << "sum of cell averages x cell volume = sum of the point values";
    }
  // the interior point
  const GridSpec g = make_grid(l, depth, top, 0.001, true);
  const double w = 0.002;
  const Vec3 x0{0.0203, 0.0251, 0.004};
  const auto m = CoarseGrainer(g, w, std::vector<Vec3>{x0}, 2).density(std::vector<double>{1.0});
  const double sq = 1.0 / (std::sqrt(2.0) * w);
  double worst = 0.0, peak = 0.0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const double ex = std::erf(((i + 1) * g.hx - x0.x) * sq) - std::erf((i * g.hx - x0.x) * sq);
      const double ey = std::erf(((j + 1) * g.hy - x0.y) * sq) - std::erf((j * g.hy - x0.y) * sq);
      const double ref = 0.25 * ex * ey / (g.hx * g.hy * g.depth);
      worst = std::max(worst, std::abs(m[g.index(i, j)] - ref));
      peak = std::max(peak, ref);
    }
  EXPECT_LT(worst, 2e-6 * peak) << "an interior point's map = the Gaussian's cell averages, "
                                   "(erf(b_x)-erf(a_x))(erf(b_y)-erf(a_y))/4/(hx hy s), to the cut-off's 6e-7";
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

TEST(CoarseGrain, SlabWeightsAverageToOneOverTheDepth) {
  // the slab factor s g(z - z0) of one point, averaged over z0 in [0, s] (midpoint rule, 4000
  // points), is one: the images tile the line (walls: mirror images; periodic: translates)
  const double s = 0.08, w = 0.012;
  const std::vector<Vec3> pts = {{0.1, 0.05, 0.001}, {0.1, 0.05, 0.04}, {0.1, 0.05, 0.0795}};
  for (bool periodic : {false, true}) {
    std::vector<double> mean(pts.size(), 0.0);
    const int nz = 4000;
    for (int k = 0; k < nz; ++k) {
      const auto f = slab_weights(pts, (k + 0.5) * s / nz, w, s, periodic);
      for (std::size_t p = 0; p < pts.size(); ++p) mean[p] += f[p] / nz;
    }
    for (std::size_t p = 0; p < pts.size(); ++p)
      EXPECT_NEAR(mean[p], 1.0, 1e-6) << "mean over z0 of s g(z - z0) = 1 (cut-off tail 6e-7), z = " << pts[p].z
                                      << (periodic ? " periodic" : " walled");
  }
  // a point on a wall: its mirror image doubles the Gaussian there
  const std::vector<Vec3> on_wall = {{0.1, 0.05, 0.0}};
  EXPECT_NEAR(slab_weights(on_wall, 0.0, w, s, false)[0], 2.0 * s / (std::sqrt(2.0 * kPi) * w), 1e-12)
      << "mirror image at z = 0: s * 2 / (sqrt(2 pi) w)";
  EXPECT_THROW(slab_weights(on_wall, 0.0, 0.0, s, false), std::invalid_argument) << "width 0";
}

TEST(CoarseGrain, SlabMapOfALatticeBetweenWallsIsItsSolidFraction) {
  // the walled lattice of the test above, 6 spheres deep: the slab maps through any z0 have the
  // solid fraction pi/6 (the mirror images continue the lattice; Poisson correction in z
  // 2 exp(-2 pi^2 w^2 / a^2) = 5e-9 for w = a), like the z-averaged map
  const double a = 0.01, r = 0.5 * a;
  std::vector<Vec3> c;
  std::vector<double> v;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < 6; ++k) {
        c.push_back({(i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a});
        v.push_back(sphere_volume(r));
      }
  const GridSpec g = make_grid(8 * a, 6 * a, 6 * a, 0.25 * a, false);
  const CoarseGrainer cg(g, a, c);
  for (double z0 : {0.0, 0.013, 0.03, 0.06}) {
    const auto f = slab_weights(c, z0, a, 6 * a, false);
    std::vector<double> vf(v.size());
    for (std::size_t p = 0; p < v.size(); ++p) vf[p] = v[p] * f[p];
    double worst = 0.0;
    for (double x : cg.density(vf)) worst = std::max(worst, std::abs(x - kPi / 6.0));
    EXPECT_LT(worst, 5e-6) << "slab solid fraction pi/6 in every cell, z0 = " << z0;
  }
  // a point far from the slab has no weight in it; one in the slab keeps its 2D weight / (sqrt(2 pi) w)
  const std::vector<Vec3> two = {{0.04, 0.03, 0.0}, {0.04, 0.03, 0.06}};
  const auto f = slab_weights(two, 0.0, 0.003, 0.06, false);
  EXPECT_EQ(f[1], 0.0) << "beyond the 5 w cut-off of the slab";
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

/// A level-end snapshot of a settled DEM layer (no pores: the criteria read the grains only), disc
/// orifice of diameter d at the box centre; every grain's time-averaged speed and moment set to
/// its instantaneous one.
io::Snapshot disc_snapshot(const dem::System& sys, double d) {
  io::Snapshot s;
  s.position.assign(sys.positions().begin(), sys.positions().end());
  s.radius.assign(sys.radii().begin(), sys.radii().end());
  s.velocity.assign(sys.velocities().begin(), sys.velocities().end());
  s.mean_velocity = s.velocity;
  for (const auto& v : s.velocity) s.mean_speed.push_back(norm(v));
  s.velocity_window_s = 0.04;
  s.fluid_force.assign(s.position.size(), Vec3{});
  const testing::Contacts c(sys);
  s.contact_i = c.i;
  s.contact_j = c.j;
  s.contact_force = c.force;
  s.contact_branch = c.branch;
  s.contact_point = c.point;
  for (const auto& m : stress_moments(s.position, c.view(), 0.0, 0.0)) {
    s.mean_moment_diag.push_back({m.xx, m.yy, m.zz});
    s.mean_moment_off.push_back({m.xy, m.xz, m.yz});
  }
  s.period_x = sys.period_x();
  s.period_z = sys.period_z();
  s.periodic_x = s.periodic_z = false;
  s.top = top_of(sys);
  s.diameter = mean_diameter(s.radius);
  double vs = 0.0;
  for (double r : s.radius) vs += sphere_volume(r);
  s.sigma0 = (kRhoS - kRhoF) * kG * vs / (s.period_x * s.period_z);
  s.shape = "disc";
  s.x0 = 0.5 * s.period_x;
  s.z0 = 0.5 * s.period_z;
  s.width = d;
  s.height = bed_height(s.position, s.radius, s.period_x, s.period_z, s.diameter);
  return s;
}

/// The experiment's smoke layer (257 beads of 20 mm between the four walls) after `steps` DEM
/// steps of settling.
dem::System walled_smoke_layer(long steps) {
  const Packing p = io::read_packing(std::filesystem::path(FLUIDIZE_SOURCE_DIR) / "studies/experiment/smoke_packing.csv");
  dem::SystemConfig sc = testing::settle_config();
  sc.boundaries.periodic_x = sc.boundaries.periodic_z = false;
  dem::System sys(p, sc);
  sys.run(steps);
  return sys;
}

TEST(LevelMeasures, DiscOrificeInTheWalledBoxReadsTheSlabThroughItsCentre) {
  // the experiment's smoke layer (257 beads of 20 mm between the four walls) settled at rest
  Packing p = io::read_packing(std::filesystem::path(FLUIDIZE_SOURCE_DIR) / "studies/experiment/smoke_packing.csv");
  ASSERT_FALSE(p.periodic_x || p.periodic_z) << "the experiment's layer is walled in x and z";
  dem::SystemConfig sc = testing::settle_config();
  sc.boundaries.periodic_x = sc.boundaries.periodic_z = false;
  dem::System sys(p, sc);
  sys.run(3000);
  ASSERT_LT(sys.translational_kinetic_energy(), 1e-8) << "the layer is at rest";
  MeasureParams mp;
  mp.kernel_width = 0.5;
  mp.motion_threshold = 0.005;
  io::Snapshot s = disc_snapshot(sys, 0.014);
  const LevelMeasures m0 = measure_level(s, nullptr, mp);
  EXPECT_EQ(m0.zone_field, "sigma_yy_slab") << "a disc orifice reads the slab through its centre";
  EXPECT_EQ(m0.motion_field, "speed_slab") << "a disc orifice reads the slab through its centre";
  const Reference ref = reference_of(m0);
  const LevelMeasures still = measure_level(s, &ref, mp);
  EXPECT_EQ(still.zone.regime, Regime::static_expansion) << "the static layer against itself: ratio 1";
  EXPECT_EQ(still.zone.cavity_height, 0.0) << "static layer: H_c = 0 (sigma'_yy criterion)";
  EXPECT_EQ(still.motion.cavity_height, 0.0) << "static layer: H_c = 0 (grain-motion criterion)";

  // a synthetic cavity: the grains whose centre lies in the cylinder of radius R = 1.5 D around
  // the orifice axis and below h = 3 D carry no stress and move at 0.05 m/s (time averages)
  const double D = s.diameter, R = 1.5 * D, h = 3.0 * D;
  io::Snapshot c = s;
  std::vector<std::size_t> in, out_of_slab;
  for (std::size_t i = 0; i < c.spheres(); ++i) {
    const Vec3& x = c.position[i];
    if (std::hypot(x.x - c.x0, x.z - c.z0) < R && x.y < h) in.push_back(i);
    if (std::abs(x.z - c.z0) > 1.4 * D && x.y < h) out_of_slab.push_back(i);
  }
  ASSERT_GE(in.size(), 5u) << "grains in the synthetic cavity";
  for (std::size_t i : in) {
    c.mean_moment_diag[i] = {0.0, 0.0, 0.0};
    c.mean_speed[i] = 0.05;
  }
  const LevelMeasures mc = measure_level(c, &ref, mp);
  ASSERT_EQ(mc.motion.regime, Regime::cavity) << "moving dome over the orifice";
  EXPECT_NEAR(mc.motion.cavity_height, h, 1.0 * D) << "grain-motion H_c = the cylinder's height h = 3 D (within 1 D: kernel and cells)";
  ASSERT_EQ(mc.zone.regime, Regime::cavity) << "unloaded grains over the orifice";
  EXPECT_NEAR(mc.zone.cavity_height, h, 1.0 * D) << "sigma' criterion H_c = the cylinder's height h = 3 D (within 1 D)";
  // grains moving against the walls z = 0 and s (|z - z0| > 1.4 D = 2.8 w: slab factor e^-3.9)
  // under the same height are not seen over the orifice
  io::Snapshot f = s;
  ASSERT_GE(out_of_slab.size(), 5u) << "grains along the z walls";
  for (std::size_t i : out_of_slab) f.mean_speed[i] = 0.05;
  EXPECT_EQ(measure_level(f, &ref, mp).motion.cavity_height, 0.0) << "motion outside the orifice's slab";
}

TEST(LevelMeasures, SlotAgainstItsReferenceReadsTheWholeDepth) {
  // The slot (band) reading of a level against the start of the run: the same static layer as
  // above, measured as a band orifice, against itself. This is the path where the zone map was a
  // reference into the level's table of fields while the table grew (heap-use-after-free found by
  // ASan in a coupled smoke run); the sanitized suite runs it.
  const dem::System sys = walled_smoke_layer(3000);
  MeasureParams mp;
  mp.kernel_width = 0.5;
  mp.motion_threshold = 0.005;
  io::Snapshot s = disc_snapshot(sys, 0.014);
  s.shape = "band";
  const LevelMeasures m0 = measure_level(s, nullptr, mp);
  EXPECT_EQ(m0.zone_field, "sigma_yy_mean") << "a band orifice reads the depth-averaged map";
  const Reference ref = reference_of(m0);
  const LevelMeasures still = measure_level(s, &ref, mp);
  ASSERT_TRUE(still.has_reference);
  EXPECT_EQ(still.zone.regime, Regime::static_expansion) << "the static layer against itself: ratio 1 everywhere";
  EXPECT_EQ(still.zone.cavity_height, 0.0) << "static layer: H_c = 0 (sigma'_yy criterion)";
}

TEST(LevelMeasures, OneTwoAndThreeThreadsGiveTheSameMapsBitForBit) {
  // measure_level on two or more threads builds the power cells and the maps that do not need
  // them at once (level.cpp): every map and scalar must equal the one-thread reading exactly.
  // The static layer as a band orifice with pores (centres on a lattice through the layer,
  // pressure falling linearly with height) and a closed form (q*_k > 0), so that every map is made.
  const dem::System sys = walled_smoke_layer(1000);
  io::Snapshot s = disc_snapshot(sys, 0.014);
  s.shape = "band";
  s.qk_pfv_star = 0.3;
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 10; ++j)
      for (int k = 0; k < 6; ++k) {
        const Vec3 c{(i + 0.5) / 12 * s.period_x, (j + 0.5) / 10 * s.top, (k + 0.5) / 6 * s.period_z};
        s.pore_center.push_back(c);
        s.pore_volume.push_back(1e-7 * (1 + (i + j + k) % 3));
        s.pore_pressure.push_back(s.sigma0 * (1.0 - c.y / s.top));
        s.pore_kind.push_back(0);
      }
  MeasureParams mp;
  mp.kernel_width = 0.5;
  mp.threads = 1;
  const LevelMeasures ref1 = measure_level(s, nullptr, mp);
  const Reference ref = reference_of(ref1);
  const LevelMeasures one = measure_level(s, &ref, mp);
  ASSERT_GE(one.fields.size(), 15u) << "the band reading makes every map";
  for (int t : {2, 3}) {
    mp.threads = t;
    const LevelMeasures m = measure_level(s, &ref, mp);
    ASSERT_EQ(m.fields.size(), one.fields.size());
    for (std::size_t f = 0; f < one.fields.size(); ++f) {
      ASSERT_EQ(m.fields[f].name, one.fields[f].name);
      ASSERT_EQ(m.fields[f].values.size(), one.fields[f].values.size());
      for (std::size_t c = 0; c < one.fields[f].values.size(); ++c)
        ASSERT_EQ(m.fields[f].values[c], one.fields[f].values[c])
            << "map " << one.fields[f].name << " on " << t << " threads = on one thread, bit for bit, cell " << c;
    }
    for (std::size_t i = 0; i < one.particles.porosity.size(); ++i)
      ASSERT_EQ(m.particles.porosity[i], one.particles.porosity[i]) << "Laguerre porosity of particle " << i;
    EXPECT_EQ(m.porosity_laguerre, one.porosity_laguerre);
    EXPECT_EQ(m.zone.cavity_height, one.zone.cavity_height);
    EXPECT_EQ(m.p_error_far_mean, one.p_error_far_mean);
    EXPECT_EQ(m.grid.ny, one.grid.ny) << "the grid's top is the power cells' top plane";
  }
}

}  // namespace
}  // namespace fluidize::measure
