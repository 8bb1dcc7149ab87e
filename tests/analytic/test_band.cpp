// Band-aperture pressure: two independent evaluations, mass conservation, limits, symmetry.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "analytic/band.hpp"
#include "analytic/special.hpp"
#include "core/constants.hpp"
#include "core/error.hpp"

using namespace fluidize;
using namespace fluidize::analytic;

TEST(Dilogarithm, KnownValues) {
  EXPECT_NEAR(li2({-1.0, 0.0}).real(), -kPi * kPi / 12.0, 1e-15) << "Li2(-1) = -pi^2/12";
  EXPECT_NEAR(li2({0.5, 0.0}).real(), kPi * kPi / 12.0 - 0.5 * std::log(2.0) * std::log(2.0), 1e-15)
      << "Li2(1/2) = pi^2/12 - ln^2(2)/2";
  EXPECT_NEAR(im_li2(std::polar(1.0, kPi / 2)), 0.91596559417721901505, 1e-15) << "Cl2(pi/2) = Catalan's G";
  EXPECT_NEAR(li2({1.0, 0.0}).real(), kPi * kPi / 6.0, 1e-15) << "Li2(1) = pi^2/6";
  // Series against the Bernoulli/reflection path near the switch radius.
  const std::complex<double> z = std::polar(0.36, 1.1);
  std::complex<double> s = 0.0, t = z;
  for (int k = 1; k < 200; ++k, t *= z) s += t / static_cast<double>(k * k);
  EXPECT_NEAR(std::abs(li2(z) - s), 0.0, 1e-15) << "Li2 power series sum z^k/k^2";
}

TEST(Dilogarithm, RealArithmeticPathMatchesComplex) {
  for (double rho : {0.0, 0.1, 0.34, 0.36, 0.6, 0.9, 0.999, 1.0})
    for (double t : {-3.1, -1.2, -0.05, 0.0, 0.3, 1.0, 2.0, 3.14159}) {
      const double ref = im_li2(std::polar(rho, t));
      EXPECT_NEAR(im_li2_polar(rho, std::cos(t), std::sin(t)), ref, 2e-15) << "Im Li2 at rho=" << rho << " theta=" << t;
    }
}

// (a) images vs (b) Fourier at points away from the band edges, several a*, H/l.
TEST(BandPressure, ImagesAgreeWithFourier) {
  for (double a : {0.02, 0.1, 0.5, 0.8, 0.97})
    for (double asp : {0.05, 0.6, 3.0}) {
      const Band b = make_band(a, asp, 1.3);
      for (double y : {0.0, 1e-3, 0.02, 0.3, 0.7, 0.999})
        for (double x : {0.0, 0.013, 0.11, 0.26, 0.49}) {
          if (y < 0.02 && std::abs(std::abs(x) - a / 2) < 0.005) continue;  // away from the edges
          const double pf = band_pressure(b, x, y, Method::fourier);
          const double pi = band_pressure(b, x, y, Method::images);
          EXPECT_NEAR(pf, pi, 1e-9 * std::abs(pi) + 1e-13)
              << "image-source sum = cosine series, a*=" << a << " H/l=" << asp << " x*=" << x << " y*=" << y;
        }
    }
}

TEST(BandPressure, GridEqualsPointEvaluation) {
  const Band b = make_band(0.1, 0.6, 1.0);
  const std::vector<double> xs{-0.5, -0.3, -0.05, 0.0, 0.021, 0.4}, ys{0.0, 0.004, 0.1, 0.6, 1.0};
  for (Method m : {Method::fourier, Method::images}) {
    const auto g = band_pressure_grid(b, xs, ys, m);
    for (std::size_t j = 0; j < ys.size(); ++j)
      for (std::size_t i = 0; i < xs.size(); ++i)
        EXPECT_NEAR(g[j * xs.size() + i], band_pressure(b, xs[i], ys[j], m), 1e-10)
            << "separable grid = point formula at x*=" << xs[i] << " y*=" << ys[j];
  }
}

TEST(BandPressure, MassConservationThroughTop) {
  // Flux out of the free surface per unit depth = q: -(K sigma'_0 / H) l int dp*/dy* dx* = q.
  for (double a : {0.05, 0.3, 0.9})
    for (Method m : {Method::fourier, Method::images}) {
      const Band b = make_band(a, 0.6, 2.0);
      EXPECT_NEAR(band_top_flux_ratio(b, 400, m), 1.0, 1e-9) << "flux through the top = q (a*=" << a << ")";
    }
}

TEST(BandPressure, BottomFluxDensity) {
  // -dp*/dy* / (H/l) at y* = 0 equals q*_k / a* inside the band and 0 outside (Darcy on the bottom).
  const Band b = make_band(0.2, 0.6, 1.0);
  const double h = 1e-4;
  for (double x : {0.0, 0.05, 0.3, 0.45}) {
    // one-sided second-order difference
    const double d = (-3.0 * band_pressure(b, x, 0.0, Method::images) + 4.0 * band_pressure(b, x, h, Method::images) -
                      band_pressure(b, x, 2 * h, Method::images)) / (2.0 * h);
    const double expect = std::abs(x) < 0.1 ? 1.0 / 0.2 : 0.0;
    EXPECT_NEAR(-d / b.aspect, expect, 2e-3) << "bottom flux density q/a on the band, 0 elsewhere, x*=" << x;
  }
}

