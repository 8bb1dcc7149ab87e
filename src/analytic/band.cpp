// Band-aperture pressure field by two independent evaluations of the same exact solution.
#include "analytic/band.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <complex>

#include "analytic/special.hpp"
#include "core/constants.hpp"
#include "core/error.hpp"

namespace fluidize::analytic {

namespace {

using cd = std::complex<double>;
constexpr double kTol = 1e-16;  // truncation target, relative to the O(1) coefficient scale

// Number of direct Fourier modes before the Euler-transformed tail takes over; large enough
// that the sinh/cosh mode profile equals exp(-k y) to round-off beyond it.
int fourier_direct_modes(double aspect) {
  const int n = static_cast<int>(std::ceil(40.0 / (2.0 * kPi * aspect)));
  return std::max(256, n);
}

// Mode profile sinh(k (H - y)) / cosh(k H) written stably with k in units of 1/H:
// kh = 2 pi n H/l, s = 1 - y*.
inline double mode_profile(double kh, double y_star) {
  const double s = 1.0 - y_star;
  // e^{-kh y*} (1 - e^{-2 kh s}) / (1 + e^{-2 kh})
  return std::exp(-kh * y_star) * (-std::expm1(-2.0 * kh * s)) / (1.0 + std::exp(-2.0 * kh));
}

// Tail sum_{n > N} r^n / n^2 by Euler's transformation of a power series:
// sum_{m>=0} r^m f(m) = 1/(1-r) sum_k (r/(1-r))^k Delta^k f(0), f(m) = 1/(N+1+m)^2.
// Asymptotic; stops at the smallest term. Returns the sum including the factor r^{N+1}.
cd euler_transform_tail(cd r, long n_direct) {
  constexpr int kK = 24;
  double f[kK + 1];
  for (int m = 0; m <= kK; ++m) {
    const double d = static_cast<double>(n_direct + 1 + m);
    f[m] = 1.0 / (d * d);
  }
  const cd one_minus = 1.0 - r;
  const cd w = r / one_minus;
  cd sum = 0.0, wk = 1.0;
  double prev = std::numeric_limits<double>::infinity();
  // Forward-difference table in place: after step k, f[0] = Delta^k f(0).
  for (int k = 0; k <= kK; ++k) {
    const cd term = wk * f[0];
    const double mag = std::abs(term);
    if (mag > prev) break;  // asymptotic series: stop before it grows
    sum += term;
    prev = mag;
    if (mag < 1e-18 * std::abs(sum)) break;
    for (int m = 0; m < kK - k; ++m) f[m] = f[m + 1] - f[m];
    wk *= w;
  }
  return std::pow(r, static_cast<double>(n_direct + 1)) * sum / one_minus;
}

// sum_{n > N} r^n / n^2 for |r| <= 1. The Euler transform needs N |1 - r| >> 1; closer to r = 1
// (a band edge on the bottom) the terms are first summed directly up to N' = 40/|1 - r| (at most
// 4e6; the Riemann zeta tail closes the sum at r = 1 exactly).
cd tail_inv_sq(cd r, long n_direct) {
  const double gap = std::abs(1.0 - r);
  if (gap * static_cast<double>(n_direct) >= 40.0) return euler_transform_tail(r, n_direct);
  constexpr long kMax = 4000000;
  const long n2 = gap > 0.0 ? std::min(kMax, static_cast<long>(40.0 / gap) + 1) : kMax;
  cd z = std::pow(r, static_cast<double>(n_direct)), sum = 0.0;
  for (long n = n_direct + 1; n <= n2; ++n) {
    z *= r;
    const double nn = static_cast<double>(n);
    sum += z / (nn * nn);
  }
  if (gap * static_cast<double>(n2) >= 40.0) return sum + euler_transform_tail(r, n2);
  // |1 - r| < 1e-5: the remaining terms are r^n / n^2 with r^n ~ const over the tail.
  const double N = static_cast<double>(n2);
  return sum + std::pow(r, N) * (1.0 / N - 0.5 / (N * N) + 1.0 / (6.0 * N * N * N));
}

// Fourier evaluation at one point, fully general.
double fourier_point(const Band& b, double x, double y) {
  const double a = b.aperture, asp = b.aspect;
  double p = asp * (1.0 - y);
  if (a >= 1.0) return b.qk * p;
  const int n_direct = fourier_direct_modes(asp);
  const double t = 2.0 * kPi * asp * y;  // decay per mode index
  // Number of modes needed for the direct sum alone.
  int n_need = n_direct;
  bool need_tail = true;
  if (t > 0.0) {
    const double n_exp = 40.0 / t + 1.0;
    if (n_exp < n_direct) {
      n_need = static_cast<int>(n_exp);
      need_tail = false;
    }
  }
  const double cx = std::cos(2.0 * kPi * x);
  double cos_prev = 1.0, cos_n = cx;  // cos(0), cos(2 pi x)
  const double sa = std::sin(kPi * a), ca = std::cos(kPi * a);
  double sin_prev = 0.0, sin_n = sa;  // sin(0), sin(pi a)
  double s = 0.0;
  for (int n = 1; n <= n_need; ++n) {
    const double nn = static_cast<double>(n);
    s += sin_n * cos_n * mode_profile(2.0 * kPi * nn * asp, y) / (nn * nn);
    const double cn = 2.0 * cx * cos_n - cos_prev;
    cos_prev = cos_n;
    cos_n = cn;
    const double sn = 2.0 * ca * sin_n - sin_prev;
    sin_prev = sin_n;
    sin_n = sn;
  }
  if (need_tail) {
    // sin(pi n a) cos(2 pi n x) e^{-n t} = (1/2) Im[(e^{-t + i alpha})^n + (e^{-t + i beta})^n]
    const double alpha = kPi * (a + 2.0 * x), beta = kPi * (a - 2.0 * x);
    const cd ra = std::polar(std::exp(-t), alpha), rb = std::polar(std::exp(-t), beta);
    s += 0.5 * (tail_inv_sq(ra, n_need) + tail_inv_sq(rb, n_need)).imag();
  }
  p += s / (kPi * kPi * a);
  return b.qk * p;
}

// The image rows that matter at height y*: weights (-1)^j and rho_j = exp(-2 pi (H/l)|y* - 2j|),
// j = 0, then 1, -1, 2, -2, ... until the bound on the rest (|Im Li2(z)| <= |z|/(1 - |z|), rows
// decaying geometrically) is below kTol relative to the O(1) row sum scale.
struct RowWeights {
  int count = 0;
  double sign[512];
  double rho[512];
};
void image_rows(double asp, double y, RowWeights& w) {
  w.count = 0;
  w.sign[w.count] = 1.0;
  w.rho[w.count++] = std::exp(-2.0 * kPi * asp * y);
  const double ratio = std::exp(-4.0 * kPi * asp);
  for (int j = 1; w.count + 2 <= 512; ++j) {
    const double sign = (j % 2 == 0) ? 1.0 : -1.0;
    for (double d : {2.0 * j - y, 2.0 * j + y}) {
      w.sign[w.count] = sign;
      w.rho[w.count++] = std::exp(-2.0 * kPi * asp * d);
    }
    const double rho_next = std::exp(-2.0 * kPi * asp * (2.0 * (j + 1) - y));
    if (4.0 * rho_next / ((1.0 - rho_next) * (1.0 - ratio)) < kTol) break;
  }
}

// Sum over the image rows for one x*, given cos/sin of 2 pi (x* +- a*/2).
double images_rows(const RowWeights& w, double cp, double sp, double cm, double sm) {
  double s = 0.0;
  for (int r = w.count - 1; r >= 0; --r)  // small rows first
    s += w.sign[r] * (im_li2_polar(w.rho[r], cp, sp) - im_li2_polar(w.rho[r], cm, sm));
  return s;
}

// Image rows: p*/q*_k = (H/l)(1 - y*) + 1/(2 pi^2 a*) sum_j (-1)^j
//   [Im Li2(zeta_j(x* + a*/2)) - Im Li2(zeta_j(x* - a*/2))],
// zeta_j(u) = exp(-2 pi (H/l) |y* - 2 j|) e^{2 pi i u}: row j holds the sources of sign (-1)^j
// at height 2 j H; the periodic sum over the horizontal images of a row is ln|2 sin(pi z/l)|,
// whose linear part (pi |Y| / l) sums over the rows to the mean gradient (H/l)(1 - y*).
struct EdgeTrig {
  double cp, sp, cm, sm;
};
EdgeTrig edge_trig(double x, double a) {
  // Angles reduced to (-pi, pi] (the reflection formula uses arg z).
  auto red = [](double t) { return t - 2.0 * kPi * std::round(t / (2.0 * kPi)); };
  const double tp = red(2.0 * kPi * (x + 0.5 * a)), tm = red(2.0 * kPi * (x - 0.5 * a));
  return {std::cos(tp), std::sin(tp), std::cos(tm), std::sin(tm)};
}

double images_point(const Band& b, double x, double y) {
  const double a = b.aperture, asp = b.aspect;
  const double lin = asp * (1.0 - y);
  if (a >= 1.0) return b.qk * lin;
  const EdgeTrig t = edge_trig(x, a);
  RowWeights w;
  image_rows(asp, y, w);
  return b.qk * (lin + images_rows(w, t.cp, t.sp, t.cm, t.sm) / (2.0 * kPi * kPi * a));
}

// For a grid symmetric about x* = 0 the field is computed once per |x*|: mirror[i] = index of
// an earlier node at -xs[i], or i itself.
std::vector<std::size_t> mirror_map(const std::vector<double>& xs) {
  std::vector<std::size_t> m(xs.size());
  const std::size_t n = xs.size();
  for (std::size_t i = 0; i < n; ++i) {
    m[i] = i;
    const std::size_t k = n - 1 - i;
    if (k < i && std::abs(xs[k] + xs[i]) < 1e-14) m[i] = k;
  }
  return m;
}

}  // namespace

Band make_band(double aperture, double aspect, double qk, const char* where) {
  auto num = [](double v) { return format_number(v); };
  if (!(aperture > 0.0 && aperture <= 1.0))
    throw bad_input(where, "aperture a*", num(aperture), "must be in (0, 1]");
  if (!(aspect >= 0.02 && aspect <= 50.0))
    throw bad_input(where, "aspect H/l", num(aspect), "must be in [0.02, 50]");
  if (!(qk >= 0.0 && std::isfinite(qk)))
    throw bad_input(where, "qk q*_k", num(qk), "must be a finite number >= 0");
  return Band{aperture, aspect, qk};
}

double band_pressure(const Band& b, double x_star, double y_star, Method m) {
  // The series are valid inside the layer (and just above it, for derivatives at the surface).
  if (!(y_star >= 0.0 && y_star <= 1.01) || !std::isfinite(x_star))
    throw bad_input("band_pressure", "(x*, y*)", "(" + format_number(x_star) + ", " + format_number(y_star) + ")",
                    "y* must be in [0, 1] and x* finite");
  return m == Method::images ? images_point(b, x_star, y_star) : fourier_point(b, x_star, y_star);
}

double band_sigma(const Band& b, double x_star, double y_star, Method m) {
  return (y_star - 1.0) + band_pressure(b, x_star, y_star, m);
}

double band_inlet_pressure(const Band& b) {
  // Mean over the band of cos(2 pi n x*) is sin(pi n a*)/(pi n a*):
  // p_in/q*_k = H/l + sum_n sin^2(pi n a*) tanh(2 pi n H/l) / (pi^3 n^3 a*^2).
  const double a = b.aperture, asp = b.aspect;
  double p = asp;
  if (a < 1.0) {
    constexpr int kN = 20000;
    double s = 0.0;
    for (int n = kN; n >= 1; --n) {  // small terms first
      const double nn = n, sn = std::sin(kPi * nn * a);
      s += sn * sn * std::tanh(2.0 * kPi * nn * asp) / (nn * nn * nn);
    }
    // Tail n > N: tanh = 1 to round-off; sin^2 = (1 - cos(2 pi n a))/2; the cosine part is an
    // oscillating O(1/N^3) sum, neglected; sum_{n>N} 1/n^3 ~ 1/(2N^2) - 1/(2N^3) + 1/(4N^4).
    const double N = kN;
    s += 0.5 * (1.0 / (2.0 * N * N) - 1.0 / (2.0 * N * N * N) + 1.0 / (4.0 * N * N * N * N));
    p += s / (kPi * kPi * kPi * a * a);
  }
  return b.qk * p;
}

double band_centre_pressure(const Band& b) { return fourier_point(b, 0.0, 0.0); }

double point_source_pressure(double aspect, double qk, double x_star, double y_star) {
  // Limit a* -> 0 of the image rows: [Im Li2(z e^{i pi a}) - Im Li2(z e^{-i pi a})]/(2 pi^2 a)
  // -> (1/pi) d/dtheta Im Li2(rho e^{i theta}) = -(1/pi) ln|1 - rho e^{i theta}|.
  const double theta = 2.0 * kPi * x_star;
  auto row = [&](double dist) {
    const double rho = std::exp(-2.0 * kPi * aspect * dist);
    return -0.5 * std::log(1.0 - 2.0 * rho * std::cos(theta) + rho * rho) / kPi;
  };
  double s = row(y_star);
  for (int j = 1; j < 100000; ++j) {
    const double sign = (j % 2 == 0) ? 1.0 : -1.0;
    const double t = sign * (row(2.0 * j - y_star) + row(2.0 * j + y_star));
    s += t;
    if (std::abs(t) < kTol * std::max(1.0, std::abs(s)) && j > 1) break;
  }
  return qk * (aspect * (1.0 - y_star) + s);
}

std::vector<double> band_pressure_grid(const Band& b, const std::vector<double>& xs,
                                       const std::vector<double>& ys, Method m) {
  const std::size_t nx = xs.size(), ny = ys.size();
  std::vector<double> out(nx * ny, 0.0);
  const std::vector<std::size_t> mirror = mirror_map(xs);
  if (b.aperture >= 1.0) {
    for (std::size_t j = 0; j < ny; ++j)
      for (std::size_t i = 0; i < nx; ++i) out[j * nx + i] = b.qk * b.aspect * (1.0 - ys[j]);
    return out;
  }
  if (m == Method::images) {
    std::vector<EdgeTrig> trig(nx);
    for (std::size_t i = 0; i < nx; ++i) trig[i] = edge_trig(xs[i], b.aperture);
    const double scale = 1.0 / (2.0 * kPi * kPi * b.aperture);
    RowWeights w;
    for (std::size_t j = 0; j < ny; ++j) {
      image_rows(b.aspect, ys[j], w);
      double* row = &out[j * nx];
      const double lin = b.aspect * (1.0 - ys[j]);
      for (std::size_t i = 0; i < nx; ++i) {
        if (mirror[i] != i) {
          row[i] = row[mirror[i]];
          continue;
        }
        const EdgeTrig& t = trig[i];
        row[i] = b.qk * (lin + images_rows(w, t.cp, t.sp, t.cm, t.sm) * scale);
      }
    }
    return out;
  }
  // Fourier, separable: table of sin(pi n a) cos(2 pi n x_i) / (pi^2 n^2 a), then per row a
  // dot product with the mode profiles; rows near the bottom add the Euler tail per point.
  const double a = b.aperture, asp = b.aspect;
  // More direct modes than the point path: a row's direct sum is cheap, per-point tails are not.
  const int n_direct = std::max(1024, fourier_direct_modes(asp));
  std::vector<double> table(static_cast<std::size_t>(n_direct) * nx);
  std::vector<double> coef(static_cast<std::size_t>(n_direct));
  for (int n = 1; n <= n_direct; ++n) {
    const double nn = n;
    coef[n - 1] = std::sin(kPi * nn * a) / (kPi * kPi * nn * nn * a);
  }
  for (std::size_t i = 0; i < nx; ++i) {
    const double cx = std::cos(2.0 * kPi * xs[i]);
    double cos_prev = 1.0, cos_n = cx;
    for (int n = 1; n <= n_direct; ++n) {
      table[static_cast<std::size_t>(n - 1) * nx + i] = coef[n - 1] * cos_n;
      const double cn = 2.0 * cx * cos_n - cos_prev;
      cos_prev = cos_n;
      cos_n = cn;
    }
  }
  std::vector<double> prof(static_cast<std::size_t>(n_direct));
  for (std::size_t j = 0; j < ny; ++j) {
    const double y = ys[j];
    const double t = 2.0 * kPi * asp * y;
    int n_need = n_direct;
    bool need_tail = true;
    if (t > 0.0 && 40.0 / t + 1.0 < n_direct) {
      n_need = static_cast<int>(40.0 / t + 1.0);
      need_tail = false;
    }
    for (int n = 1; n <= n_need; ++n) prof[n - 1] = mode_profile(2.0 * kPi * n * asp, y);
    double* row = &out[j * nx];
    for (std::size_t i = 0; i < nx; ++i) row[i] = asp * (1.0 - y);
    for (int n = 1; n <= n_need; ++n) {
      const double w = prof[n - 1];
      const double* tr = &table[static_cast<std::size_t>(n - 1) * nx];
      for (std::size_t i = 0; i < nx; ++i) row[i] += w * tr[i];
    }
    if (need_tail) {
      for (std::size_t i = 0; i < nx; ++i) {
        if (mirror[i] != i) continue;
        const double alpha = kPi * (a + 2.0 * xs[i]), beta = kPi * (a - 2.0 * xs[i]);
        const cd ra = std::polar(std::exp(-t), alpha), rb = std::polar(std::exp(-t), beta);
        row[i] += 0.5 * (tail_inv_sq(ra, n_need) + tail_inv_sq(rb, n_need)).imag() /
                  (kPi * kPi * a);
      }
    }
    for (std::size_t i = 0; i < nx; ++i) row[i] = mirror[i] != i ? row[mirror[i]] : row[i] * b.qk;
  }
  return out;
}

double band_top_flux_ratio(const Band& b, int nx, Method m) {
  // Flux out of the top per unit depth over q: -(1/(aspect q*_k)) integral dp*/dy* dx* at y* = 1
  // (the solution continues analytically above y* = 1). Fourth-order centred difference,
  // midpoint rule in x*.
  const double h = 1e-3;
  double s = 0.0;
  for (int i = 0; i < nx; ++i) {
    const double x = -0.5 + (i + 0.5) / nx;
    const double d = (-band_pressure(b, x, 1.0 + 2 * h, m) + 8.0 * band_pressure(b, x, 1.0 + h, m) -
                      8.0 * band_pressure(b, x, 1.0 - h, m) + band_pressure(b, x, 1.0 - 2 * h, m)) /
                     (12.0 * h);
    s += d / nx;
  }
  return -s / (b.aspect * b.qk);
}

}  // namespace fluidize::analytic
