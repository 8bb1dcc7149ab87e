// Special functions used by the closed forms (no dependencies beyond <complex>).
#pragma once

#include <complex>

namespace fluidize::analytic {

/// Complex dilogarithm Li2(z) = sum_{k>=1} z^k / k^2 for |z| <= 1 (analytic continuation not
/// needed here). Accurate to ~1e-15 absolute. Li2(1) = pi^2/6.
std::complex<double> li2(std::complex<double> z);

/// Im Li2(z) for |z| <= 1; for z = e^{i theta} this is the Clausen function Cl2(theta).
double im_li2(std::complex<double> z);

}  // namespace fluidize::analytic
