#include "measure/bed.hpp"

#include <algorithm>
#include <array>
#include <utility>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "core/constants.hpp"

namespace fluidize::measure {

namespace {

// Gauss–Legendre nodes and weights on [-1, 1], 24 points (computed once by Newton iteration on the
// Legendre polynomial; no table to mistype).
struct Gauss {
  static constexpr int kN = 24;
  std::array<double, kN> x{}, w{};
  Gauss() {
    for (int i = 0; i < kN; ++i) {
      double z = std::cos(kPi * (i + 0.75) / (kN + 0.5));
      double dp = 0.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = z;
        for (int k = 2; k <= kN; ++k) {
          const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = kN * (z * p1 - p0) / (z * z - 1.0);
        const double dz = p1 / dp;
        z -= dz;
        if (std::abs(dz) < 1e-15) break;
      }
      x[i] = z;
      w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
  }
};

const Gauss& gauss() {
  static const Gauss g;  // immutable table, not state
  return g;
}

// Area of the disc of radius rho centred at u = 0 inside the strip u ∈ [ua, ub].
double disc_strip_area(double rho, double ua, double ub) {
  if (rho <= 0.0) return 0.0;
  auto prim = [rho](double u) {  // ∫_{-rho}^{u} 2 sqrt(rho² − t²) dt
    if (u <= -rho) return 0.0;
    if (u >= rho) return kPi * rho * rho;
    return u * std::sqrt(rho * rho - u * u) + rho * rho * std::asin(u / rho) + 0.5 * kPi * rho * rho;
  };
  return std::max(0.0, prim(ub) - prim(ua));
}

}  // namespace

double sphere_slab_volume(const Vec3& c, double r, double xa, double xb, double ya, double yb) {
  if (r <= 0.0 || xb <= xa || yb <= ya) return 0.0;
  const double lo = std::max(ya, c.y - r), hi = std::min(yb, c.y + r);
  if (hi <= lo) return 0.0;
  if (xa <= c.x - r && xb >= c.x + r) {  // whole x extent: a spherical segment in closed form
    auto cum = [&](double y) {  // volume of the sphere below y
      const double h = std::clamp(y - (c.y - r), 0.0, 2.0 * r);
      return kPi * h * h * (3.0 * r - h) / 3.0;
    };
    return cum(hi) - cum(lo);
  }
  // y = c.y + r sin(t): dy = r cos(t) dt, slice radius r cos(t). The integrand has square-root
  // kinks where a strip edge becomes tangent to the slice (r cos t = |x_edge − c.x|): split there,
  // and map each piece by the smoothstep t = a + (b − a)(3s² − 2s³), whose vanishing derivative at
  // both ends smooths the kinks, so Gauss–Legendre converges fast on every piece.
  const double ta = std::asin(std::clamp((lo - c.y) / r, -1.0, 1.0));
  const double tb = std::asin(std::clamp((hi - c.y) / r, -1.0, 1.0));
  std::array<double, 6> br{ta, tb, 0, 0, 0, 0};
  int nb = 2;
  for (double u : {xa - c.x, xb - c.x}) {
    if (std::abs(u) >= r) continue;
    const double tk = std::acos(std::abs(u) / r);
    for (double t : {-tk, tk})
      if (t > ta && t < tb) br[static_cast<std::size_t>(nb++)] = t;
  }
  for (int i = 1; i < nb; ++i)  // insertion sort of at most 6 breakpoints
    for (int j = i; j > 0 && br[static_cast<std::size_t>(j - 1)] > br[static_cast<std::size_t>(j)]; --j)
      std::swap(br[static_cast<std::size_t>(j - 1)], br[static_cast<std::size_t>(j)]);
  const auto& g = gauss();
  double sum = 0.0;
  for (int k = 0; k + 1 < nb; ++k) {
    const double a = br[static_cast<std::size_t>(k)], b = br[static_cast<std::size_t>(k + 1)];
    if (b <= a) continue;
    for (int i = 0; i < Gauss::kN; ++i) {
      const double s = 0.5 * (g.x[i] + 1.0);
      const double t = a + (b - a) * s * s * (3.0 - 2.0 * s);
      const double jac = (b - a) * 6.0 * s * (1.0 - s) * 0.5;  // dt/ds · ds/dx
      const double ct = std::cos(t);
      sum += g.w[i] * jac * disc_strip_area(r * ct, xa - c.x, xb - c.x) * r * ct;
    }
  }
  return sum;
}

double band_solid_volume(std::span<const Vec3> centers, std::span<const double> radii,
                         double period_x, const BandRegion& region) {
  if (centers.size() != radii.size()) throw std::invalid_argument("band_solid_volume: size mismatch");
  if (!(period_x > 0.0) || !(region.width > 0.0) || region.width > period_x * (1.0 + 1e-12))
    throw std::invalid_argument("band_solid_volume: need 0 < width <= period_x");
  const double half = 0.5 * region.width;
  double v = 0.0;
  for (std::size_t i = 0; i < centers.size(); ++i) {
    const double r = radii[i];
    if (centers[i].y + r <= region.y_lo || centers[i].y - r >= region.y_hi) continue;
    // Minimum image of the centre relative to the band centre, then neighbouring images.
    double dx = centers[i].x - region.x0;
    dx -= period_x * std::floor(dx / period_x + 0.5);
    for (int k = -1; k <= 1; ++k) {
      const double xc = dx + k * period_x;
      if (xc + r <= -half || xc - r >= half) continue;
      v += sphere_slab_volume({xc, centers[i].y, 0.0}, r, -half, half, region.y_lo, region.y_hi);
    }
  }
  return v;
}

double band_porosity(std::span<const Vec3> centers, std::span<const double> radii,
                     double period_x, double period_z, const BandRegion& region) {
  if (!(period_z > 0.0) || !(region.y_hi > region.y_lo))
    throw std::invalid_argument("band_porosity: need period_z > 0 and y_hi > y_lo");
  const double vol = region.width * period_z * (region.y_hi - region.y_lo);
  return 1.0 - band_solid_volume(centers, radii, period_x, region) / vol;
}

double bed_height(std::span<const Vec3> centers, std::span<const double> radii, double period_x,
                  double period_z, double column) {
  if (centers.size() != radii.size()) throw std::invalid_argument("bed_height: size mismatch");
  if (centers.empty()) return 0.0;
  if (!(column > 0.0) || !(period_x > 0.0) || !(period_z > 0.0))
    throw std::invalid_argument("bed_height: need positive periods and column");
  const int nx = std::max(1, static_cast<int>(std::floor(period_x / column)));
  const int nz = std::max(1, static_cast<int>(std::floor(period_z / column)));
  std::vector<double> top(static_cast<std::size_t>(nx) * nz, -1.0);
  for (std::size_t i = 0; i < centers.size(); ++i) {
    if (!std::isfinite(centers[i].x) || !std::isfinite(centers[i].z) || !std::isfinite(centers[i].y))
      throw std::invalid_argument("bed_height: non-finite sphere position");
    double x = centers[i].x - period_x * std::floor(centers[i].x / period_x);
    double z = centers[i].z - period_z * std::floor(centers[i].z / period_z);
    const int ix = std::clamp(static_cast<int>(x / period_x * nx), 0, nx - 1);
    const int iz = std::clamp(static_cast<int>(z / period_z * nz), 0, nz - 1);
    auto& t = top[static_cast<std::size_t>(ix) * nz + iz];
    t = std::max(t, centers[i].y + radii[i]);
  }
  double sum = 0.0;
  int n = 0;
  for (double t : top)
    if (t >= 0.0) {
      sum += t;
      ++n;
    }
  return n ? sum / n : 0.0;
}

double mean_diameter(std::span<const double> radii) {
  if (radii.empty()) return 0.0;
  double s = 0.0;
  for (double r : radii) s += 2.0 * r;
  return s / static_cast<double>(radii.size());
}

double slab_porosity(std::span<const Vec3> centers, std::span<const double> radii, double period_x,
                     double period_z, double y0, double y1) {
  if (!(y1 > y0)) return std::numeric_limits<double>::quiet_NaN();
  // Volume of a sphere of radius r below the plane at height t above its centre, up to a constant.
  auto prim = [](double r, double t) { return kPi * (r * r * t - t * t * t / 3.0); };
  double vs = 0.0;
  for (std::size_t i = 0; i < centers.size(); ++i) {
    const double r = radii[i], c = centers[i].y;
    const double a = std::max(y0, c - r), b = std::min(y1, c + r);
    if (b > a) vs += prim(r, b - c) - prim(r, a - c);
  }
  return 1.0 - vs / (period_x * period_z * (y1 - y0));
}

double layer_porosity(std::span<const Vec3> centers, std::span<const double> radii,
                      double period_x, double period_z) {
  const double D = mean_diameter(radii);
  const double top = bed_height(centers, radii, period_x, period_z, D);
  return slab_porosity(centers, radii, period_x, period_z, D, top - D);
}

}  // namespace fluidize::measure
