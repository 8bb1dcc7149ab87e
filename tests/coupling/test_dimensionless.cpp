#include <gtest/gtest.h>

#include <vector>

#include "core/constants.hpp"
#include "coupling/dimensionless.hpp"

using namespace fluidize;
using namespace fluidize::coupling;

TEST(Dimensionless, Sigma0TwoFormsAgree) {
  // A bed of N spheres in l x s: solid volume per unit area (1 - n) H = sum V / (l s).
  const double l = 0.5312, s = 0.1162, r = 0.0083;
  std::vector<double> radii(5000, r);
  const double vs = 5000 * 4.0 / 3.0 * kPi * r * r * r;
  const double H = 0.3154, n = 1.0 - vs / (l * s * H);
  EXPECT_NEAR(sigma0_from_weight(radii, 2230, 850, l, s), sigma0(n, 2230, 850, H), 1e-9)
      << "sigma'0 = (1-n)(rho_s-rho_f) g H = buoyant weight / area";
  EXPECT_NEAR(sigma0(0.36, 2230, 850, 19 * 0.0166), 0.64 * 1380 * kGravity * 19 * 0.0166, 1e-9)
      << "sigma'0 = (1-n)(rho_s-rho_f) g H";
}

TEST(Dimensionless, FluxRoundTripAndDefinitions) {
  Scales sc{2700.0, 0.0166, 0.0183, 0.1162};
  const double qs = 1.16e-3;
  const double Q = sc.flux(qs);
  EXPECT_NEAR(Q, qs * 0.0166 * 0.0166 * 2700.0 / 0.0183 * 0.1162, 1e-15) << "Q = q* D^2 sigma'0 / mu * s";
  EXPECT_NEAR(sc.q_star(Q), qs, 1e-15) << "q* = (Q/s) mu / (D^2 sigma'0)";
  EXPECT_DOUBLE_EQ(sc.p_star(2970.0), 1.1) << "p* = P / sigma'0";
  const double n = 0.365;
  const double kappa0 = n * n * n / (180 * (1 - n) * (1 - n));
  EXPECT_NEAR(kozeny_carman_kappa0(n), kappa0, 1e-15) << "Kozeny-Carman kappa0 = n^3 / (180 (1-n)^2)";
  const double K = kappa0 * 0.0166 * 0.0166 / 0.0183;
  EXPECT_NEAR(sc.qk_star(Q, n), (Q / 0.1162) / (K * 2700.0), 1e-12) << "q*_k = q / (K sigma'0)";
  EXPECT_ANY_THROW(kozeny_carman_kappa0(1.0)) << "porosity 1 out of (0, 1)";
  EXPECT_THROW((Scales{0.0, 1, 1, 1}.check()), std::invalid_argument);
}
