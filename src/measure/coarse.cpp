#include "measure/coarse.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#if FLUIDIZE_HAVE_MVEC
#include <immintrin.h>
#endif

namespace fluidize::measure {

namespace {

constexpr double kCutoff = 5.0;  // kernel cut at 5 w (tail mass 6e-7 before renormalisation)

#if FLUIDIZE_HAVE_MVEC
// glibc's vector erf (libmvec, glibc >= 2.35; the x86-64 vector ABI's names): 4 lanes on AVX2,
// 2 on SSE. Measured on this machine against std::erf over [-6, 6]: within 2 ulp, 6x (AVX2) and
// 3.5x (SSE) faster than the scalar call (14 ns).
extern "C" __m256d _ZGVdN4v_erf(__m256d);
extern "C" __m128d _ZGVbN2v_erf(__m128d);

// The last elements of a batch go through the same vector call, padded: a value depends on x
// only, not on its place in the batch.
__attribute__((target("avx2"))) void erf_avx2(const double* x, double* out, std::size_t n) {
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) _mm256_storeu_pd(out + i, _ZGVdN4v_erf(_mm256_loadu_pd(x + i)));
  if (i == n) return;
  alignas(32) double in[4] = {0.0, 0.0, 0.0, 0.0}, res[4];
  for (std::size_t k = i; k < n; ++k) in[k - i] = x[k];
  _mm256_store_pd(res, _ZGVdN4v_erf(_mm256_load_pd(in)));
  for (std::size_t k = i; k < n; ++k) out[k] = res[k - i];
}

void erf_sse(const double* x, double* out, std::size_t n) {
  std::size_t i = 0;
  for (; i + 2 <= n; i += 2) _mm_storeu_pd(out + i, _ZGVbN2v_erf(_mm_loadu_pd(x + i)));
  if (i == n) return;
  alignas(16) double in[2] = {x[i], 0.0}, res[2];
  _mm_store_pd(res, _ZGVbN2v_erf(_mm_load_pd(in)));
  out[i] = res[0];
}

const bool kAvx2 = __builtin_cpu_supports("avx2");
#endif

/// out[k] = erf((e_k - c) s) at the cell edges e_k = clamp((i0 + k) h, a, b), k < n, plus the
/// kernel's images mirrored at 0 (centre -c) when `lo` and at `len` (centre 2 len - c) when `hi`,
/// in that order; one erf_batch over the blocks [direct, at 0, at len] that count. arg and val
/// are scratch.
void mirrored_edge_erf(int i0, double h, double a, double b, double c, double len, bool lo, bool hi, double s,
                       std::size_t n, std::vector<double>& arg, std::vector<double>& val, double* out) {
  arg.resize(3 * n);
  val.resize(3 * n);
  for (std::size_t k = 0; k < n; ++k) {
    const double e = std::clamp((i0 + static_cast<int>(k)) * h, a, b);
    arg[k] = (e - c) * s;
    arg[n + k] = (e + c) * s;
    arg[2 * n + k] = (e - (2.0 * len - c)) * s;
  }
  erf_batch(arg.data(), val.data(), (hi ? 3 : lo ? 2 : 1) * n);
  for (std::size_t k = 0; k < n; ++k) {
    double v = val[k];
    if (lo) v += val[n + k];
    if (hi) v += val[2 * n + k];
    out[k] = v;
  }
}

}  // namespace

void erf_batch(const double* x, double* out, std::size_t n) {
#if FLUIDIZE_HAVE_MVEC
  if (kAvx2) {
    erf_avx2(x, out, n);
  } else {
    erf_sse(x, out, n);
  }
#else
  for (std::size_t i = 0; i < n; ++i) out[i] = std::erf(x[i]);
#endif
}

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

