// Power (Laguerre) cells of pfv/tessellation.hpp against closed forms and an independent
// point-classification count.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numeric>
#include <vector>

#include "core/constants.hpp"
#include "core/rng.hpp"
#include "io/packing_file.hpp"
#include "pfv/tessellation.hpp"
#include "tests/pfv/packings.hpp"

namespace fluidize::pfv {
namespace {

constexpr double kD = 0.0166;

/// Simple cubic lattice nx x ny x nz of spacing a, spheres of radius r, bottom layer at y = a/2.
Packing cubic_lattice(int nx, int ny, int nz, double a, double r) {
  Packing p;
  p.period_x = nx * a;
  p.period_z = nz * a;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      for (int k = 0; k < nz; ++k) {
        p.centers.push_back({(i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a});
        p.radii.push_back(r);
      }
  return p;
}

TEST(PowerCells, SimpleCubicLatticeCellsAreCubes) {
  const double a = kD;
  const Packing p = cubic_lattice(6, 5, 4, a, 0.5 * a);
  // top = max(y + r) = 5 a: the top row's cells are cubes too
  const PowerCells pc = power_cells(p.centers, p.radii, FlowBox{p.period_x, p.period_z, 0.0});
  ASSERT_EQ(pc.volume.size(), p.size());
  EXPECT_EQ(pc.hidden, 0u) << "no hidden sphere in a lattice";
  EXPECT_NEAR(pc.top, 5 * a, 1e-15) << "top = max(y + r)";
  const double porosity = 1.0 - kPi / 6.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = p.radii[i];
    const double n = 1.0 - 4.0 / 3.0 * kPi * r * r * r / pc.volume[i];
    ASSERT_NEAR(pc.volume[i], a * a * a, 1e-10 * a * a * a) << "cell of sphere " << i << " is the cube a^3";
    ASSERT_NEAR(n, porosity, 1e-10) << "simple cubic porosity 1 - pi/6, sphere " << i;
    ASSERT_NEAR(norm(pc.centroid[i] - p.centers[i]), 0.0, 1e-10 * a) << "cube centroid = sphere centre, " << i;
  }
}

TEST(PowerCells, SmallerSpheresDoNotChangeEqualRadiusCells) {
  // Equal radii: the radical planes are the bisectors whatever r; cells stay cubes.
  const double a = kD;
  const Packing p = cubic_lattice(5, 4, 4, a, 0.3 * a);
  const PowerCells pc = power_cells(p.centers, p.radii, FlowBox{p.period_x, p.period_z, 4 * a});
  for (std::size_t i = 0; i < p.size(); ++i)
    ASSERT_NEAR(pc.volume[i], a * a * a, 1e-10 * a * a * a) << "bisector cells of equal spheres, sphere " << i;
}

TEST(PowerCells, CellsTileThePeriodicBox) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Packing p = testing::fcc_packing(5, 4, 3, kD, 1.04, 0.08, seed);
    const PowerCells pc = power_cells(p.centers, p.radii, FlowBox{p.period_x, p.period_z, 0.0});
    const double sum = std::accumulate(pc.volume.begin(), pc.volume.end(), 0.0);
    const double box = p.period_x * p.period_z * pc.top;
    EXPECT_NEAR(sum, box, 1e-11 * box) << "sum of power cells = l s top (seed " << seed << ")";
    EXPECT_EQ(pc.skipped, 0u) << "no tetrahedron spans bottom to top";
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double r = p.radii[i];
      ASSERT_GT(pc.volume[i], 4.0 / 3.0 * kPi * r * r * r) << "a cell holds its (non-overlapping) sphere, " << i;
    }
  }
}

