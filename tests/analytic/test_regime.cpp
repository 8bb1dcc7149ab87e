// Thresholds, cavity height and the regime diagram.
#include <gtest/gtest.h>

#include <cmath>

#include "analytic/band.hpp"
#include "analytic/regime.hpp"

using namespace fluidize::analytic;

TEST(Regime, KozenyCarman) {
  const double n = 0.365;
  EXPECT_NEAR(kozeny_carman_kappa0(n), n * n * n / (180.0 * (1 - n) * (1 - n)), 1e-18) << "n^3/(180(1-n)^2)";
}

TEST(Regime, ThresholdsAreWhereSigmaVanishes) {
  for (double a : {0.05, 0.1, 0.5, 0.9}) {
    const BandThresholds t = band_thresholds(a, 0.6);
    ASSERT_LT(t.cavity_qk, t.chimney_qk) << "cavity before chimney, a*=" << a;
    // At the cavity onset the maximum of sigma'* over a grid is 0 (to the grid), above it > 0.
    auto max_sigma = [&](double qk) {
      const Band b = make_band(a, 0.6, qk);
      std::vector<double> xs, ys;
      for (int i = 0; i <= 40; ++i) xs.push_back(-0.5 + i / 40.0);
      for (int j = 0; j < 100; ++j) ys.push_back(j / 100.0);
      const auto p = band_pressure_grid(b, xs, ys);
      double m = -1e9;
      for (std::size_t j = 0; j < ys.size(); ++j)
        for (std::size_t i = 0; i < xs.size(); ++i) m = std::max(m, ys[j] - 1.0 + p[j * xs.size() + i]);
      return m;
    };
    EXPECT_LE(max_sigma(t.cavity_qk * (1 - 1e-9)), 1e-9) << "no fluidized point below cavity onset, a*=" << a;
    EXPECT_NEAR(band_sigma(make_band(a, 0.6, t.cavity_qk), 0.0, t.cavity_y), 0.0, 1e-10)
        << "sigma'* = 0 at the onset point";
    EXPECT_GT(band_cavity_height(make_band(a, 0.6, t.cavity_qk * 1.01)), 0.0) << "cavity just above onset";
    EXPECT_LT(band_cavity_height(make_band(a, 0.6, t.chimney_qk * 0.999)), 1.0) << "no chimney just below";
    EXPECT_EQ(band_cavity_height(make_band(a, 0.6, t.chimney_qk * 1.001)), 1.0) << "chimney above threshold";
  }
}

TEST(Regime, HomogeneousLimit) {
  // a* = 1: sigma'* = (y*-1)(1 - q*_k H/l): everything fluidizes at q*_k = l/H.
  const BandThresholds t = band_thresholds(1.0, 0.6);
  EXPECT_NEAR(t.cavity_qk, 1.0 / 0.6, 1e-9) << "homogeneous fluidization q*_k = l/H";
  EXPECT_NEAR(t.chimney_qk, 1.0 / 0.6, 1e-9) << "homogeneous fluidization q*_k = l/H";
}

TEST(Regime, CavityHeightMonotone) {
  const BandThresholds t = band_thresholds(0.1, 0.6);
  double prev = -1.0;
  for (int i = 0; i <= 20; ++i) {
    const double q = t.cavity_qk + (t.chimney_qk - t.cavity_qk) * i / 20.0;
    const double h = band_cavity_height(make_band(0.1, 0.6, q));
    EXPECT_GE(h, prev) << "Hc/H grows with q*_k";
    prev = h;
  }
  EXPECT_EQ(band_cavity_height(make_band(0.1, 0.6, 0.5 * t.cavity_qk)), 0.0) << "static below onset";
}

TEST(Regime, DiagramOrdering) {
  const auto a = diagram_apertures(12);
  EXPECT_NEAR(a.front(), 0.02, 1e-15) << "first aperture";
  EXPECT_EQ(a.back(), 1.0) << "last aperture";
  const auto rows = regime_diagram(a, 0.6);
  for (std::size_t i = 1; i < rows.size(); ++i)
    EXPECT_GT(rows[i].cavity_qk, rows[i - 1].cavity_qk) << "wider aperture needs more flux to fluidize";
  // a* -> 0: the inlet pressure diverges like (1/pi) ln(1/a*), so the onset flux tends to 0.
  const double p4 = band_pressure(make_band(1e-4, 0.6, 1.0), 0.0, 0.0, Method::images);
  const double p6 = band_pressure(make_band(1e-6, 0.6, 1.0), 0.0, 0.0, Method::images);
  EXPECT_NEAR(p6 - p4, std::log(100.0) / 3.14159265358979323846, 1e-6) << "inlet p* ~ (q*_k/pi) ln(1/a*)";
  EXPECT_LT(band_thresholds(1e-6, 0.6).cavity_qk, band_thresholds(1e-4, 0.6).cavity_qk) << "onset -> 0 as a* -> 0";
}