CoarseGrainer::CoarseGrainer(const GridSpec& grid, double width, std::span<const Vec3> points, int threads)
    : grid_(grid), threads_(threads < 1 ? 1 : threads) {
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
  // A point's footprint: x and y in the domain, the columns ia..ib (unwrapped when periodic) and
  // the rows ja..jb its kernel overlaps (x: [x - cut, x + cut], clipped at the walls of a walled
  // box; y: [max(0, y - cut), min(y_top, y + cut)]).
  struct Footprint {
    double x, y;
    int ia, ib, ja, jb;
  };
  auto footprint = [&](std::size_t p) {
    Footprint f{};
    f.x = grid.periodic_x ? points[p].x - l * std::floor(points[p].x / l) : std::clamp(points[p].x, 0.0, l);
    f.y = std::clamp(points[p].y, 0.0, grid.y_top);
    if (grid.periodic_x) {
      f.ia = static_cast<int>(std::floor((f.x - cut) / grid.hx));
      f.ib = static_cast<int>(std::floor((f.x + cut) / grid.hx));
    } else {
      f.ia = std::clamp(static_cast<int>(std::floor(std::max(0.0, f.x - cut) / grid.hx)), 0, grid.nx - 1);
      f.ib = std::clamp(static_cast<int>(std::floor(std::min(l, f.x + cut) / grid.hx)), 0, grid.nx - 1);
    }
    const double ya = std::max(0.0, f.y - cut), yb = std::min(grid.y_top, f.y + cut);
    f.ja = std::clamp(static_cast<int>(std::floor(ya / grid.hy)), 0, grid.ny - 1);
    f.jb = std::clamp(static_cast<int>(std::floor(yb / grid.hy)), 0, grid.ny - 1);
    return f;
  };
  // pass 1: the counts and offsets of every point's weights (serial, cheap)
  std::size_t nwx = 0, nwy = 0;
  for (std::size_t p = 0; p < n; ++p) {
    const Footprint f = footprint(p);
    const int cols = grid.periodic_x ? std::min(f.ib - f.ia + 1, grid.nx) : f.ib - f.ia + 1;
    start_[p] = nwx;
    ystart_[p] = nwy;
    ni_[p] = cols;
    nj_[p] = f.jb - f.ja + 1;
    i0_[p] = grid.periodic_x ? ((f.ia % grid.nx) + grid.nx) % grid.nx : f.ia;
    j0_[p] = f.ja;
    nwx += static_cast<std::size_t>(cols);
    nwy += static_cast<std::size_t>(nj_[p]);
  }
  wx_.assign(nwx, 0.0);
  wy_.assign(nwy, 0.0);
  // pass 2: the weights, the Gaussian mass of each cell from erf at its edges; each point writes
  // only its own slots, so the threads share nothing
  const long np = static_cast<long>(n);
#pragma omp parallel num_threads(threads_) if (threads_ > 1 && n > 256)
  {
    std::vector<double> ex, ey;     // erf at the cell edges of one point
    std::vector<double> arg, val;   // the arguments of those erf and their values, in one batch
#pragma omp for schedule(static)
    for (long q = 0; q < np; ++q) {
      const auto p = static_cast<std::size_t>(q);
      const Footprint f = footprint(p);
      const double x = f.x, y = f.y;
      double* wx = wx_.data() + start_[p];
      const int ia = f.ia, ib = f.ib;
      ex.resize(static_cast<std::size_t>(ib - ia + 2));
      double total = 0.0;
      if (!grid.periodic_x) {  // walls at 0 and l: the kernel reflected at both, like y below
        const double xa = std::max(0.0, x - cut), xb = std::min(l, x + cut);
        const bool lo_w = x < cut, hi_w = l - x < cut;
        mirrored_edge_erf(ia, grid.hx, xa, xb, x, l, lo_w, hi_w, s, ex.size(), arg, val, ex.data());
        for (int k = 0; k <= ib - ia; ++k) {
          const double m = ex[static_cast<std::size_t>(k) + 1] - ex[static_cast<std::size_t>(k)];
          wx[k] = m;
          total += m;
        }
        for (int k = 0; k < ni_[p]; ++k) wx[k] = total > 0 ? wx[k] / total : 0.0;
      } else {
        // a kernel wider than the period folds onto the nx columns
        const int span_cells = ni_[p];
        arg.resize(ex.size());
        for (std::size_t k = 0; k < ex.size(); ++k)
          arg[k] = (std::clamp((ia + static_cast<int>(k)) * grid.hx, x - cut, x + cut) - x) * s;
        erf_batch(arg.data(), ex.data(), ex.size());
        for (int k = 0; k <= ib - ia; ++k) {
          const double m = ex[static_cast<std::size_t>(k) + 1] - ex[static_cast<std::size_t>(k)];
          wx[k % span_cells] += m;
          total += m;
        }
        for (int k = 0; k < span_cells; ++k) wx[k] /= total;
      }
      // y: the kernel's parts beyond the bottom wall and the top plane are reflected back into
      // the domain (images at -y and at 2 y_top - y), then the weights are scaled to sum to one
      // (the reflected images' own tails)
      const double ya = std::max(0.0, y - cut), yb = std::min(grid.y_top, y + cut);
      const int ja = f.ja, jb = f.jb;
      const bool low = y < cut, high = grid.y_top - y < cut;
      ey.resize(static_cast<std::size_t>(jb - ja + 2));
      mirrored_edge_erf(ja, grid.hy, ya, yb, y, grid.y_top, low, high, s, ey.size(), arg, val, ey.data());
      double* wy = wy_.data() + ystart_[p];
      double ytotal = 0.0;
      for (int k = 0; k <= jb - ja; ++k) {
        const double m = ey[static_cast<std::size_t>(k) + 1] - ey[static_cast<std::size_t>(k)];
        wy[k] = m;
        ytotal += m;
      }
      for (int k = 0; k < nj_[p]; ++k) wy[k] = ytotal > 0 ? wy[k] / ytotal : 0.0;
    }
  }
}

