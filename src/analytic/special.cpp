// Complex dilogarithm on the closed unit disc.
//
// Method: for |z| small a direct power series; otherwise, after the reflection
// Li2(z) = pi^2/6 - ln(z) ln(1-z) - Li2(1-z) when Re z > 1/2, the series in u = -ln(1-z),
// Li2 = sum_n B_n u^{n+1}/(n+1)! (B_n Bernoulli numbers), which converges for |u| < 2 pi; on the
// reduced region |u| <= 1.3, so 15 odd terms reach round-off.
#include "analytic/special.hpp"

#include <array>
#include <cmath>

#include "core/constants.hpp"

namespace fluidize::analytic {

namespace {

using cd = std::complex<double>;

// B_{2k} / (2k+1)! for k = 1..15 (B_2 = 1/6, B_4 = -1/30, ...).
constexpr std::array<double, 15> bernoulli_over_factorial() {
  constexpr std::array<double, 15> b{1.0 / 6,
                                     -1.0 / 30,
                                     1.0 / 42,
                                     -1.0 / 30,
                                     5.0 / 66,
                                     -691.0 / 2730,
                                     7.0 / 6,
                                     -3617.0 / 510,
                                     43867.0 / 798,
                                     -174611.0 / 330,
                                     854513.0 / 138,
                                     -236364091.0 / 2730,
                                     8553103.0 / 6,
                                     -23749461029.0 / 870,
                                     8615841276005.0 / 14322};
  std::array<double, 15> c{};
  double fact = 1.0;  // (2k+1)!
  int m = 1;
  for (int k = 1; k <= 15; ++k) {
    while (m < 2 * k + 1) {
      ++m;
      fact *= m;
    }
    c[static_cast<std::size_t>(k - 1)] = b[static_cast<std::size_t>(k - 1)] / fact;
  }
  return c;
}
constexpr auto kCoef = bernoulli_over_factorial();

cd li2_bernoulli(cd z) {  // requires Re z <= 1/2, |z| <= 1
  const cd u = -std::log(1.0 - z);
  const cd u2 = u * u;
  cd acc = kCoef.back();
  for (int k = static_cast<int>(kCoef.size()) - 2; k >= 0; --k)
    acc = acc * u2 + kCoef[static_cast<std::size_t>(k)];
  return u - 0.25 * u2 + u * u2 * acc;
}

}  // namespace

cd li2(cd z) {
  const double r = std::abs(z);
  if (r < 0.35) {  // direct series, 0.35^36 / 36^2 < 1e-19
    cd term = z, sum = 0.0;
    for (int k = 1; k <= 40; ++k) {
      sum += term / static_cast<double>(k * k);
      term *= z;
      if (std::abs(term) < 1e-18 * std::abs(sum)) break;
    }
    return sum;
  }
  if (z.real() > 0.5) {
    const cd w = 1.0 - z;
    if (std::abs(w) < 1e-300) return {kPi * kPi / 6.0, 0.0};
    return kPi * kPi / 6.0 - std::log(z) * std::log(w) - li2_bernoulli(w);
  }
  return li2_bernoulli(z);
}

double im_li2(cd z) { return li2(z).imag(); }

namespace {
// Bernoulli series for (re, im) = Li2(zr + i zi) with Re z <= 1/2, |z| <= 1, real arithmetic.
inline void li2_bernoulli_real(double zr, double zi, double& out_r, double& out_i) {
  const double wr = 1.0 - zr, wi = -zi;
  const double ur = -0.5 * std::log(wr * wr + wi * wi), ui = -std::atan2(wi, wr);
  const double u2r = ur * ur - ui * ui, u2i = 2.0 * ur * ui;
  double ar = kCoef.back(), ai = 0.0;
  for (int k = static_cast<int>(kCoef.size()) - 2; k >= 0; --k) {
    const double tr = ar * u2r - ai * u2i + kCoef[static_cast<std::size_t>(k)];
    ai = ar * u2i + ai * u2r;
    ar = tr;
  }
  const double u3r = u2r * ur - u2i * ui, u3i = u2r * ui + u2i * ur;
  out_r = ur - 0.25 * u2r + (u3r * ar - u3i * ai);
  out_i = ui - 0.25 * u2i + (u3r * ai + u3i * ar);
}
}  // namespace

double im_li2_polar(double rho, double c, double s) {
  if (rho < 0.35) {
    // sum rho^m sin(m theta) / m^2 with the Chebyshev recurrence for sin(m theta).
    double sm1 = 0.0, sm = s, pm = rho, sum = 0.0;
    for (int m = 1; m <= 40; ++m) {
      sum += pm * sm / static_cast<double>(m * m);
      pm *= rho;
      if (pm < 1e-18) break;
      const double sn = 2.0 * c * sm - sm1;
      sm1 = sm;
      sm = sn;
    }
    return sum;
  }
  const double zr = rho * c, zi = rho * s;
  double lr = 0.0, li = 0.0;
  if (zr > 0.5) {
    // Li2(z) = pi^2/6 - ln(z) ln(1-z) - Li2(1-z); Im of the product with ln z = (ln rho, theta).
    const double wr = 1.0 - zr, wi = -zi;
    const double w2 = wr * wr + wi * wi;
    if (w2 < 1e-300) return 0.0;
    const double lnz_r = std::log(rho), lnz_i = std::atan2(s, c);
    const double lnw_r = 0.5 * std::log(w2), lnw_i = std::atan2(wi, wr);
    li2_bernoulli_real(wr, wi, lr, li);
    return -(lnz_r * lnw_i + lnz_i * lnw_r) - li;
  }
  li2_bernoulli_real(zr, zi, lr, li);
  return li;
}

}  // namespace fluidize::analytic
