// Verification of the PFV model against the closed-form band solution (analytic module): a frozen
// packing, a band injection a* = 0.1 through the bottom, p = 0 at the top. The analytic field is
// evaluated with the packing's own K (from a uniform-flux run of the same packing), so the
// comparison tests the PFV solution itself (the paper's figures 13 and 14).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "analytic/band.hpp"
#include "measure/band_compare.hpp"
#include "pfv/flow.hpp"
#include "tests/pfv/packings.hpp"

namespace fluidize::pfv {
namespace {

TEST(PfvVerification, BandInjectionMatchesAnalyticAwayFromInlet) {
  constexpr double d = 0.0166;
  // 21 x 12 x 4 FCC cells: l = 32 D, H = 19 D, s = 6.4 D (the paper's aspect H/l = 0.6)
  const Packing p = testing::fcc_packing(21, 12, 4, d, 1.06, 0.01, 5);
  const FlowParams params;
  const auto perm = measure_permeability(p.centers, p.radii, p.period_x, p.period_z, params);

  FlowSolver flow(params);
  flow.remesh(p.centers, p.radii, {p.period_x, p.period_z, 0.0});
  const double a_star = 0.1, x0 = 0.5 * p.period_x, flux = 1e-5;
  flow.set_injection({Aperture::band, x0, 0.0, a_star * p.period_x, flux});
  flow.solve();
  const double h = flow.top();
  const double q = flux / p.period_z;  // discharge per unit depth [m^2/s]
  const analytic::Band band = analytic::make_band(a_star, h / p.period_x, 1.0);
  const double scale = q / perm.K;  // p = (q / K) * (p*/q*_k)

  // volume-weighted bin averages of the PFV and analytic pressures over the same pores
  const PoreNetwork net = flow.network();
  constexpr int nbx = 16, nby = 8;
  const measure::BandBins bins = measure::bin_band_comparison(
      net.pore_center, net.pore_volume, net.pore_pressure, net.pore_kind, x0, p.period_x, h, scale,
      band, nbx, nby);
  double worst = 0.0;
  int checked = 0;
  for (int by = 0; by < nby - 2; ++by) {  // below y* = 0.75 (p -> 0 at the top)
    for (int bx = 0; bx < nbx; ++bx) {
      const double xc = (bx + 0.5) / nbx - 0.5;
      if (std::abs(xc) < 0.15 && by < 2) continue;  // the inlet region
      const auto b = bins.index(bx, by);
      ASSERT_GT(bins.volume[b], 0.0) << "every bin holds pores";
      const double err = std::abs(bins.p_numeric[b] - bins.p_analytic[b]) / bins.p_analytic[b];
      worst = std::max(worst, err);
      ++checked;
    }
  }
  EXPECT_GT(checked, 80) << "bins compared";
  EXPECT_LT(worst, 0.10) << "PFV vs analytic band solution p = (q/K) p*(x*, y*; a* = 0.1): "
                            "relative error of bin averages away from the inlet";
  // inlet pressure within 10 % of the analytic flux-weighted mean
  const double p_in = scale * analytic::band_inlet_pressure(band);
  EXPECT_NEAR(flow.inlet_pressure(), p_in, 0.10 * p_in)
      << "inlet pressure vs analytic flux-weighted mean over the band";
}

}  // namespace
}  // namespace fluidize::pfv