TEST(BandPressure, FreeSurfaceIsZero) {
  const Band b = make_band(0.3, 0.6, 1.0);
  for (double x : {0.0, 0.2, 0.5})
    for (Method m : {Method::fourier, Method::images})
      EXPECT_NEAR(band_pressure(b, x, 1.0, m), 0.0, 1e-13) << "p* = 0 at y* = 1";
}

TEST(BandPressure, FullApertureIsHomogeneousColumn) {
  const Band b = make_band(1.0, 0.6, 1.7);
  for (double y : {0.0, 0.25, 0.9})
    for (Method m : {Method::fourier, Method::images})
      EXPECT_NEAR(band_pressure(b, 0.37, y, m), 1.7 * 0.6 * (1.0 - y), 1e-14) << "p* = q*_k (H/l)(1 - y*)";
  // and the limit a* -> 1 from below
  const Band b2 = make_band(1.0 - 1e-7, 0.6, 1.7);
  EXPECT_NEAR(band_pressure(b2, 0.1, 0.3, Method::images), 1.7 * 0.6 * 0.7, 1e-6) << "a* -> 1 limit";
}

TEST(BandPressure, NarrowApertureApproachesPointSource) {
  const Band b = make_band(1e-4, 0.6, 1.0);
  for (double x : {0.0, 0.1, 0.4})
    for (double y : {0.05, 0.5}) {
      const double pp = point_source_pressure(0.6, 1.0, x, y);
      EXPECT_NEAR(band_pressure(b, x, y, Method::images), pp, 1e-6 * std::abs(pp))
          << "a* -> 0: band -> line source, x*=" << x << " y*=" << y;
    }
  // Near the source the point solution is logarithmic with the mass-conserving constant 1/pi:
  // p* ~ -(q*_k H/l)... in normalised form p* ~ -(q*_k / pi) ln(r/l) + const.
  const double r1 = 1e-3, r2 = 1e-4;
  const double dp = point_source_pressure(0.6, 1.0, r2, 0.0) - point_source_pressure(0.6, 1.0, r1, 0.0);
  EXPECT_NEAR(dp, std::log(r1 / r2) / kPi, 1e-6) << "half-plane source: p = -(q/(pi K)) ln r";
}

TEST(BandPressure, LinearInFlux) {
  const Band b1 = make_band(0.15, 0.6, 1.0), b3 = make_band(0.15, 0.6, 3.0);
  for (double y : {0.0, 0.4})
    EXPECT_NEAR(band_pressure(b3, 0.03, y), 3.0 * band_pressure(b1, 0.03, y), 1e-13) << "p* linear in q*_k";
  EXPECT_NEAR(band_inlet_pressure(b3), 3.0 * band_inlet_pressure(b1), 1e-13) << "inlet p* linear in q*_k";
}

TEST(BandPressure, SymmetricInX) {
  const Band b = make_band(0.23, 0.6, 1.0);
  for (double x : {0.01, 0.2, 0.45})
    for (Method m : {Method::fourier, Method::images})
      EXPECT_NEAR(band_pressure(b, x, 0.1, m), band_pressure(b, -x, 0.1, m), 1e-14) << "p*(x*) = p*(-x*)";
}

TEST(BandPressure, InletPressureIsBandMean) {
  // Gauss-Legendre over the band of the images field (endpoint singularity mild: x ln x).
  const Band b = make_band(0.1, 0.6, 1.0);
  const int n = 4000;
  double s = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = -0.05 + 0.1 * (i + 0.5) / n;
    s += band_pressure(b, x, 0.0, Method::images) / n;
  }
  EXPECT_NEAR(band_inlet_pressure(b), s, 1e-7) << "inlet p* = flux-weighted mean over the aperture";
}

TEST(BandPressure, EffectiveStress) {
  const Band b = make_band(0.1, 0.6, 0.5);
  EXPECT_NEAR(band_sigma(b, 0.2, 0.3), (0.3 - 1.0) + band_pressure(b, 0.2, 0.3), 1e-15)
      << "sigma'* = (y - H)/H + p*";
  EXPECT_NEAR(band_sigma(b, 0.2, 1.0), 0.0, 1e-13) << "sigma'* = 0 at the free surface";
}

TEST(BandPressure, BadInputNamesTheRange) {
  EXPECT_THROW(make_band(0.0, 0.6, 1.0), InputError);
  EXPECT_THROW(make_band(1.5, 0.6, 1.0), InputError);
  EXPECT_THROW(make_band(0.1, -1.0, 1.0), InputError);
  EXPECT_THROW(make_band(std::nan(""), 0.6, 1.0), InputError);
  try {
    make_band(1.5, 0.6, 1.0, "option");
    FAIL() << "a* = 1.5 must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("(0, 1]"), std::string::npos) << e.what();
  }
}
