#include "measure/coarse.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fluidize::measure {

namespace {

constexpr double kCutoff = 5.0;  // kernel cut at 5 w (tail mass 6e-7 before renormalisation)


}  // namespace

std::vector<double> slab_weights(std::span<const Vec3> points, double z0, double width, double depth, bool periodic_z) {
  if (!(width > 0) || !(depth > 0)) throw std::invalid_argument("slab_weights: width and depth must be > 0");
  const double inv2w2 = 1.0 / (2.0 * width * width);
  const double norm = depth / (std::sqrt(2.0 * std::acos(-1.0)) * width);
  const double cut = kCutoff * width;
  // images: z + k s (periodic) or 2 k s +- z (walls); enough of them to cover the cut-off
  const int kmax = static_cast<int>(std::ceil(cut / depth)) + 1;
  std::vector<double> out(points.size(), 0.0);
  for (std::size_t p = 0; p < points.size(); ++p) {
    const double z = periodic_z ? points[p].z - depth * std::floor(points[p].z / depth) : std::clamp(points[p].z, 0.0, depth);
    double sum = 0.0;
    auto add = [&](double zi) {
      const double d = zi - z0;
      if (std::abs(d) <= cut) sum += std::exp(-d * d * inv2w2);
    };
    for (int k = -kmax; k <= kmax; ++k) {
      if (periodic_z) {
        add(z + k * depth);
      } else {
        add(2.0 * k * depth + z);
        add(2.0 * k * depth - z);
      }
    }
    out[p] = norm * sum;
  }
  return out;
}

GridSpec make_grid(double period_x, double depth, double y_top, double spacing, bool periodic_x) {
  if (!(period_x > 0) || !(depth > 0) || !(y_top > 0) || !(spacing > 0))
    throw std::invalid_argument("make_grid: period, depth, top and spacing must be > 0");
  GridSpec g;
  g.period_x = period_x;
  g.depth = depth;
  g.y_top = y_top;
  g.periodic_x = periodic_x;
  g.nx = std::max(1, static_cast<int>(std::lround(period_x / spacing)));
  g.hx = period_x / g.nx;
  g.hy = spacing;
  g.ny = std::max(1, static_cast<int>(std::ceil(y_top / spacing - 1e-9)));
  return g;
}

CoarseGrainer::CoarseGrainer(const GridSpec& grid, double width, std::span<const Vec3> points)
    : grid_(grid) {
  if (!(width > 0)) throw std::invalid_argument("CoarseGrainer: kernel width must be > 0");
  if (grid.nx < 1 || grid.ny < 1 || !(grid.hx > 0) || !(grid.hy > 0) || !(grid.depth > 0) || !(grid.y_top > 0))
    throw std::invalid_argument("CoarseGrainer: bad grid");
  const std::size_t n = points.size();
  i0_.resize(n);
  ni_.resize(n);
  j0_.resize(n);
  nj_.resize(n);
  start_.resize(n);
  ystart_.resize(n);
  const double cut = kCutoff * width;
  const double l = grid.period_x;
  const double s = 1.0 / (std::sqrt(2.0) * width);
  wx_.reserve(n * static_cast<std::size_t>(std::min(grid.nx, static_cast<int>(2 * cut / grid.hx) + 2)));
  wy_.reserve(n * static_cast<std::size_t>(std::min(grid.ny, static_cast<int>(2 * cut / grid.hy) + 2)));
  std::vector<double> ex, ey;  // erf at the cell edges of one point
  for (std::size_t p = 0; p < n; ++p) {
    const double x = grid.periodic_x ? points[p].x - l * std::floor(points[p].x / l) : std::clamp(points[p].x, 0.0, l);
    const double y = std::clamp(points[p].y, 0.0, grid.y_top);
    if (!grid.periodic_x) {  // walls at 0 and l: the kernel reflected at both, like y below
      const double xa = std::max(0.0, x - cut), xb = std::min(l, x + cut);
      const int ia = std::clamp(static_cast<int>(std::floor(xa / grid.hx)), 0, grid.nx - 1);
      const int ib = std::clamp(static_cast<int>(std::floor(xb / grid.hx)), 0, grid.nx - 1);
      const bool lo_w = x < cut, hi_w = l - x < cut;
      ex.resize(static_cast<std::size_t>(ib - ia + 2));
      for (int k = 0; k <= ib - ia + 1; ++k) {
        const double e = std::clamp((ia + k) * grid.hx, xa, xb);
        double v = std::erf((e - x) * s);
        if (lo_w) v += std::erf((e + x) * s);
        if (hi_w) v += std::erf((e - (2.0 * l - x)) * s);
        ex[static_cast<std::size_t>(k)] = v;
      }
      start_[p] = wx_.size();
      double total = 0.0;
      for (int k = 0; k <= ib - ia; ++k) {
        const double m = ex[static_cast<std::size_t>(k) + 1] - ex[static_cast<std::size_t>(k)];
        wx_.push_back(m);
        total += m;
      }
      for (std::size_t q = start_[p]; q < wx_.size(); ++q) wx_[q] = total > 0 ? wx_[q] / total : 0.0;
      i0_[p] = ia;
      ni_[p] = ib - ia + 1;
    }
    // x: cells overlapping [x - cut, x + cut] (unwrapped indices ia..ib), the Gaussian mass of
    // each from erf at its edges; a kernel wider than the period folds onto the nx columns
    const int ia = static_cast<int>(std::floor((x - cut) / grid.hx));
    const int ib = static_cast<int>(std::floor((x + cut) / grid.hx));
    if (grid.periodic_x) {
      const int span_cells = std::min(ib - ia + 1, grid.nx);
      ex.resize(static_cast<std::size_t>(ib - ia + 2));
      for (int k = 0; k <= ib - ia + 1; ++k)
        ex[static_cast<std::size_t>(k)] = std::erf((std::clamp((ia + k) * grid.hx, x - cut, x + cut) - x) * s);
      start_[p] = wx_.size();
      wx_.resize(wx_.size() + static_cast<std::size_t>(span_cells), 0.0);
      double* wx = wx_.data() + start_[p];
      double total = 0.0;
      for (int k = 0; k <= ib - ia; ++k) {
        const double m = ex[static_cast<std::size_t>(k) + 1] - ex[static_cast<std::size_t>(k)];
        wx[k % span_cells] += m;
        total += m;
      }
      for (int k = 0; k < span_cells; ++k) wx[k] /= total;
      i0_[p] = ((ia % grid.nx) + grid.nx) % grid.nx;
      ni_[p] = span_cells;
    }
    // y: rows overlapping [max(0, y - cut), min(y_top, y + cut)]; the kernel's parts beyond the
    // bottom wall and the top plane are reflected back into the domain (images at -y and at
    // 2 y_top - y), then the weights are scaled to sum to one (the reflected images' own tails)
    const double ya = std::max(0.0, y - cut), yb = std::min(grid.y_top, y + cut);
    const int ja = std::clamp(static_cast<int>(std::floor(ya / grid.hy)), 0, grid.ny - 1);
    const int jb = std::clamp(static_cast<int>(std::floor(yb / grid.hy)), 0, grid.ny - 1);
    const bool low = y < cut, high = grid.y_top - y < cut;
    ey.resize(static_cast<std::size_t>(jb - ja + 2));
    for (int k = 0; k <= jb - ja + 1; ++k) {
      const double e = std::clamp((ja + k) * grid.hy, ya, yb);
      double v = std::erf((e - y) * s);
      if (low) v += std::erf((e + y) * s);
      if (high) v += std::erf((e - (2.0 * grid.y_top - y)) * s);
      ey[static_cast<std::size_t>(k)] = v;
    }
    ystart_[p] = wy_.size();
    double ytotal = 0.0;
    for (int k = 0; k <= jb - ja; ++k) {
      const double m = ey[static_cast<std::size_t>(k) + 1] - ey[static_cast<std::size_t>(k)];
      wy_.push_back(m);
      ytotal += m;
    }
    for (std::size_t q = ystart_[p]; q < wy_.size(); ++q) wy_[q] = ytotal > 0 ? wy_[q] / ytotal : 0.0;
    j0_[p] = ja;
    nj_[p] = jb - ja + 1;
  }
}

