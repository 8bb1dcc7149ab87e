// Thresholds by exact ratios of the linear-in-q field; see regime.hpp.
#include "analytic/regime.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/constants.hpp"
#include "core/error.hpp"

namespace fluidize::analytic {

namespace {

constexpr int kScan = 400;  // scan nodes on [0, 1] before the golden-section refinement

// Golden-section search for the minimum of h on [lo, hi].
template <class F>
double golden_min(F h, double lo, double hi) {
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = hi - r * (hi - lo), d = lo + r * (hi - lo);
  double hc = h(c), hd = h(d);
  for (int it = 0; it < 80 && hi - lo > 1e-13; ++it) {
    if (hc < hd) {
      hi = d;
      d = c;
      hd = hc;
      c = hi - r * (hi - lo);
      hc = h(c);
    } else {
      lo = c;
      c = d;
      hc = hd;
      d = lo + r * (hi - lo);
      hd = h(d);
    }
  }
  return 0.5 * (lo + hi);
}

// g(y*) = (1 - y*) / f(0, y*) with its surface limit.
struct AxisRatio {
  Band unit;
  double top;  // g(0, 1)
  double operator()(double y) const {
    if (y >= 1.0) return top;
    return (1.0 - y) / band_pressure(unit, 0.0, y);
  }
};

// Extremum of g over [0, 1]: scan, then refine within the neighbouring scan cells.
// sign = +1 for the minimum, -1 for the maximum. Returns (y*, g).
std::pair<double, double> extremum(const AxisRatio& g, double sign) {
  std::vector<double> ys(kScan + 1);
  for (int i = 0; i <= kScan; ++i) ys[i] = static_cast<double>(i) / kScan;
  std::vector<double> f = band_pressure_grid(g.unit, {0.0}, ys);
  int best = 0;
  double best_v = 0.0;
  for (int i = 0; i <= kScan; ++i) {
    const double v = i == kScan ? g.top : (1.0 - ys[i]) / f[i];
    if (i == 0 || sign * v < sign * best_v) {
      best = i;
      best_v = v;
    }
  }
  const double lo = ys[std::max(0, best - 1)], hi = ys[std::min(kScan, best + 1)];
  const double y = golden_min([&](double t) { return sign * g(t); }, lo, hi);
  // Keep the end nodes as candidates (the extremum is often at y* = 0 or 1).
  double yb = y, vb = g(y);
  for (double e : {lo, hi})
    if (sign * g(e) < sign * vb) {
      yb = e;
      vb = g(e);
    }
  return {yb, vb};
}

}  // namespace

double kozeny_carman_kappa0(double porosity) {
  if (!(porosity > 0.0 && porosity < 1.0))
    throw bad_input("option", "porosity", format_number(porosity), "must be in (0, 1)");
  const double s = 1.0 - porosity;
  return porosity * porosity * porosity / (180.0 * s * s);
}

double band_axis_unit(double aperture, double aspect, double y_star) {
  return band_pressure(make_band(aperture, aspect, 1.0), 0.0, y_star);
}

double band_top_slope_unit(double aperture, double aspect) {
  // -d/dy* of (H/l)(1-y*) + sum c_n sinh(k (1-y*))/cosh(k) at y* = 1, k = 2 pi n H/l:
  // H/l + sum c_n k / cosh(k); terms decay like n^-1 e^{-k}.
  const Band b = make_band(aperture, aspect, 1.0);
  double s = aspect;
  if (b.aperture < 1.0) {
    for (int n = 1; n < 100000; ++n) {
      const double k = 2.0 * kPi * n * aspect;
      const double t = std::sin(kPi * n * aperture) / (kPi * kPi * n * n * aperture) * k / std::cosh(k);
      s += t;
      if (k > 40.0) break;
    }
  }
  return s;
}

BandThresholds band_thresholds(double aperture, double aspect) {
  const Band unit = make_band(aperture, aspect, 1.0);
  const AxisRatio g{unit, 1.0 / band_top_slope_unit(aperture, aspect)};
  const auto [ymin, gmin] = extremum(g, +1.0);
  const auto [ymax, gmax] = extremum(g, -1.0);
  (void)ymax;
  return BandThresholds{gmin, ymin, gmax};
}

double band_cavity_height(const Band& b) {
  if (b.qk <= 0.0) return 0.0;
  auto sigma = [&](double y) { return band_sigma(b, 0.0, y); };
  if (sigma(0.0) < 0.0) return 0.0;
  // First sign change along the axis, scanned then bisected.
  const Band unit{b.aperture, b.aspect, 1.0};
  std::vector<double> ys(kScan + 1);
  for (int i = 0; i <= kScan; ++i) ys[i] = static_cast<double>(i) / kScan;
  const std::vector<double> f = band_pressure_grid(unit, {0.0}, ys);
  for (int i = 1; i < kScan; ++i) {
    if ((ys[i] - 1.0) + b.qk * f[i] < 0.0) {
      double lo = ys[i - 1], hi = ys[i];
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (sigma(mid) >= 0.0 ? lo : hi) = mid;
      }
      return 0.5 * (lo + hi);
    }
  }
  // No crossing below the top node: fluidized up to the surface if the surface slope allows.
  const double top_g = 1.0 / band_top_slope_unit(b.aperture, b.aspect);
  if (b.qk >= top_g) return 1.0;
  double lo = ys[kScan - 1], hi = 1.0;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (sigma(mid) >= 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

std::vector<RegimeRow> regime_diagram(const std::vector<double>& apertures, double aspect) {
  std::vector<RegimeRow> rows;
  rows.reserve(apertures.size());
  for (double a : apertures) {
    const BandThresholds t = band_thresholds(a, aspect);
    rows.push_back(RegimeRow{a, t.cavity_qk, t.chimney_qk, t.cavity_y});
  }
  return rows;
}

std::vector<double> diagram_apertures(int count, double a_min) {
  std::vector<double> a(static_cast<std::size_t>(std::max(count, 1)));
  if (count <= 1) {
    a[0] = 1.0;
    return a;
  }
  for (int i = 0; i < count; ++i)
    a[static_cast<std::size_t>(i)] = a_min * std::pow(1.0 / a_min, static_cast<double>(i) / (count - 1));
  a.back() = 1.0;
  return a;
}

}  // namespace fluidize::analytic