TEST(PowerCells, WalledBoxesClipTheCellsAtTheWalls) {
  // the lattice between walls on x, on z and on both: the walls are the cubes' faces
  const double a = kD;
  const Packing p = cubic_lattice(5, 4, 4, a, 0.5 * a);
  for (const auto& [px, pz] : {std::pair{false, true}, {true, false}, {false, false}}) {
    const PowerCells pc = power_cells(p.centers, p.radii, FlowBox{p.period_x, p.period_z, 0.0, px, pz});
    for (std::size_t i = 0; i < p.size(); ++i)
      ASSERT_NEAR(pc.volume[i], a * a * a, 1e-10 * a * a * a)
          << "cube cell between walls (periodic x " << px << ", z " << pz << "), sphere " << i;
  }
  // a jittered polydisperse layer between walls on both axes tiles the walled box
  const Packing q = testing::fcc_packing(4, 4, 3, kD, 1.04, 0.05, 9);
  const PowerCells pc = power_cells(q.centers, q.radii, FlowBox{q.period_x, q.period_z, 0.0, false, false});
  const double sum = std::accumulate(pc.volume.begin(), pc.volume.end(), 0.0);
  const double box = q.period_x * q.period_z * pc.top;
  EXPECT_NEAR(sum, box, 1e-11 * box) << "sum of power cells = l s top between walls";
  EXPECT_EQ(pc.skipped, 0u) << "no tetrahedron with two facing walls";
}

TEST(PowerCells, SettledPackingTilesTheBox) {
  const auto p = io::read_packing(std::filesystem::path(FLUIDIZE_SOURCE_DIR) / "studies/inject/smoke_packing.csv");
  const PowerCells pc = power_cells(p.centers, p.radii, FlowBox{p.period_x, p.period_z, 0.0});
  const double sum = std::accumulate(pc.volume.begin(), pc.volume.end(), 0.0);
  const double box = p.period_x * p.period_z * pc.top;
  EXPECT_NEAR(sum, box, 1e-11 * box) << "sum of power cells = l s top on a settled layer";
  EXPECT_EQ(pc.hidden, 0u) << "no hidden sphere";
  // a centroid-weighted sum: the first moment of the cells is that of the box (l s top^2 / 2 in y)
  double my = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) my += pc.volume[i] * pc.centroid[i].y;
  EXPECT_NEAR(my, 0.5 * box * pc.top, 1e-10 * box * pc.top) << "first moment in y of the tiling = l s top^2/2";
}

TEST(PowerCells, AgreeWithPointClassification) {
  // Independent check: classify the centres of a fine grid of sub-cubes by least power over the
  // spheres and their periodic images (clipped to 0 <= y <= top), then compare volumes.
  Rng rng(11);
  Packing p = testing::fcc_packing(3, 3, 3, kD, 1.10, 0.12, 5);
  for (double& r : p.radii) r *= rng.uniform(0.6, 1.0);  // polydisperse: power != distance
  const double top = 0.0;
  const PowerCells pc = power_cells(p.centers, p.radii, FlowBox{p.period_x, p.period_z, top});
  const int nx = 90, ny = 90, nz = 90;
  const double hx = p.period_x / nx, hy = pc.top / ny, hz = p.period_z / nz;
  std::vector<double> count(p.size(), 0.0);
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) {
        const Vec3 x{(i + 0.5) * hx, (j + 0.5) * hy, (k + 0.5) * hz};
        double best = 1e300;
        std::size_t arg = 0;
        for (std::size_t s = 0; s < p.size(); ++s) {
          double dx = x.x - p.centers[s].x, dz = x.z - p.centers[s].z;
          dx -= p.period_x * std::round(dx / p.period_x);
          dz -= p.period_z * std::round(dz / p.period_z);
          const double dy = x.y - p.centers[s].y;
          const double pw = dx * dx + dy * dy + dz * dz - p.radii[s] * p.radii[s];
          if (pw < best) { best = pw; arg = s; }
        }
        count[arg] += hx * hy * hz;
      }
  double worst = 0.0;
  for (std::size_t s = 0; s < p.size(); ++s) worst = std::max(worst, std::abs(count[s] - pc.volume[s]) / pc.volume[s]);
  // The count converges to the cells: largest relative difference 3.3e-2, 8.7e-3, 3.0e-3 with
  // 45, 90, 180 points per axis (measured); a wrong face or sign would leave an O(1) error.
  EXPECT_LT(worst, 0.015) << "power cell volumes = least-power point count (largest relative difference)";
}

}  // namespace
}  // namespace fluidize::pfv
