#include "measure/reading.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "measure/bed.hpp"

namespace fluidize::measure {

namespace {

/// Cells marked 1 in `mask` whose centre lies in the aperture (nearest image when periodic in x;
/// at least the cell under the aperture centre when it is narrower than a cell), in the bottom
/// row and the rows whose centre lies below `seed_height`.
std::vector<std::size_t> inlet_seeds(const GridSpec& grid, const std::vector<std::uint8_t>& mask, double x0, double width,
                                     double seed_height = 0.0) {
  std::vector<std::size_t> seeds;
  for (int j = 0; j < grid.ny && (j == 0 || grid.y_centre(j) < seed_height); ++j)
    for (int i = 0; i < grid.nx; ++i) {
      double dx = grid.x_centre(i) - x0;
      if (grid.periodic_x) dx -= grid.period_x * std::round(dx / grid.period_x);
      const std::size_t c = grid.index(i, j);
      if (std::abs(dx) <= 0.5 * std::max(width, grid.hx) && mask[c] == 1) seeds.push_back(c);
    }
  return seeds;
}

/// Flood fill from the cells on `stack` (already marked) over the cells of rows < nrows for which
/// open(cell) holds, 4-neighbour, periodic in x unless the grid is walled. Returns the highest
/// row reached (-1 when the stack was empty).
template <typename Open>
int flood_from(const GridSpec& grid, std::vector<std::size_t>& stack, std::vector<std::uint8_t>& mark, int nrows,
               Open&& open) {
  int top = -1;
  while (!stack.empty()) {
    const std::size_t c = stack.back();
    stack.pop_back();
    const int i = static_cast<int>(c % static_cast<std::size_t>(grid.nx));
    const int j = static_cast<int>(c / static_cast<std::size_t>(grid.nx));
    top = std::max(top, j);
    const int nb[4][2] = {{(i + 1) % grid.nx, j}, {(i + grid.nx - 1) % grid.nx, j}, {i, j + 1}, {i, j - 1}};
    for (int k = 0; k < 4; ++k) {
      const auto& q = nb[k];
      if (q[1] < 0 || q[1] >= nrows) continue;
      if (!grid.periodic_x && ((k == 0 && i == grid.nx - 1) || (k == 1 && i == 0))) continue;  // a wall
      const std::size_t d = grid.index(q[0], q[1]);
      if (!mark[d] && open(d)) {
        mark[d] = 1;
        stack.push_back(d);
      }
    }
  }
  return top;
}

// The regime and cavity height of a zone flooded from the inlet to row `top` (-1: nothing
// connected; `reaches_top`: the zone crosses the bed's top row, a chimney).
template <class Zone>
void classify(Zone& z, const GridSpec& grid, int top, bool reaches_top, double height) {
  if (top < 0) {
    z.regime = Regime::static_expansion;
  } else if (reaches_top) {
    z.regime = Regime::chimney;
    z.cavity_height = height;
  } else {
    z.regime = Regime::cavity;
    z.cavity_height = grid.y_centre(top);
  }
  z.cavity_ratio = height > 0 ? z.cavity_height / height : 0.0;
}

}  // namespace

const char* regime_name(Regime r) {
  switch (r) {
    case Regime::static_expansion: return "static/expansion";
    case Regime::cavity: return "cavity";
    case Regime::chimney: return "chimney";
  }
  return "?";
}

FluidizedZone fluidized_zone(const GridSpec& grid, std::span<const double> sigma_yy,
                             const GridSpec& grid0, std::span<const double> sigma_yy0,
                             const ZoneParams& p) {
  if (grid.nx != grid0.nx || std::abs(grid.hx - grid0.hx) > 1e-12 * grid.hx ||
      std::abs(grid.hy - grid0.hy) > 1e-12 * grid.hy)
    throw std::invalid_argument("fluidized_zone: the grid and the reference grid differ in columns or rows");
  if (sigma_yy.size() != grid.cells() || sigma_yy0.size() != grid0.cells())
    throw std::invalid_argument("fluidized_zone: field sizes differ from their grids");
  FluidizedZone z;
  const std::size_t nc = grid.cells();
  z.fluidized.assign(nc, 2);
  z.connected.assign(nc, 0);
  z.ratio.assign(nc, 0.0);
  const double y_eval = p.height - p.margin;
  int rows = 0;
  for (int j = 0; j < grid.ny && j < grid0.ny; ++j)
    if (grid.y_centre(j) <= y_eval) rows = j + 1;
  z.evaluated_rows = rows;
  std::size_t nflu = 0, neval = 0;
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < grid.nx; ++i) {
      const std::size_t c = grid.index(i, j);
      const double s0 = sigma_yy0[grid0.index(i, j)];
      z.ratio[c] = s0 > 0.0 ? sigma_yy[c] / s0 : 0.0;
      const bool f = s0 > 0.0 ? z.ratio[c] < p.threshold : false;
      z.fluidized[c] = f ? 1 : 0;
      ++neval;
      if (f) ++nflu;
    }
  z.fluidized_fraction = neval ? static_cast<double>(nflu) / static_cast<double>(neval) : 0.0;
  if (rows == 0) return z;
  std::vector<std::size_t> seeds = inlet_seeds(grid, z.fluidized, p.x0, p.width);
  for (std::size_t c : seeds) z.connected[c] = 1;
  std::vector<std::size_t> stack = seeds;
  auto flood = [&](std::vector<std::uint8_t>& mark, int nrows, auto&& open) {
    return flood_from(grid, stack, mark, nrows, open);
  };
  const int top_row = flood(z.connected, rows, [&](std::size_t d) { return z.fluidized[d] == 1; });
  // chimney test: fluidized or sigma'_yy < threshold sigma'0, over the rows of the bed
  z.chimney.assign(nc, 0);
  int bed_rows = 0;
  for (int j = 0; j < grid.ny; ++j)
    if (grid.y_centre(j) <= p.height) bed_rows = j + 1;
  bool chimney = false;
  if (p.sigma0 > 0 && top_row >= 0 && bed_rows > 0) {
    for (std::size_t c : seeds) z.chimney[c] = 1;
    stack = seeds;
    const double weak = p.threshold * p.sigma0;
    const int top_chimney = flood(z.chimney, bed_rows, [&](std::size_t d) {
      return z.fluidized[d] == 1 || sigma_yy[d] < weak;
    });
    chimney = top_chimney == bed_rows - 1;
  }
  classify(z, grid, top_row, chimney, p.height);
  return z;
}

