// Special functions used by the closed forms (no dependencies beyond <complex>).
#pragma once

#include <complex>

namespace fluidize::analytic {

/// Complex dilogarithm Li2(z) = sum_{k>=1} z^k / k^2 for |z| <= 1 (analytic continuation not
/// needed here). Accurate to ~1e-15 absolute. Li2(1) = pi^2/6.
std::complex<double> li2(std::complex<double> z);

/// Im Li2(z) for |z| <= 1; for z = e^{i theta} this is the Clausen function Cl2(theta).
double im_li2(std::complex<double> z);

/// Im Li2(rho e^{i theta}) for 0 <= rho <= 1 from rho, cos(theta), sin(theta) (theta in (-pi, pi]),
/// with real arithmetic only (the hot path of the image-source sums). Same accuracy as im_li2.
double im_li2_polar(double rho, double cos_t, double sin_t);

}  // namespace fluidize::analytic
