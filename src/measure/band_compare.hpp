// Comparison of a pore-scale pressure field with the closed-form band solution (the paper's
// figures 13 and 14): pore pressures and the analytic field at the same pore centres are averaged,
// weighted by pore volume, over an (x*, y*) grid of bins. Plain arrays in, so it serves the
// permeability verb and the PFV verification test alike without knowing the pfv module.
#pragma once

#include <span>
#include <vector>

#include "analytic/band.hpp"
#include "core/vec3.hpp"

namespace fluidize::measure {

struct BandBins {
  int nbx = 0, nby = 0;           ///< bins along x* in [-1/2, 1/2] and y* in [0, 1]
  std::vector<double> volume;     ///< pore volume in each bin [m^3] (0: empty bin)
  std::vector<double> p_numeric;  ///< volume-weighted mean pore pressure [Pa]
  std::vector<double> p_analytic; ///< volume-weighted mean of scale * p*(x*, y*) [Pa]

  [[nodiscard]] std::size_t index(int bx, int by) const { return static_cast<std::size_t>(by * nbx + bx); }
  [[nodiscard]] double x_centre(int bx) const { return (bx + 0.5) / nbx - 0.5; }
  [[nodiscard]] double y_centre(int by) const { return (by + 0.5) / nby; }
};

/// Pores of kind 2 (the p = 0 top) are skipped. x* = (x − x0)/period_x wrapped into [−1/2, 1/2),
/// y* = y/height clamped to [0, 1]; the analytic pressure is `scale` · p*(x*, y*) of `band`
/// (scale = q/K, so that `band` is made with q*_k = 1).
BandBins bin_band_comparison(std::span<const Vec3> pore_centers, std::span<const double> pore_volumes,
                             std::span<const double> pore_pressures, std::span<const int> pore_kinds,
                             double x0, double period_x, double height, double scale,
                             const analytic::Band& band, int nbx, int nby);

}  // namespace fluidize::measure