MotionZone moving_zone(const GridSpec& grid, std::span<const double> speed, const MotionParams& p) {
  if (speed.size() != grid.cells()) throw std::invalid_argument("moving_zone: the speed map does not match its grid");
  MotionZone z;
  const std::size_t nc = grid.cells();
  z.moving.assign(nc, 0);
  z.connected.assign(nc, 0);
  int bed_rows = 0;
  for (int j = 0; j < grid.ny; ++j)
    if (grid.y_centre(j) <= p.height) bed_rows = j + 1;
  for (int j = 0; j < bed_rows; ++j)
    for (int i = 0; i < grid.nx; ++i) {
      const std::size_t c = grid.index(i, j);
      z.moving[c] = speed[c] > p.threshold ? 1 : 0;
    }
  if (bed_rows == 0) return z;
  std::vector<std::size_t> stack = inlet_seeds(grid, z.moving, p.x0, p.width, p.seed_height);
  for (std::size_t c : stack) z.connected[c] = 1;
  const int top = flood_from(grid, stack, z.connected, bed_rows, [&](std::size_t d) { return z.moving[d] == 1; });
  classify(z, grid, top, top == bed_rows - 1, p.height);
  return z;
}

ColumnPeak column_porosity_peak(std::span<const Vec3> centers, std::span<const double> radii,
                                double period_x, double period_z, double x0, double width,
                                double y_lo, double y_hi, double bin, bool periodic_x) {
  ColumnPeak out;
  if (!(bin > 0) || !(y_hi > y_lo) || !(width > 0)) return out;
  const int nb = std::max(1, static_cast<int>(std::floor((y_hi - y_lo) / bin)));
  const double h = (y_hi - y_lo) / nb;
  const double w = std::min(width, period_x);
  std::vector<double> solid(static_cast<std::size_t>(nb), 0.0);
  const double half = 0.5 * w;
  for (std::size_t i = 0; i < centers.size(); ++i) {
    const double r = radii[i];
    const Vec3& c = centers[i];
    if (c.y + r <= y_lo || c.y - r >= y_hi) continue;
    double dx = c.x - x0;
    if (periodic_x) dx -= period_x * std::floor(dx / period_x + 0.5);
    for (int k = periodic_x ? -1 : 0; k <= (periodic_x ? 1 : 0); ++k) {
      const double xc = dx + k * period_x;
      if (xc + r <= -half || xc - r >= half) continue;
      const int b0 = std::clamp(static_cast<int>(std::floor((c.y - r - y_lo) / h)), 0, nb - 1);
      const int b1 = std::clamp(static_cast<int>(std::floor((c.y + r - y_lo) / h)), 0, nb - 1);
      for (int b = b0; b <= b1; ++b)
        solid[static_cast<std::size_t>(b)] +=
            sphere_slab_volume({xc, c.y, 0.0}, r, -half, half, y_lo + b * h, y_lo + (b + 1) * h);
    }
  }
  const double vol = w * period_z * h;
  out.porosity = -1.0;
  for (int b = 0; b < nb; ++b) {
    const double n = 1.0 - solid[static_cast<std::size_t>(b)] / vol;
    if (n > out.porosity) {
      out.porosity = n;
      out.height = y_lo + (b + 0.5) * h;
    }
  }
  return out;
}

int count_rises(std::span<const double> heights, double rise, double slack) {
  // A rise: the height climbs `rise` above the lowest value since the last fall, never falling
  // more than `slack` below its running maximum on the way. After a counted rise, the next one
  // needs a fall first (a bubble reaching the surface, the next appearing below).
  int rises = 0;
  if (heights.empty()) return 0;
  double lo = heights[0], hi = heights[0];
  bool counted = false;
  for (std::size_t k = 1; k < heights.size(); ++k) {
    const double h = heights[k];
    if (h < hi - slack) {
      lo = h;
      hi = h;
      counted = false;
      continue;
    }
    hi = std::max(hi, h);
    if (!counted && hi - lo >= rise) {
      ++rises;
      counted = true;
    }
  }
  return rises;
}

double level_fluctuation(std::span<const double> values) {
  const std::size_t n = values.size(), a = n / 2;
  if (n - a < 2) return 0.0;
  double m = 0.0;
  for (std::size_t k = a; k < n; ++k) m += values[k];
  m /= static_cast<double>(n - a);
  double v = 0.0;
  for (std::size_t k = a; k < n; ++k) v += (values[k] - m) * (values[k] - m);
  return std::sqrt(v / static_cast<double>(n - a));
}

bool is_bubbling(Regime regime, int rises, double p_fluctuation, const BubbleParams& p) {
  return regime == Regime::chimney && rises >= p.min_rises && p_fluctuation >= p.min_p_std;
}

}  // namespace fluidize::measure
