// Disc orifice in a walled box: double cosine series with a smooth spectral split on the axis.
#include "analytic/disc.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "analytic/regime.hpp"
#include "core/constants.hpp"
#include "core/error.hpp"

namespace fluidize::analytic {

namespace {

double disc_factor(double k, double R) {  // 2 J1(kR)/(kR), the disc's normalised transform
  const double x = k * R;
  if (x < 1e-6) return 1.0 - x * x / 8.0;
  return 2.0 * std::cyl_bessel_j(1.0, x) / x;
}

// sinh(k (H - y)) / cosh(k H), stable for large k H.
double profile(double k, double H, double y) {
  return std::exp(-k * y) * (-std::expm1(-2.0 * k * (H - y))) / (1.0 + std::exp(-2.0 * k * H));
}

// Smooth step: 1 for k <= k1, 0 for k >= k2, C-infinity between.
double window(double k, double k1, double k2) {
  if (k <= k1) return 1.0;
  if (k >= k2) return 0.0;
  const double t = (k - k1) / (k2 - k1);
  const double a = std::exp(-1.0 / t), b = std::exp(-1.0 / (1.0 - t));
  return 1.0 - a / (a + b);
}

}  // namespace

DiscSetup make_disc_setup(DiscSetup s) {
  auto num = [](double v) { return format_number(v); };
  auto pos = [&](double v, const char* key) {
    if (!(v > 0.0 && std::isfinite(v))) throw bad_input("option", key, num(v), "must be > 0");
  };
  pos(s.L, "L");
  pos(s.S, "S");
  pos(s.H, "H");
  pos(s.D, "D");
  pos(s.mu, "mu");
  pos(s.rho_s, "rho_s");
  pos(s.rho_f, "rho_f");
  if (!(s.d > 0.0 && s.d < std::min(s.L, s.S)))
    throw bad_input("option", "d", num(s.d), "must be in (0, " + format_number(std::min(s.L, s.S)) + ") m");
  if (!(s.porosity > 0.0 && s.porosity < 1.0))
    throw bad_input("option", "porosity", num(s.porosity), "must be in (0, 1)");
  if (!(s.rho_s > s.rho_f))
    throw bad_input("option", "rho_s", num(s.rho_s), "must be > rho_f = " + format_number(s.rho_f));
  if (std::isnan(s.kappa0) || (s.kappa0 >= 0.0 && !(s.kappa0 > 0.0)))
    throw bad_input("option", "kappa0", num(s.kappa0), "must be > 0 (or omitted for Kozeny-Carman)");
  if (s.kappa0 < 0.0) s.kappa0 = kozeny_carman_kappa0(s.porosity);
  s.K = s.kappa0 * s.D * s.D / s.mu;
  s.sigma0 = (1.0 - s.porosity) * (s.rho_s - s.rho_f) * kGravity * s.H;
  return s;
}

namespace {
constexpr double kXg[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                           -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                           0.7966664774136267,  0.9602898564975363};
constexpr double kWg[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                           0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                           0.2223810344533745, 0.1012285362903763};
}  // namespace

DiscModel::DiscModel(const DiscSetup& setup) : s_(make_disc_setup(setup)) {
  // Spectral split: window 1 up to k1, smooth fall to 0 at k2. The high-k remainder is replaced
  // by its integral; the error is the remainder's real-space kernel at the wall images (distance
  // >= min(L, S)), which the transition width makes negligible (checked to 1e-10 relative by
  // doubling k1 and the width, tests/analytic).
  const double wall = std::min(s_.L, s_.S);
  k1_ = 60.0 / wall;
  k2_ = k1_ + 150.0 / wall;
  const double R = 0.5 * s_.d;
  const double kmax = std::max(k2_, 40.0 / s_.H);
  const int imax = static_cast<int>(std::ceil(kmax * s_.L / (2.0 * kPi)));
  const int jmax = static_cast<int>(std::ceil(kmax * s_.S / (2.0 * kPi)));
  for (int i = -imax; i <= imax; ++i)
    for (int j = -jmax; j <= jmax; ++j) {
      if (i == 0 && j == 0) continue;
      const double k = std::hypot(2.0 * kPi * i / s_.L, 2.0 * kPi * j / s_.S);
      if (k > kmax) continue;
      const double wk = window(k, k1_, k2_);
      if (wk == 0.0 && k * s_.H > 20.0) continue;  // no windowed part, no finite-depth correction
      modes_.push_back(Mode{k, disc_factor(k, R) / k, wk});
    }
  // Composite 8-point Gauss-Legendre on [0, k2], panels short against the J1 oscillation.
  const int panels = static_cast<int>(std::ceil(k2_ * R / 0.5)) + 16;
  const double h = k2_ / panels;
  for (int q = 0; q < panels; ++q)
    for (int g = 0; g < 8; ++g) {
      const double k = (q + 0.5) * h + 0.5 * h * kXg[g];
      wk_nodes_.push_back(k);
      wk_weights_.push_back(0.5 * h * kWg[g] * window(k, k1_, k2_) * disc_factor(k, R));
    }
}

double DiscModel::axis_unit(double y) const {
  const double R = 0.5 * s_.d, A = s_.L * s_.S;
  // Mean mode plus the half-space disc field (flux density 1/(pi R^2) per unit Q).
  const double w = 1.0 / (kPi * R * R);
  double p = (s_.H - y) / (s_.K * A) + w / s_.K * (std::hypot(R, y) - y);
  // Minus the windowed part of the half-space integral (1/(2 pi K)) int w(k) phi(k) e^{-ky} dk.
  double integral = 0.0;
  for (std::size_t q = 0; q < wk_nodes_.size(); ++q) integral += wk_weights_[q] * std::exp(-wk_nodes_[q] * y);
  p -= integral / (2.0 * kPi * s_.K);
  // Lattice: windowed full profile plus the unwindowed finite-depth correction (profile minus
  // e^{-ky}, which decays like e^{-k (2H - y)}).
  double sum = 0.0;
  for (const Mode& m : modes_) {
    const double e = std::exp(-m.k * y);
    if (m.k * (2.0 * s_.H - y) > 40.0) {  // profile = e^{-ky} to round-off
      sum += m.phi_over_k * m.window * e;
    } else {
      const double prof = profile(m.k, s_.H, y);
      sum += m.phi_over_k * (m.window * prof + (1.0 - m.window) * (prof - e));
    }
  }
  return p + sum / (s_.K * A);
}

double DiscModel::top_slope_unit() const {
  const double R = 0.5 * s_.d, A = s_.L * s_.S;
  double sum = 1.0;
  const int imax = static_cast<int>(std::ceil(60.0 / s_.H * s_.L / (2.0 * kPi)));
  const int jmax = static_cast<int>(std::ceil(60.0 / s_.H * s_.S / (2.0 * kPi)));
  for (int i = -imax; i <= imax; ++i)
    for (int j = -jmax; j <= jmax; ++j) {
      if (i == 0 && j == 0) continue;
      const double k = std::hypot(2.0 * kPi * i / s_.L, 2.0 * kPi * j / s_.S);
      sum += disc_factor(k, R) / std::cosh(k * s_.H);
    }
  return sum / (s_.K * A);
}

double DiscModel::pressure(double Q, double x, double y, double z) const {
  const double X = x - 0.5 * s_.L, Z = z - 0.5 * s_.S;
  if (std::abs(X) < 1e-12 * s_.L && std::abs(Z) < 1e-12 * s_.S) return Q * axis_unit(y);
  if (!(y > 0.0)) throw bad_input("disc pressure", "y", format_number(y), "must be > 0 off the axis");
  const double R = 0.5 * s_.d, A = s_.L * s_.S;
  // Terms are bounded by phi(k)/k e^{-k y}: stop at k y = 36.
  const double kmax = std::max(36.0 / y, 40.0 / s_.H);
  const int imax = static_cast<int>(std::ceil(kmax * s_.L / (2.0 * kPi)));
  const int jmax = static_cast<int>(std::ceil(kmax * s_.S / (2.0 * kPi)));
  double sum = 0.0;
  for (int i = -imax; i <= imax; ++i) {
    const double kx = 2.0 * kPi * i / s_.L, cx = std::cos(kx * X);
    for (int j = -jmax; j <= jmax; ++j) {
      if (i == 0 && j == 0) continue;
      const double kz = 2.0 * kPi * j / s_.S;
      const double k = std::hypot(kx, kz);
      if (k > kmax) continue;
      sum += disc_factor(k, R) / k * cx * std::cos(kz * Z) * profile(k, s_.H, y);
    }
  }
  return Q * ((s_.H - y) / (s_.K * A) + sum / (s_.K * A));
}

DiscThresholds DiscModel::thresholds() const {
  // Fluidized where sigma'_0 (y/H - 1) + Q f(y) >= 0  <=>  Q >= g(y) = sigma'_0 (1 - y/H) / f(y).
  constexpr int kN = 200;
  const double g_top = s_.sigma0 / s_.H / top_slope_unit();
  // At the surface both 1 - y/H and f(y) vanish: a y one rounding below H (H i / kN with
  // i = kN need not give H back) would divide round-off by round-off, so the top ulps take the
  // limit g_top.
  auto g = [&](double y) {
    return y >= s_.H * (1.0 - 1e-12) ? g_top : s_.sigma0 * (1.0 - y / s_.H) / axis_unit(y);
  };
  std::vector<double> gs(kN + 1), ys(kN + 1);
  for (int i = 0; i <= kN; ++i) {
    ys[i] = i == kN ? s_.H : s_.H * i / kN;
    gs[i] = g(ys[i]);
  }
  auto refine = [&](std::ptrdiff_t i, double sign) {
    if (i == 0 || i == kN) return std::pair{ys[i], gs[i]};
    double lo = ys[i - 1], hi = ys[i + 1];
    const double r = 0.5 * (std::sqrt(5.0) - 1.0);
    for (int it = 0; it < 60; ++it) {
      const double c = hi - r * (hi - lo), d = lo + r * (hi - lo);
      if (sign * g(c) < sign * g(d))
        hi = d;
      else
        lo = c;
    }
    const double y = 0.5 * (lo + hi);
    return std::pair{y, g(y)};
  };
  const auto [ymin, gmin] = refine(std::min_element(gs.begin(), gs.end()) - gs.begin(), 1.0);
  const auto [ymax, gmax] = refine(std::max_element(gs.begin(), gs.end()) - gs.begin(), -1.0);
  (void)ymax;
  return DiscThresholds{gmin, ymin, gmax, axis_unit(0.0)};
}

double DiscModel::cavity_height(double Q) const {
  auto sigma = [&](double y) { return s_.sigma0 * (y / s_.H - 1.0) + Q * axis_unit(y); };
  if (!(Q > 0.0) || sigma(0.0) < 0.0) return 0.0;
  constexpr int kN = 200;
  double prev = 0.0;
  for (int i = 1; i < kN; ++i) {
    const double y = s_.H * i / kN;
    if (sigma(y) < 0.0) {
      double lo = prev, hi = y;
      for (int it = 0; it < 50; ++it) {
        const double mid = 0.5 * (lo + hi);
        (sigma(mid) >= 0.0 ? lo : hi) = mid;
      }
      return 0.5 * (lo + hi);
    }
    prev = y;
  }
  if (Q >= s_.sigma0 / s_.H / top_slope_unit()) return s_.H;
  double lo = prev, hi = s_.H;
  for (int it = 0; it < 50; ++it) {
    const double mid = 0.5 * (lo + hi);
    (sigma(mid) >= 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace fluidize::analytic
