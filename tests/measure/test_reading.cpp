// The paper's reading on synthetic maps: fluidized zone, cavity height, regimes, bubble rises,
// the column porosity peak.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/constants.hpp"
#include "measure/reading.hpp"

namespace fluidize::measure {
namespace {

// 20 columns x 24 rows of 0.01 m over a 0.2 m period; reference sigma'_yy,0 = 1 everywhere.
GridSpec grid() { return make_grid(0.2, 0.05, 0.24, 0.01); }

ZoneParams zone_params() {
  ZoneParams z;
  z.threshold = 0.1;
  z.margin = 0.02;  // rows with centre above 0.20 - 0.02 = 0.18 are not evaluated
  z.x0 = 0.105;     // inlet over columns 9-11 (centres 0.095, 0.105, 0.115)
  z.width = 0.03;
  z.height = 0.20;   // the bed: rows 0-19 (centres up to 0.195 m)
  z.sigma0 = 1.0;    // chimney test: sigma'_yy < 0.1 sigma'0 = 0.1
  return z;
}

/// The static surface band of a layer: sigma'_yy below 0.1 sigma'0 in the two top rows of the bed.
void surface_band(const GridSpec& g, std::vector<double>& s) {
  for (int j = 18; j < 20; ++j)
    for (int i = 0; i < g.nx; ++i) s[g.index(i, j)] = 0.05;
}

TEST(FluidizedZone, StaticLayerHasNoCavity) {
  const GridSpec g = grid();
  const std::vector<double> s0(g.cells(), 1.0), s(g.cells(), 0.8);
  const auto z = fluidized_zone(g, s, g, s0, zone_params());
  EXPECT_EQ(z.regime, Regime::static_expansion) << "no cell below 0.1 sigma'_yy,0";
  EXPECT_EQ(z.cavity_height, 0.0) << "H_c = 0";
  EXPECT_EQ(z.evaluated_rows, 18) << "rows with centre <= H - margin = 0.18 m";
  EXPECT_NEAR(z.ratio[g.index(3, 3)], 0.8, 1e-15) << "ratio sigma'_yy / sigma'_yy,0";
}

TEST(FluidizedZone, CavityAboveTheInletAndADetachedPocket) {
  const GridSpec g = grid();
  const std::vector<double> s0(g.cells(), 1.0);
  std::vector<double> s(g.cells(), 1.0);
  for (int j = 0; j <= 6; ++j) s[g.index(10, j)] = 0.05;  // a column over the inlet, rows 0..6
  s[g.index(9, 4)] = 0.05;                                // a side cell attached to it
  for (int j = 10; j <= 16; ++j) s[g.index(2, j)] = 0.0;  // a pocket far from the inlet
  surface_band(g, s);
  const auto z = fluidized_zone(g, s, g, s0, zone_params());
  EXPECT_EQ(z.regime, Regime::cavity) << "fluidized zone attached to the inlet, loaded layer above it";
  EXPECT_NEAR(z.cavity_height, g.y_centre(6), 1e-15) << "H_c = centre of the highest connected cell";
  EXPECT_NEAR(z.cavity_ratio, g.y_centre(6) / 0.20, 1e-15) << "H_c / H";
  EXPECT_EQ(z.connected[g.index(9, 4)], 1) << "4-neighbour connection";
  EXPECT_EQ(z.connected[g.index(2, 12)], 0) << "the detached pocket is fluidized but not connected";
  EXPECT_EQ(z.fluidized[g.index(2, 12)], 1) << "the pocket is fluidized";
}

TEST(FluidizedZone, ZoneReachingTheSurfaceLayerIsAChimney) {
  const GridSpec g = grid();
  const std::vector<double> s0(g.cells(), 1.0);
  std::vector<double> s(g.cells(), 1.0);
  // a path from the inlet that wraps across x = 0 before climbing: periodic connectivity
  for (int i = 10; i < 20; ++i) s[g.index(i, 0)] = 0.0;
  for (int i = 0; i <= 1; ++i) s[g.index(i, 0)] = 0.0;
  for (int j = 0; j < 18; ++j) s[g.index(1, j)] = 0.0;
  surface_band(g, s);
  const auto z = fluidized_zone(g, s, g, s0, zone_params());
  EXPECT_EQ(z.regime, Regime::chimney) << "connected zone joins the surface band (sigma'_yy < 0.1 sigma'0)";
  EXPECT_EQ(z.cavity_ratio, 1.0) << "H_c = H for a chimney";
  ZoneParams off = zone_params();
  off.sigma0 = 0.0;
  EXPECT_EQ(fluidized_zone(g, s, g, s0, off).regime, Regime::cavity) << "without sigma'0 no chimney test";
}

TEST(FluidizedZone, WalledGridDoesNotConnectAcrossTheBox) {
  // the path of the chimney test above wraps across x = 0; between walls it cannot
  GridSpec g = grid();
  g.periodic_x = false;
  const std::vector<double> s0(g.cells(), 1.0);
  std::vector<double> s(g.cells(), 1.0);
  for (int i = 10; i < 20; ++i) s[g.index(i, 0)] = 0.0;
  for (int j = 0; j < 18; ++j) s[g.index(1, j)] = 0.0;
  s[g.index(0, 0)] = 0.0;
  surface_band(g, s);
  EXPECT_EQ(fluidized_zone(g, s, g, s0, zone_params()).regime, Regime::cavity) << "no connection through the wall";
}

TEST(FluidizedZone, UnloadedColumnAboveACavityIsAChimney) {
  // sigma'_yy,0 small in the upper layer (0.2): a column carrying 0.08 there is not fluidized by
  // the ratio (0.4) but is below 0.1 sigma'0: the paper's sigma'* < 0.1 from inlet to surface
  const GridSpec g = grid();
  std::vector<double> s0(g.cells(), 1.0), s(g.cells(), 1.0);
  for (int j = 10; j < 24; ++j)
    for (int i = 0; i < g.nx; ++i) s0[g.index(i, j)] = 0.2;
  for (int j = 0; j <= 6; ++j) s[g.index(10, j)] = 0.05;
  for (int j = 7; j < 20; ++j) s[g.index(10, j)] = 0.08;
  const auto z = fluidized_zone(g, s, g, s0, zone_params());
  EXPECT_EQ(z.fluidized[g.index(10, 12)], 0) << "ratio 0.08 / 0.2 = 0.4: not fluidized";
  EXPECT_EQ(z.regime, Regime::chimney) << "sigma'_yy < 0.1 sigma'0 all the way up";
  EXPECT_EQ(z.chimney[g.index(10, 19)], 1) << "the chimney path reaches the top row of the bed";
  s[g.index(10, 15)] = 0.5;  // one loaded cell on the way
  EXPECT_EQ(fluidized_zone(g, s, g, s0, zone_params()).regime, Regime::cavity) << "a loaded cell breaks the path";
}

TEST(FluidizedZone, UnevaluatedRowsAndZeroReferenceAreNotFluidized) {
  const GridSpec g = grid();
  std::vector<double> s0(g.cells(), 1.0);
  const std::vector<double> s(g.cells(), 0.0);
  s0[g.index(10, 0)] = 0.0;  // no reference stress at the inlet cell
  const auto z = fluidized_zone(g, s, g, s0, zone_params());
  EXPECT_EQ(z.fluidized[g.index(10, 0)], 0) << "sigma'_yy,0 = 0: not fluidized";
  EXPECT_EQ(z.fluidized[g.index(5, 20)], 2) << "row above H - margin: not evaluated";
  EXPECT_EQ(z.regime, Regime::chimney) << "everything else is fluidized";
  const GridSpec other = make_grid(0.2, 0.05, 0.24, 0.02);
  EXPECT_THROW(fluidized_zone(g, s, other, std::vector<double>(other.cells(), 1.0), zone_params()),
               std::invalid_argument) << "grids with other rows";
}

MotionParams motion_params() {
  MotionParams m;
  m.threshold = 0.005;  // m/s
  m.x0 = 0.105;         // inlet over columns 9-11, as zone_params()
  m.width = 0.03;
  m.height = 0.20;      // bed rows 0-19
  return m;
}

TEST(MovingZone, StaticLayerHasNoCavity) {
  const GridSpec g = grid();
  const std::vector<double> v(g.cells(), 1e-4);  // creeping grains, well below 5 mm/s
  const auto z = moving_zone(g, v, motion_params());
  EXPECT_EQ(z.regime, Regime::static_expansion) << "no cell faster than the threshold";
  EXPECT_EQ(z.cavity_height, 0.0) << "static layer: H_c = 0";
}

TEST(MovingZone, DomeOverTheInletGivesItsHeight) {
  // a dome of moving grains over the inlet: rows 0-7 in columns 8-12, rows 8-9 in column 10;
  // a moving cell far away (a grain sliding along the wall) is not connected
  const GridSpec g = grid();
  std::vector<double> v(g.cells(), 1e-4);
  for (int j = 0; j <= 7; ++j)
    for (int i = 8; i <= 12; ++i) v[g.index(i, j)] = 0.02;
  for (int j = 8; j <= 9; ++j) v[g.index(10, j)] = 0.01;
  v[g.index(0, 15)] = 0.05;
  const auto z = moving_zone(g, v, motion_params());
  EXPECT_EQ(z.regime, Regime::cavity) << "moving dome attached to the inlet, resting layer above";
  EXPECT_NEAR(z.cavity_height, g.y_centre(9), 1e-15) << "H_c = centre of the highest connected moving cell";
  EXPECT_NEAR(z.cavity_ratio, g.y_centre(9) / 0.20, 1e-15) << "H_c / H";
  EXPECT_EQ(z.moving[g.index(0, 15)], 1) << "the far cell moves";
  EXPECT_EQ(z.connected[g.index(0, 15)], 0) << "but is not connected to the inlet";
  MotionParams slow = motion_params();
  slow.threshold = 0.015;  // only the dome's core (0.02 m/s) is above it
  EXPECT_NEAR(moving_zone(g, v, slow).cavity_height, g.y_centre(7), 1e-15) << "a higher threshold: the core only";
  // the inlet itself at rest: nothing is connected, whatever moves above
  std::vector<double> w = v;
  for (int i = 0; i < g.nx; ++i) w[g.index(i, 0)] = 0.0;
  EXPECT_EQ(moving_zone(g, w, motion_params()).regime, Regime::static_expansion) << "no moving cell at the inlet";
  // ... unless the seeds reach above the bottom row (the grains held by the solid bottom)
  MotionParams above = motion_params();
  above.seed_height = 0.02;  // rows 0 and 1 (centres 0.005, 0.015 m)
  const auto za = moving_zone(g, w, above);
  EXPECT_EQ(za.regime, Regime::cavity) << "the dome reaches the aperture's row 1, below the seed height";
  EXPECT_NEAR(za.cavity_height, g.y_centre(9), 1e-15) << "same H_c from the row-1 seeds";
  for (int i = 0; i < g.nx; ++i) w[g.index(i, 1)] = 0.0;
  EXPECT_EQ(moving_zone(g, w, above).regime, Regime::static_expansion) << "rows 0 and 1 at rest: not attached";
}

TEST(MovingZone, ColumnToTheTopRowIsAChimneyAndWallsCutTheBox) {
  const GridSpec g = grid();
  std::vector<double> v(g.cells(), 0.0);
  for (int j = 0; j < 20; ++j) v[g.index(10, j)] = 0.03;
  for (int j = 20; j < 24; ++j) v[g.index(10, j)] = 0.03;  // above the bed: ignored
  const auto z = moving_zone(g, v, motion_params());
  EXPECT_EQ(z.regime, Regime::chimney) << "moving column from the inlet to the top row of the bed";
  EXPECT_EQ(z.cavity_ratio, 1.0) << "H_c = H";
  EXPECT_EQ(z.moving[g.index(10, 21)], 0) << "rows above the bed are not evaluated";
  // a path that wraps across x = 0: periodic it connects, walled it does not
  std::vector<double> u(g.cells(), 0.0);
  for (int i = 10; i < 20; ++i) u[g.index(i, 0)] = 0.03;
  for (int j = 0; j < 20; ++j) u[g.index(0, j)] = 0.03;
  EXPECT_EQ(moving_zone(g, u, motion_params()).regime, Regime::chimney) << "periodic in x: connected across x = 0";
  GridSpec walled = g;
  walled.periodic_x = false;
  const auto zw = moving_zone(walled, u, motion_params());
  EXPECT_EQ(zw.regime, Regime::cavity) << "walled: no connection through the wall";
  EXPECT_NEAR(zw.cavity_height, g.y_centre(0), 1e-15) << "walled: the bottom row only";
  EXPECT_THROW(moving_zone(g, std::vector<double>(3, 0.0), motion_params()), std::invalid_argument) << "wrong size";
}

TEST(Bubbles, RisesOfASawtooth) {
  // three bubbles: the peak climbs 0.02 -> 0.16 m, jumps back, climbs again...
  std::vector<double> h;
  for (int b = 0; b < 3; ++b)
    for (int k = 0; k <= 14; ++k) h.push_back(0.02 + 0.01 * k + (k % 2 ? 0.003 : 0.0));
  EXPECT_EQ(count_rises(h, 0.05, 0.01), 3) << "three rises of 0.14 m with 3 mm jitter";
  EXPECT_EQ(count_rises(h, 0.2, 0.01), 0) << "no rise of 0.2 m";
  const std::vector<double> flat(40, 0.1);
  EXPECT_EQ(count_rises(flat, 0.05, 0.01), 0) << "a steady peak does not rise";
  std::vector<double> noise;
  for (int k = 0; k < 60; ++k) noise.push_back(0.1 + (k % 2 ? 0.02 : -0.02));
  EXPECT_EQ(count_rises(noise, 0.05, 0.01), 0) << "jitter of 0.04 m, below the rise, is no rise";
  BubbleParams bp;
  bp.min_rises = 1;
  bp.min_p_std = 0.01;
  EXPECT_NEAR(level_fluctuation(std::vector<double>{9.0, -9.0, 5.0, -5.0, 1.0, 3.0, 1.0, 3.0}), 1.0, 1e-15)
      << "standard deviation of the second half (1, 3, 1, 3)";
  EXPECT_EQ(level_fluctuation(std::vector<double>{1.0, 2.0}), 0.0) << "too few samples";
  EXPECT_TRUE(is_bubbling(Regime::chimney, 2, 0.02, bp)) << "chimney, rises and fluctuations";
  EXPECT_FALSE(is_bubbling(Regime::cavity, 2, 0.02, bp)) << "a cavity does not bubble";
  EXPECT_FALSE(is_bubbling(Regime::chimney, 2, 0.001, bp)) << "steady inlet pressure";
}

TEST(ColumnPeak, HoleInALatticeIsThePeak) {
  // simple cubic lattice a = 0.01 m, r = 0.004 m, band x in [0.03, 0.07]; spheres of the band
  // removed at rows 4 and 5 (y = 0.045, 0.055): the slab [0.04, 0.06] of the band is empty
  const double a = 0.01, r = 0.004;
  std::vector<Vec3> c;
  std::vector<double> rad;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 12; ++j)
      for (int k = 0; k < 4; ++k) {
        const Vec3 x{(i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a};
        if ((j == 4 || j == 5) && x.x > 0.03 && x.x < 0.07) continue;
        c.push_back(x);
        rad.push_back(r);
      }
  const auto peak = column_porosity_peak(c, rad, 0.1, 0.04, 0.05, 0.04, 0.0, 0.12, 0.02);
  EXPECT_NEAR(peak.porosity, 1.0, 1e-12) << "no solid in the slab [0.04, 0.06] of the band";
  EXPECT_NEAR(peak.height, 0.05, 1e-12) << "peak at the centre of the empty slab";
  const auto full = column_porosity_peak(c, rad, 0.1, 0.04, 0.05, 0.04, 0.0, 0.04, 0.02);
  const double n_sc = 1.0 - 4.0 / 3.0 * kPi * r * r * r / (a * a * a);
  EXPECT_NEAR(full.porosity, n_sc, 1e-9) << "lattice slab porosity 1 - (4/3) pi r^3 / a^3";
}

}  // namespace
}  // namespace fluidize::measure
