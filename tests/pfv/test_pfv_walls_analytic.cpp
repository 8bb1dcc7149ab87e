// Verification of the walled pore model against closed forms, on a frozen layer deposited in a
// walled box (studies/data/walled_1000.csv, made by studies/deposit/walled_1000.toml):
//  * the 3D Darcy field of a disc orifice in the walled box (analytic::DiscModel) with the
//    packing's own K from a uniform-flux run in the same box: the axis pressure away from the
//    orifice;
//  * the uniform-flux K of the walled box against the periodic layer deposited the same way
//    (studies/data/periodic_1000.csv).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "analytic/disc.hpp"
#include "io/packing_file.hpp"
#include "measure/bed.hpp"
#include "pfv/flow.hpp"

namespace fluidize::pfv {
namespace {

Packing load(const std::string& name) {
  return io::read_packing(std::string(FLUIDIZE_SOURCE_DIR) + "/studies/data/" + name);
}

FlowBox box_of(const Packing& p) { return {p.period_x, p.period_z, 0.0, p.periodic_x, p.periodic_z}; }

TEST(PfvWallsVerification, DiscOrificeMatchesTheWalledAnalyticModelAwayFromTheOrifice) {
  const Packing p = load("walled_1000.csv");
  ASSERT_FALSE(p.periodic_x || p.periodic_z) << "the packing file names its walls (walls=xz)";
  const FlowParams params;
  // the packing's own conductivity and equivalent homogeneous height, from a uniform flux
  // through the whole bottom of the same walled box (K_bulk = q / |dp/dy| of the linear fit of
  // p(y) over 0.2-0.7 H, and the height where that line reaches p = 0: see PermeabilityResult)
  const PermeabilityResult perm = measure_permeability(p.centers, p.radii, box_of(p), params);
  ASSERT_GT(perm.K_bulk, 0.0) << "bulk fit of the uniform-flux pressure";
  const double D = measure::mean_diameter(p.radii);

  FlowSolver flow(params);
  flow.remesh(p.centers, p.radii, box_of(p));
  EXPECT_TRUE(flow.triangulation_valid()) << "CGAL is_valid() on the deposited walled layer";
  const double box = p.period_x * p.period_z * flow.top();
  EXPECT_NEAR(flow.total_volume(), box, 1e-9 * box) << "pores tile the walled box l * s * H";
  const double d = 3.0 * D, Q = 1e-5;
  const double xc = 0.5 * p.period_x, zc = 0.5 * p.period_z;
  flow.set_injection({Aperture::disc, xc, zc, d, Q});
  flow.solve();
  const MassBalance mb = flow.mass_balance();
  EXPECT_NEAR(mb.outflow_top, Q, 1e-10 * Q) << "steady disc injection: top outflow = Q";

  analytic::DiscSetup s;
  s.L = p.period_x;
  s.S = p.period_z;
  s.H = perm.height_equivalent;
  s.d = d;
  s.D = D;
  s.mu = params.viscosity;
  s.porosity = perm.porosity;
  s.kappa0 = perm.K_bulk * params.viscosity / (D * D);
  const analytic::DiscModel model(s);

  // volume-weighted means over the pores within one D of the axis, in slices one D thick, of the
  // PFV pressure and of the analytic pressure at the same pore centres
  const PoreNetwork net = flow.network();
  const int nb = static_cast<int>(std::ceil(s.H / D));
  std::vector<double> vol(static_cast<std::size_t>(nb), 0.0), pn(vol), pa(vol);
  for (std::size_t c = 0; c < net.pore_center.size(); ++c) {
    const Vec3& x = net.pore_center[c];
    if (std::hypot(x.x - xc, x.z - zc) > D || net.pore_kind[c] == 2 || x.y < 2.0 * D || x.y >= s.H) continue;
    const auto b = static_cast<std::size_t>(std::min(nb - 1, static_cast<int>(x.y / D)));
    if (static_cast<double>(b + 1) * D > s.H - 1.5 * D) continue;  // only the slices compared below
    const double w = net.pore_volume[c];
    vol[b] += w;
    pn[b] += w * net.pore_pressure[c];
    pa[b] += w * model.pressure(Q, x.x, x.y, x.z);
  }
  double worst = 0.0;
  int compared = 0;
  for (int b = 0; b < nb; ++b) {
    const auto ub = static_cast<std::size_t>(b);
    const double y0 = b * D, y1 = (b + 1) * D;
    if (y0 < 2.0 * D || y1 > s.H - 1.5 * D) continue;  // away from the orifice and the free top
    ASSERT_GT(vol[ub], 0.0) << "pores in the slice " << y0 / D << "-" << y1 / D << " D";
    const double err = std::abs(pn[ub] / pa[ub] - 1.0);
    fmt::print("slice {:.0f}-{:.0f} D: PFV {:.4g} Pa, analytic {:.4g} Pa, error {:+.3f}\n", y0 / D, y1 / D,
               pn[ub] / vol[ub], pa[ub] / vol[ub], pn[ub] / pa[ub] - 1.0);
    worst = std::max(worst, err);
    ++compared;
  }
  EXPECT_GE(compared, 4) << "slices compared between 2 D and H - 1.5 D";
  EXPECT_LT(worst, 0.10) << "PFV vs analytic disc field in the walled box (double cosine series, "
                            "analytic::DiscModel with the packing's K): relative error of the "
                            "near-axis slice means for 2 D < y < H - 1.5 D";
}

TEST(PfvWallsVerification, UniformFluxKOfTheWalledBoxAgainstThePeriodicLayer) {
  // the same deposition in the same box, with walls and periodic: the walled layer has looser
  // layers against its walls, which carry more of the flux
  const FlowParams params;
  const Packing w = load("walled_1000.csv");
  const Packing p = load("periodic_1000.csv");
  ASSERT_TRUE(p.periodic_x && p.periodic_z) << "the periodic twin";
  const PermeabilityResult kw = measure_permeability(w.centers, w.radii, box_of(w), params);
  const PermeabilityResult kp = measure_permeability(p.centers, p.radii, box_of(p), params);
  fmt::print("walled K {:.4g} K_bulk {:.4g} n {:.4f}; periodic K {:.4g} K_bulk {:.4g} n {:.4f}\n", kw.K,
             kw.K_bulk, kw.porosity, kp.K, kp.K_bulk, kp.porosity);
  EXPECT_GT(kw.porosity, kp.porosity) << "the wall layers are looser: higher pore porosity";
  EXPECT_GE(kw.K, kp.K) << "uniform-flux K of the walled box >= the periodic layer's";
  EXPECT_LT(kw.K, 1.15 * kp.K) << "uniform-flux K of the walled box within 15 % of the periodic "
                                  "layer deposited the same way (measured: +5.6 %)";
  EXPECT_LT(std::abs(kw.K_bulk / kp.K_bulk - 1.0), 0.15)
      << "bulk K (fit of p(y) over 0.2-0.7 H) within 15 % of the periodic layer's";

  // the share of the drag taken by the lateral walls under the uniform flux
  FlowSolver flow(params);
  flow.remesh(w.centers, w.radii, box_of(w));
  flow.set_injection({Aperture::uniform, 0, 0, 0, 1e-3 * w.period_x * w.period_z});
  flow.solve();
  flow.compute_forces();
  double spheres = 0, lateral = 0;
  for (const Vec3& f : flow.forces()) spheres += f.y;
  for (Wall x : {Wall::x0, Wall::x1, Wall::z0, Wall::z1}) lateral += flow.wall_force(x).y;
  const double bottom = -flow.bottom_wall_force().y;
  fmt::print("uniform flux: bottom push {:.4g} N, spheres {:.4g} N, lateral walls {:.4g} N ({:.2f} %)\n",
             bottom, spheres, lateral, 100 * lateral / bottom);
  EXPECT_NEAR(spheres + lateral, bottom, 1e-9 * bottom)
      << "vertical momentum: spheres + lateral walls' drag = pressure on the bottom";
  EXPECT_GT(lateral, 0.0) << "the upward flow drags the lateral walls up";
}

}  // namespace
}  // namespace fluidize::pfv