template <typename F>
void CoarseGrainer::each_weight(F&& f) const {
  const int nx = grid_.nx;
  for (std::size_t p = 0; p < start_.size(); ++p) {
    const double* wx = wx_.data() + start_[p];
    const double* wy = wy_.data() + ystart_[p];
    for (int jj = 0; jj < nj_[p]; ++jj) {
      const double wyj = wy[jj];
      if (wyj == 0.0) continue;
      const std::size_t row = static_cast<std::size_t>(j0_[p] + jj) * static_cast<std::size_t>(nx);
      int i = i0_[p];
      for (int ii = 0; ii < ni_[p]; ++ii) {
        f(p, row + static_cast<std::size_t>(i), wx[ii] * wyj);
        if (++i == nx) i = 0;
      }
    }
  }
}

std::vector<double> CoarseGrainer::density(std::span<const double> values, int k) const {
  const std::size_t nc = grid_.cells();
  if (k < 1 || values.size() != start_.size() * static_cast<std::size_t>(k))
    throw std::invalid_argument("CoarseGrainer::density: values must hold k per point");
  std::vector<double> out(nc * static_cast<std::size_t>(k), 0.0);
  const auto uk = static_cast<std::size_t>(k);
  each_weight([&](std::size_t p, std::size_t c, double w) {
    const double* v = values.data() + p * uk;
    for (std::size_t f = 0; f < uk; ++f) out[f * nc + c] += w * v[f];
  });
  const double inv = 1.0 / (grid_.hx * grid_.hy * grid_.depth);
  for (double& x : out) x *= inv;
  return out;
}

std::vector<double> CoarseGrainer::ratio(std::span<const double> weights, std::span<const double> values,
                                         int k, double empty, std::vector<double>* weight_density) const {
  const std::size_t nc = grid_.cells();
  if (k < 1 || weights.size() != start_.size() || values.size() != start_.size() * static_cast<std::size_t>(k))
    throw std::invalid_argument("CoarseGrainer::ratio: one weight and k values per point");
  const auto uk = static_cast<std::size_t>(k);
  std::vector<double> num(nc * uk, 0.0), den(nc, 0.0);
  each_weight([&](std::size_t p, std::size_t c, double w) {
    const double aw = weights[p] * w;
    den[c] += aw;
    const double* v = values.data() + p * uk;
    for (std::size_t f = 0; f < uk; ++f) num[f * nc + c] += aw * v[f];
  });
  for (std::size_t c = 0; c < nc; ++c)
    for (std::size_t f = 0; f < uk; ++f) num[f * nc + c] = den[c] > 0.0 ? num[f * nc + c] / den[c] : empty;
  if (weight_density) {
    const double inv = 1.0 / (grid_.hx * grid_.hy * grid_.depth);
    for (double& x : den) x *= inv;
    *weight_density = std::move(den);
  }
  return num;
}

}  // namespace fluidize::measure
