// Coarse-grained fields on an (x, y) grid averaged over the depth z, in the manner of
// Weinhart et al. 2012 (Granular Matter 14:289) and MercuryDPM's coarse-graining: every point
// quantity q_i at x_i is spread with a Gaussian kernel of standard deviation w,
//   Q(x, y) = Σ_i q_i W(x − x_i, y − y_i) / s,   W = exp(−(Δx² + Δy²)/(2 w²)) / (2π w²),
// the integral over z of the 3D kernel divided by the depth s. Periodic in x (or mirrored at the
// walls x = 0 and l of a walled box, like the bottom below); the kernel is cut
// at 5 w; along y, the parts of the kernel beyond the bottom wall y = 0 and the top plane
// y = y_top are reflected back into the domain (mirror images), so each point's weight inside
// 0 ≤ y ≤ y_top is exactly one and a cell a few w from a wall is not biased by the wall. The grid values are CELL AVERAGES of Q, computed exactly
// from erf differences, so Σ_cells Q · (hx hy s) = Σ_i q_i to round-off.
//
// Density fields (solid fraction, stress) are Σ q_i w_ic / (hx hy s); ratio fields (velocity,
// Laguerre porosity, pore pressure) are Σ a_i q_i w_ic / Σ a_i w_ic with a weight a_i (mass,
// cell volume, pore volume), so a uniform q is reproduced exactly wherever a point is near.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/vec3.hpp"

namespace fluidize::measure {

/// Cells [i hx, (i+1) hx) x [j hy, (j+1) hy), i < nx, j < ny; row j = 0 on the bottom wall.
/// The physical domain is 0 ≤ y ≤ y_top (ny hy ≥ y_top: the last row may reach above it).
struct GridSpec {
  int nx = 0, ny = 0;
  double hx = 0.0, hy = 0.0;
  double period_x = 0.0;  ///< l [m]
  double depth = 0.0;     ///< s [m] (the z-average divides by it)
  double y_top = 0.0;     ///< top of the domain [m]
  bool periodic_x = true; ///< false: walls at x = 0 and x = period_x (mirrored like the bottom)
  [[nodiscard]] std::size_t cells() const { return static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny); }
  [[nodiscard]] std::size_t index(int i, int j) const { return static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(i); }
  [[nodiscard]] double x_centre(int i) const { return (i + 0.5) * hx; }
  [[nodiscard]] double y_centre(int j) const { return (j + 0.5) * hy; }
};

/// nx = max(1, round(period_x / spacing)) cells across the period, rows of exactly `spacing`
/// (so that grids of different heights share their rows), ny = ceil(y_top / spacing).
/// Throws std::invalid_argument unless every argument is > 0.
GridSpec make_grid(double period_x, double depth, double y_top, double spacing, bool periodic_x = true);

/// Per-point factors that turn the z-averaged maps into maps of the vertical slab through z = z0
/// (the plane of a disc orifice's centre): s · g(z_p − z0), g the normalised 1D Gaussian of
/// standard deviation `width` summed over the images of the point (mirror images at the walls
/// z = 0 and s when `periodic_z` is false, periodic images otherwise). A density whose values are
/// multiplied by them is Σ q W(x − x_p, y − y_p) g(z_p − z0): the 3D Gaussian kernel evaluated on
/// that plane; a ratio field takes them as a factor of its weights. The mean of a point's factor
/// over z0 in [0, s] is one (its images tile the line; to the 5 w cut-off's 6e-7), so a field uniform in z has the
/// same slab and z-averaged maps. Throws std::invalid_argument unless width, depth > 0.
std::vector<double> slab_weights(std::span<const Vec3> points, double z0, double width, double depth, bool periodic_z);

/// Kernel weights of a set of points on a grid, computed once and applied to any number of
/// quantities carried by those points.
/// out[i] = erf(x[i]) for i < n, vectorized where the C library has a vector erf (glibc's
/// libmvec: within 2 ulp of std::erf; a value depends on x and the CPU's vector width only, not
/// on its place in the batch); std::erf without it.
void erf_batch(const double* x, double* out, std::size_t n);

class CoarseGrainer {
 public:
  /// `width` = w [m] > 0. Points may lie anywhere in x (wrapped) and in [0, y_top] in y
  /// (clamped). `threads` compute the weights here and apply them in density() and ratio()
  /// (each thread owns its points here, a band of rows there: the same values for any count).
  /// Throws std::invalid_argument on a bad width or grid.
  CoarseGrainer(const GridSpec& grid, double width, std::span<const Vec3> points, int threads = 1);

  [[nodiscard]] const GridSpec& grid() const { return grid_; }
  [[nodiscard]] std::size_t points() const { return start_.size(); }
  /// Threads of the next density() and ratio() calls (the same values for any count).
  void set_threads(int threads) { threads_ = threads < 1 ? 1 : threads; }

  /// Density of `k` quantities at once: values[p * k + f] is quantity f of point p; result
  /// [f * cells + cell] = Σ_p values w_pc / (hx hy depth).
  [[nodiscard]] std::vector<double> density(std::span<const double> values, int k = 1) const;

  /// Ratio fields: result[f * cells + cell] = Σ_p a_p q_pf w_pc / Σ_p a_p w_pc for f < k, and
  /// `empty` where the denominator is 0 (no point within the cut-off). Also returns, when
  /// `weight_density` is given, Σ_p a_p w_pc / (hx hy depth).
  [[nodiscard]] std::vector<double> ratio(std::span<const double> weights, std::span<const double> values,
                                          int k, double empty, std::vector<double>* weight_density = nullptr) const;

 private:
  template <typename F>
  void each_row(F&& f) const;  // f(point, first cell, wx, count, wy) for each run of a row
  GridSpec grid_;
  int threads_ = 1;
  // per point: first column (may wrap), count of columns, first row, count of rows, and the
  // offsets of its weights in wx_/wy_
  std::vector<std::int32_t> i0_, ni_, j0_, nj_;
  std::vector<std::size_t> start_, ystart_;
  std::vector<double> wx_, wy_;
};

}  // namespace fluidize::measure