template <typename F>
void CoarseGrainer::each_row(F&& f) const {
  // Rows are split between the threads (thread t owns rows [lo_t, hi_t)); every cell is summed
  // by one thread, over the points in index order, so the sums do not depend on the thread count.
  const int nx = grid_.nx;
  const int ny = grid_.ny;
  const int parts = std::clamp(threads_, 1, std::max(1, ny));
#pragma omp parallel for schedule(static, 1) num_threads(parts) if (parts > 1)
  for (int t = 0; t < parts; ++t) {
    const int lo = static_cast<int>(static_cast<long>(ny) * t / parts);
    const int hi = static_cast<int>(static_cast<long>(ny) * (t + 1) / parts);
    for (std::size_t p = 0; p < start_.size(); ++p) {
      const double* wx = wx_.data() + start_[p];
      const double* wy = wy_.data() + ystart_[p];
      const int j0 = j0_[p];
      const int ja = std::max(lo, j0), jb = std::min(hi, j0 + nj_[p]);
      // the columns i0 .. i0 + ni - 1 wrap at nx: at most two contiguous runs
      const int i0 = i0_[p], n1 = std::min(ni_[p], nx - i0), n2 = ni_[p] - n1;
      for (int j = ja; j < jb; ++j) {
        const double wyj = wy[j - j0];
        if (wyj == 0.0) continue;
        const std::size_t row = static_cast<std::size_t>(j) * static_cast<std::size_t>(nx);
        f(p, row + static_cast<std::size_t>(i0), wx, n1, wyj);
        if (n2 > 0) f(p, row, wx + n1, n2, wyj);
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
  double* const o = out.data();
  // each cell gets w v with w = wx wy, the same products and order as one loop over the cells
  each_row([&](std::size_t p, std::size_t c, const double* __restrict wx, int len, double wyj) {
    const double* v = values.data() + p * uk;
    for (std::size_t f = 0; f < uk; ++f) {
      double* __restrict of = o + f * nc + c;
      const double vf = v[f];
      for (int i = 0; i < len; ++i) of[i] += (wx[i] * wyj) * vf;
    }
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
  double* const nu = num.data();
  double* const de = den.data();
  each_row([&](std::size_t p, std::size_t c, const double* __restrict wx, int len, double wyj) {
    const double a = weights[p];
    double* __restrict d = de + c;
    for (int i = 0; i < len; ++i) d[i] += a * (wx[i] * wyj);
    const double* v = values.data() + p * uk;
    for (std::size_t f = 0; f < uk; ++f) {
      double* __restrict nf = nu + f * nc + c;
      const double vf = v[f];
      for (int i = 0; i < len; ++i) nf[i] += (a * (wx[i] * wyj)) * vf;
    }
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
