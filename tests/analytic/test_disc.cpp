// 3D disc orifice in a walled box.
#include <gtest/gtest.h>

#include <cmath>

#include "analytic/disc.hpp"
#include "core/constants.hpp"
#include "core/error.hpp"

using namespace fluidize;
using namespace fluidize::analytic;

TEST(Disc, DerivedConstants) {
  const DiscModel m{DiscSetup{}};
  const auto& s = m.setup();
  EXPECT_NEAR(s.kappa0, std::pow(0.365, 3) / (180 * 0.635 * 0.635), 1e-15) << "Kozeny-Carman kappa0";
  EXPECT_NEAR(s.K, s.kappa0 * 0.005 * 0.005 / 0.0183, 1e-18) << "K = kappa0 D^2 / mu";
  EXPECT_NEAR(s.sigma0, 0.635 * (2230 - 850) * kGravity * 0.12, 1e-9) << "sigma'_0 = (1-n)(rho_s - rho_f) g H";
}

TEST(Disc, AxisSplitEqualsDirectSeries) {
  // For y > 0 the plain double cosine series converges exponentially: compare it (just off the
  // axis) with the spectrally split axis sum.
  const DiscModel m{DiscSetup{}};
  for (double y : {0.004, 0.02, 0.08}) {
    const double direct = m.pressure(1.0, 0.1 + 1e-10, y, 0.04);
    EXPECT_NEAR(m.axis_unit(y), direct, 1e-8 * direct) << "split axis sum = double cosine series, y=" << y;
  }
}

TEST(Disc, NearFieldIsHalfSpaceDisc) {
  // Near the orifice the walls and the free surface add a smooth field: differences along the
  // axis approach those of the half-space disc (w/K)(sqrt(R^2 + y^2) - y), here in a big box.
  DiscSetup s;
  s.L = 2.0;
  s.S = 2.0;
  s.H = 2.0;
  s.d = 0.02;
  const DiscModel m{s};
  const double R = 0.01, w = 1.0 / (kPi * R * R), K = m.setup().K;
  auto hs = [&](double y) { return w / K * (std::hypot(R, y) - y); };
  const double d_model = m.axis_unit(0.0) - m.axis_unit(0.01);
  const double d_hs = hs(0.0) - hs(0.01);
  EXPECT_NEAR(d_model, d_hs, 2e-3 * d_hs) << "near field of a uniform-flux disc on a no-flux wall";
}

TEST(Disc, MassConservationThroughTop) {
  // Integrate -K dp/dy over the top face: equals Q.
  const DiscModel m{DiscSetup{}};
  const auto& s = m.setup();
  const int nx = 40, nz = 16;
  const double h = 1e-4, Q = 1e-5;
  double flux = 0.0;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < nz; ++j) {
      const double x = (i + 0.5) * s.L / nx, z = (j + 0.5) * s.S / nz;
      const double dpdy = (m.pressure(Q, x, s.H + h, z) - m.pressure(Q, x, s.H - h, z)) / (2 * h);
      flux += -s.K * dpdy * (s.L / nx) * (s.S / nz);
    }
  EXPECT_NEAR(flux, Q, 1e-6 * Q) << "flux through the free surface = Q";
}

TEST(Disc, ThresholdsConsistent) {
  const DiscModel m{DiscSetup{}};
  const auto t = m.thresholds();
  EXPECT_LT(t.cavity_Q, t.chimney_Q) << "cavity before chimney";
  const auto& s = m.setup();
  EXPECT_NEAR(s.sigma0 * (t.cavity_y / s.H - 1.0) + t.cavity_Q * m.axis_unit(t.cavity_y), 0.0, 1e-8 * s.sigma0)
      << "sigma' = 0 at the onset point";
  EXPECT_GT(m.cavity_height(1.05 * t.cavity_Q), 0.0) << "cavity above onset";
  EXPECT_EQ(m.cavity_height(0.95 * t.cavity_Q), 0.0) << "static below onset";
  EXPECT_EQ(m.cavity_height(1.001 * t.chimney_Q), s.H) << "chimney reaches the surface";
}

TEST(Disc, ThresholdsDoNotDependOnTheRoundingOfTheTopHeight) {
  // H = 0.10935048919953894: H * 200 / 200 is one ulp below H; the surface point must still take
  // the limit of the criterion there (it once gave a cavity onset at Q = 4.4e-7 m^3/s at y = H)
  DiscSetup s;
  s.D = 0.02;
  s.porosity = 0.423;
  s.kappa0 = 0.00106861;
  s.H = 0.10935048919953894;
  const DiscThresholds t = DiscModel{s}.thresholds();
  s.H = 0.109;
  const DiscThresholds t1 = DiscModel{s}.thresholds();
  EXPECT_EQ(t.cavity_y, 0.0) << "the cavity starts at the orifice";
  EXPECT_NEAR(t.cavity_Q, t1.cavity_Q, 0.01 * t1.cavity_Q)
      << "cavity onset continuous in H (H = 0.10935 vs 0.109)";
}

TEST(Disc, BadInput) {
  DiscSetup s;
  s.d = 0.1;  // wider than the depth 0.08
  EXPECT_THROW(DiscModel{s}, InputError);
  s = DiscSetup{};
  s.porosity = 1.2;
  EXPECT_THROW(DiscModel{s}, InputError);
}
