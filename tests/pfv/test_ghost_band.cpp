// The ghost band of the periodic triangulation (docs/pfv.md, "Ghost band"): the triangulation
// widens the band slab by slab until every base pore's orthosphere lies inside the ghosts, so the
// pore network of the base pores does not depend on the band it starts from. Checked on the
// paper layer (studies/data/deposit_5000.csv, periodic in x and z) and on the walled 1000-sphere
// layer made periodic in x (walls at z = 0 and s): a narrow start (1 diameter, which has to be
// widened), the default (2.5) and a wide band (6 diameters) give the same pores, volumes,
// conductances, pressures and permeability, to round-off.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/pore_network.hpp"
#include "io/packing_file.hpp"
#include "pfv/flow.hpp"
#include "pfv/tessellation.hpp"

namespace fluidize::pfv {
namespace {

Packing load(const std::string& name) {
  return io::read_packing(std::string(FLUIDIZE_SOURCE_DIR) + "/studies/data/" + name);
}

struct BandRun {
  PoreNetwork net;
  double K = 0.0;
  std::size_t pores = 0, throats = 0;
};

BandRun run(const Packing& p, const FlowBox& box, double band) {
  FlowParams params;
  params.ghost_band = band;
  FlowSolver flow(params);
  flow.remesh(p.centers, p.radii, box);
  BandRun r;
  r.K = measure_permeability(flow, p.radii, box.period_x, box.period_z).K;
  r.net = flow.network();
  r.pores = flow.pores();
  r.throats = flow.throats();
  return r;
}

/// Index in `b` of every pore of `a`, matched by pore centre (the base copy of a pore is the same
/// for every band, so its centre is the same to round-off); -1 when none or two lie within `tol`.
std::vector<int> match(const PoreNetwork& a, const PoreNetwork& b, double tol) {
  const double cell = 1e3 * tol;
  auto bin = [&](const Vec3& c, int dx, int dy, int dz) {
    const auto ix = static_cast<std::int64_t>(std::floor(c.x / cell)) + dx;
    const auto iy = static_cast<std::int64_t>(std::floor(c.y / cell)) + dy;
    const auto iz = static_cast<std::int64_t>(std::floor(c.z / cell)) + dz;
    return (ix * 73856093) ^ (iy * 19349663) ^ (iz * 83492791);
  };
  std::unordered_multimap<std::int64_t, int> grid;
  for (std::size_t j = 0; j < b.pore_center.size(); ++j) grid.emplace(bin(b.pore_center[j], 0, 0, 0), static_cast<int>(j));
  std::vector<int> m(a.pore_center.size(), -1);
  for (std::size_t i = 0; i < a.pore_center.size(); ++i) {
    const Vec3& c = a.pore_center[i];
    int found = -1, count = 0;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto [lo, hi] = grid.equal_range(bin(c, dx, dy, dz));
          for (auto it = lo; it != hi; ++it)
            if (norm(b.pore_center[static_cast<std::size_t>(it->second)] - c) < tol && it->second != found) {
              found = it->second;
              ++count;
            }
        }
    m[i] = count == 1 ? found : -1;
  }
  return m;
}

/// The networks of `narrow` and `wide` agree pore by pore and throat by throat: volumes and
/// conductances to 1e-11 relative, pressures to 1e-8 of the largest, K to 1e-8 relative
/// (different triangulations order the pores differently, so the sums and the factorization
/// round differently; nothing else may differ).
void expect_same(const BandRun& narrow, const BandRun& wide, double d, const std::string& what) {
  ASSERT_EQ(narrow.pores, wide.pores) << what << ": same number of base pores";
  ASSERT_EQ(narrow.throats, wide.throats) << what << ": same number of throats";
  const PoreNetwork& a = narrow.net;
  const PoreNetwork& b = wide.net;
  const std::vector<int> m = match(a, b, 1e-9 * d);
  double pmax = 0.0;
  for (double p : b.pore_pressure) pmax = std::max(pmax, std::abs(p));
  ASSERT_GT(pmax, 0.0) << what << ": the permeability solve gave a pressure field";
  int unmatched = 0, volume_off = 0, kind_off = 0, pressure_off = 0;
  for (std::size_t i = 0; i < m.size(); ++i) {
    if (m[i] < 0) { ++unmatched; continue; }
    const auto j = static_cast<std::size_t>(m[i]);
    if (std::abs(a.pore_volume[i] - b.pore_volume[j]) > 1e-11 * b.pore_volume[j] ||
        std::abs(a.pore_fluid_volume[i] - b.pore_fluid_volume[j]) > 1e-11 * b.pore_volume[j])
      ++volume_off;
    if (a.pore_kind[i] != b.pore_kind[j]) ++kind_off;
    if (std::abs(a.pore_pressure[i] - b.pore_pressure[j]) > 1e-8 * pmax) ++pressure_off;
  }
  EXPECT_EQ(unmatched, 0) << what << ": every base pore has one pore of the wide band at its centre (within 1e-9 D)";
  EXPECT_EQ(volume_off, 0) << what << ": pore and fluid volumes equal to 1e-11 relative";
  EXPECT_EQ(kind_off, 0) << what << ": same pore kinds (interior, bottom, top)";
  EXPECT_EQ(pressure_off, 0) << what << ": pressures of the uniform-flux solve equal to 1e-8 of the largest";
  // throats as (pore of the wide mesh, pore of the wide mesh) -> conductances
  std::map<std::pair<int, int>, std::vector<double>> gw, gn;
  for (std::size_t t = 0; t < b.throat_pores.size(); ++t) {
    const auto [i, j] = b.throat_pores[t];
    gw[{std::min(i, j), std::max(i, j)}].push_back(b.throat_conductance[t]);
  }
  for (std::size_t t = 0; t < a.throat_pores.size(); ++t) {
    const int i = m[static_cast<std::size_t>(a.throat_pores[t][0])];
    const int j = m[static_cast<std::size_t>(a.throat_pores[t][1])];
    gn[{std::min(i, j), std::max(i, j)}].push_back(a.throat_conductance[t]);
  }
  int throat_off = 0;
  for (auto& [key, g] : gn) {
    auto it = gw.find(key);
    if (it == gw.end() || it->second.size() != g.size()) { ++throat_off; continue; }
    std::sort(g.begin(), g.end());
    std::sort(it->second.begin(), it->second.end());
    for (std::size_t k = 0; k < g.size(); ++k)
      if (std::abs(g[k] - it->second[k]) > 1e-11 * it->second[k]) ++throat_off;
  }
  EXPECT_EQ(throat_off, 0) << what << ": the same throats between the same pores, conductances equal to 1e-11 relative";
  EXPECT_NEAR(narrow.K, wide.K, 1e-8 * wide.K) << what << ": permeability K equal to 1e-8 relative";
}

TEST(PfvGhostBand, PaperLayerNetworkDoesNotDependOnTheBand) {
  const Packing p = load("deposit_5000.csv");
  const FlowBox box{p.period_x, p.period_z, 0.0, true, true};
  double d = 0.0;
  for (double r : p.radii) d = std::max(d, 2 * r);
  const BandRun wide = run(p, box, 6.0);
  expect_same(run(p, box, 1.0), wide, d, "deposit_5000, band from 1 D vs 6 D");
  expect_same(run(p, box, FlowParams{}.ghost_band), wide, d, "deposit_5000, default band vs 6 D");
  // the power cells come from the same triangulation: the 1 D start is widened (more than one
  // insertion) and gives the cells of the 6 D band
  const PowerCells narrow_cells = power_cells(p.centers, p.radii, box, 1.0);
  const PowerCells wide_cells = power_cells(p.centers, p.radii, box, 6.0);
  EXPECT_GT(narrow_cells.ghost_passes, 1) << "1 D is too narrow for some pores of this layer: widened";
  EXPECT_GT(narrow_cells.ghost_band_max, 1.0) << "1 D is too narrow for some pores of this layer: widened";
  EXPECT_LT(narrow_cells.points, wide_cells.points) << "the widened profile holds fewer points than 6 D";
  double vmax = 0.0;
  for (double v : wide_cells.volume) vmax = std::max(vmax, v);
  for (std::size_t i = 0; i < p.size(); ++i)
    ASSERT_NEAR(narrow_cells.volume[i], wide_cells.volume[i], 1e-11 * vmax)
        << "power cell " << i << " of the widened 1 D band = that of 6 D, to 1e-11 of the largest";
}

TEST(PfvGhostBand, PeriodicAndWalledAxisNetworkDoesNotDependOnTheBand) {
  // walled_1000 has its centres strictly between walls on both axes; taken periodic in x it is a
  // layer with a seam of wider pores at x = 0 (the grains there were laid against a wall)
  const Packing p = load("walled_1000.csv");
  const FlowBox box{p.period_x, p.period_z, 0.0, true, false};
  double d = 0.0;
  for (double r : p.radii) d = std::max(d, 2 * r);
  const BandRun wide = run(p, box, 6.0);
  expect_same(run(p, box, 1.0), wide, d, "walled_1000 periodic in x, walls in z, band from 1 D vs 6 D");
  expect_same(run(p, box, FlowParams{}.ghost_band), wide, d, "walled_1000 periodic in x, walls in z, default band vs 6 D");
}

}  // namespace
}  // namespace fluidize::pfv
