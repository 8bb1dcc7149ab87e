// Small test packings for the pfv tests: a dilated, jittered FCC lattice in a periodic box (no
// overlaps, porosity set by the dilation), with a ±2 % radius spread like the paper's beads, and
// the same lattice inside walls.
#pragma once

#include <array>
#include <cmath>
#include <span>
#include <vector>

#include "core/packing.hpp"
#include "core/rng.hpp"
#include "pfv/geometry.hpp"

namespace fluidize::pfv::testing {

/// nx * ny * nz FCC unit cells (4 spheres each) of mean diameter d; lattice dilated by
/// `dilation` (1 = touching), positions jittered by up to `jitter` * d. Bottom layer almost touching y = 0.
inline Packing fcc_packing(int nx, int ny, int nz, double d, double dilation, double jitter,
                           std::uint64_t seed) {
  Packing p;
  const double a = std::sqrt(2.0) * d * dilation;  // cubic FCC cell edge
  p.period_x = nx * a;
  p.period_z = nz * a;
  Rng rng(seed);
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k)
        for (const auto& b : basis) {
          const double r = 0.5 * d * (1.0 + 0.02 * rng.uniform(-1.0, 1.0));
          Vec3 c{(i + b[0] + 0.25) * a, (j + b[1]) * a + 0.53 * d, (k + b[2] + 0.25) * a};
          c.x += jitter * d * rng.uniform(-1.0, 1.0);
          c.y += jitter * d * rng.uniform(-1.0, 1.0);
          c.z += jitter * d * rng.uniform(-1.0, 1.0);
          c.x -= p.period_x * std::floor(c.x / p.period_x);
          c.z -= p.period_z * std::floor(c.z / p.period_z);
          p.centers.push_back(c);
          p.radii.push_back(r);
        }
  return p;
}

/// The same lattice between walls on the axes where `walled_x` / `walled_z`: along such an axis
/// the lattice starts 0.525 d from the wall at 0 and the box ends 0.525 d past its last sphere
/// (no sphere touches a wall). period_x / period_z are then the wall distances.
inline Packing fcc_walled_packing(int nx, int ny, int nz, double d, double dilation, double jitter,
                                  std::uint64_t seed, bool walled_x, bool walled_z) {
  Packing p = fcc_packing(nx, ny, nz, d, dilation, jitter, seed);
  const double a = std::sqrt(2.0) * d * dilation;
  const double gap = 0.525 * d;
  auto unwrap = [&](double v, double period) {
    // lattice coordinate (i + b + 0.25) a, jittered; map back to (i + b) a + gap
    double u = v - 0.25 * a;
    if (u < -0.5 * a) u += period;
    return u + gap;
  };
  if (walled_x) {
    for (auto& c : p.centers) c.x = unwrap(c.x, p.period_x);
    p.period_x = (nx - 0.5) * a + 2 * gap;
  }
  if (walled_z) {
    for (auto& c : p.centers) c.z = unwrap(c.z, p.period_z);
    p.period_z = (nz - 0.5) * a + 2 * gap;
  }
  return p;
}

/// A pore graph without spheres: an n x n x n lattice, 6 neighbours, periodic in x and z, the top
/// layer (j = n - 1) held at p = 0, conductances 10^U(-6, 0) drawn from `rng` (six decades: METIS
/// then gives supernodes of every width and the matrix is badly conditioned).
inline detail::Geometry high_contrast_lattice(int n, Rng& rng) {
  detail::Geometry g;
  auto id = [n](int i, int j, int k) { return (i * n + j) * n + k; };
  g.vertex.assign(static_cast<std::size_t>(n * n * n), {0, 0, 0, 0});
  g.kind.assign(g.vertex.size(), detail::PoreKind::interior);
  g.center.assign(g.vertex.size(), Vec3{});
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const auto c = static_cast<std::size_t>(id(i, j, k));
        g.center[c] = Vec3{double(i), double(j), double(k)};
        if (j == n - 1) g.kind[c] = detail::PoreKind::top;
        const int nb[3] = {id((i + 1) % n, j, k), j + 1 < n ? id(i, j + 1, k) : -1, id(i, j, (k + 1) % n)};
        for (int m : nb) {
          if (m < 0) continue;
          g.throat_pore.push_back({static_cast<int>(c), m});
          g.conductance.push_back(std::pow(10.0, rng.uniform(-6.0, 0.0)));
        }
      }
  return g;
}

/// Net outflow of every pore through the throats (pore pairs `pores`, conductances `g`):
/// out_i = sum over the throats of pore i of g (p_i - p_j), i.e. (A p)_i of the pressure matrix.
inline std::vector<double> throat_sum(std::span<const std::array<int, 2>> pores, std::span<const double> g,
                                      const std::vector<double>& p) {
  std::vector<double> out(p.size(), 0.0);
  for (std::size_t t = 0; t < pores.size(); ++t) {
    const auto a = static_cast<std::size_t>(pores[t][0]);
    const auto b = static_cast<std::size_t>(pores[t][1]);
    const double q = g[t] * (p[a] - p[b]);
    out[a] += q;
    out[b] -= q;
  }
  return out;
}

/// Net outflow of every pore of a geometry: continuity says it equals source - rate in every
/// free pore.
inline std::vector<double> throat_outflow(const detail::Geometry& g, const std::vector<double>& p) {
  return throat_sum(g.throat_pore, g.conductance, p);
}

}  // namespace fluidize::pfv::testing
