#include <gtest/gtest.h>

#include <vector>

#include "core/constants.hpp"
#include "core/rng.hpp"
#include "measure/bed.hpp"

using namespace fluidize;
using measure::BandRegion;

namespace {
double sphere(double r) { return 4.0 / 3.0 * kPi * r * r * r; }
double cap(double r, double h) { return kPi * h * h * (3 * r - h) / 3.0; }
}  // namespace

TEST(Measure, SphereSlabClosedForms) {
  const Vec3 c{0.3, 0.5, 0.1};
  const double r = 0.2;
  EXPECT_NEAR(measure::sphere_slab_volume(c, r, -1, 1, -1, 2), sphere(r), 1e-15) << "whole sphere 4/3 pi r^3";
  EXPECT_NEAR(measure::sphere_slab_volume(c, r, 0.3, 1, -1, 2), 0.5 * sphere(r), 1e-9 * sphere(r))
      << "half sphere cut at x = xc (quadrature path)";
  EXPECT_NEAR(measure::sphere_slab_volume(c, r, -1, 1, 0.55, 2), cap(r, 0.15), 1e-15)
      << "cap of height h: pi h^2 (3r - h)/3";
  // Cap in x (quadrature) equals the cap in y (closed form) by symmetry.
  EXPECT_NEAR(measure::sphere_slab_volume(c, r, 0.35, 1, -1, 2), cap(r, 0.15), 1e-9 * sphere(r))
      << "cap of height h cut along x: pi h^2 (3r - h)/3";
  // Quarter: half in x and half in y.
  EXPECT_NEAR(measure::sphere_slab_volume(c, r, 0.3, 1, 0.5, 2), 0.25 * sphere(r), 1e-9 * sphere(r))
      << "quarter sphere";
  EXPECT_EQ(measure::sphere_slab_volume(c, r, 0.6, 1, -1, 2), 0.0) << "disjoint slab";
}

TEST(Measure, BandVolumeCountsPeriodicImages) {
  const double l = 1.0;
  std::vector<Vec3> c{{0.02, 0.5, 0.1}};  // straddles x = 0
  std::vector<double> r{0.05};
  // Band centred at x0 = 0.98 of width 0.1 covers [0.93, 1.03]: the sphere at x = 0.02 (image
  // at 1.02) spans [0.97, 1.07], so the part x < 1.03 is the cap of height 0.06 cut in x.
  BandRegion b{0.98, 0.1, 0.0, 1.0};
  EXPECT_NEAR(measure::band_solid_volume(c, r, l, b), sphere(0.05) - cap(0.05, 0.04), 1e-9 * sphere(0.05))
      << "periodic image in x: sphere minus cap of height 0.04";
  BandRegion whole{0.5, 1.0, 0.0, 1.0};
  EXPECT_NEAR(measure::band_solid_volume(c, r, l, whole), sphere(0.05), 1e-12)
      << "a band as wide as the period holds the whole sphere once";
}

TEST(Measure, PorosityOfARandomCloudMatchesTotalVolume) {
  // Spheres far from the region's y limits and a band spanning the period: porosity is exactly
  // 1 - sum V / (l s h).
  Rng rng(7);
  std::vector<Vec3> c;
  std::vector<double> r;
  double v = 0.0;
  for (int i = 0; i < 200; ++i) {
    c.push_back({rng.uniform(0, 1), rng.uniform(0.3, 0.7), rng.uniform(0, 0.5)});
    r.push_back(rng.uniform(0.01, 0.03));
    v += sphere(r.back());
  }
  BandRegion b{0.5, 1.0, 0.2, 0.8};
  EXPECT_NEAR(measure::band_porosity(c, r, 1.0, 0.5, b), 1.0 - v / (1.0 * 0.5 * 0.6), 1e-12)
      << "n = 1 - V_s / V over the full period";
  // Two complementary bands add up to the total solid volume.
  BandRegion left{0.25, 0.5, 0.2, 0.8}, right{0.75, 0.5, 0.2, 0.8};
  EXPECT_NEAR(measure::band_solid_volume(c, r, 1.0, left) + measure::band_solid_volume(c, r, 1.0, right), v,
              1e-9 * v) << "additivity of complementary bands";
}

TEST(Measure, BedHeightIsMeanOfColumnTops) {
  // A square lattice layer: one sphere per 2x2 column, tops at 1.0 and 1.2 alternately.
  std::vector<Vec3> c;
  std::vector<double> r;
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 2; ++k) {
      c.push_back({0.5 + i, (i % 2 ? 1.1 : 0.9), 0.5 + k});
      r.push_back(0.1);
      c.push_back({0.5 + i, 0.3, 0.5 + k});  // a lower sphere in the same column does not count
      r.push_back(0.1);
    }
  EXPECT_NEAR(measure::bed_height(c, r, 4.0, 2.0, 1.0), 1.1, 1e-14) << "mean of column maxima of y + r";
}
