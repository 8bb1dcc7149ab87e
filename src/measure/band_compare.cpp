#include "measure/band_compare.hpp"

#include <algorithm>
#include <cmath>

namespace fluidize::measure {

BandBins bin_band_comparison(std::span<const Vec3> pore_centers, std::span<const double> pore_volumes,
                             std::span<const double> pore_pressures, std::span<const int> pore_kinds,
                             double x0, double period_x, double height, double scale,
                             const analytic::Band& band, int nbx, int nby) {
  BandBins out;
  out.nbx = nbx;
  out.nby = nby;
  const auto n = static_cast<std::size_t>(nbx * nby);
  out.volume.assign(n, 0.0);
  out.p_numeric.assign(n, 0.0);
  out.p_analytic.assign(n, 0.0);
  for (std::size_t c = 0; c < pore_centers.size(); ++c) {
    if (pore_kinds[c] == 2) continue;
    const Vec3& x = pore_centers[c];
    double xs = (x.x - x0) / period_x;
    xs -= std::round(xs);
    const double ys = std::clamp(x.y / height, 0.0, 1.0);
    const int bx = std::min(nbx - 1, static_cast<int>((xs + 0.5) * nbx));
    const int by = std::min(nby - 1, static_cast<int>(ys * nby));
    const auto b = out.index(bx, by);
    const double v = pore_volumes[c];
    out.volume[b] += v;
    out.p_numeric[b] += v * pore_pressures[c];
    out.p_analytic[b] += v * scale * analytic::band_pressure(band, xs, ys);
  }
  for (std::size_t b = 0; b < n; ++b)
    if (out.volume[b] > 0) {
      out.p_numeric[b] /= out.volume[b];
      out.p_analytic[b] /= out.volume[b];
    }
  return out;
}

}  // namespace fluidize::measure
