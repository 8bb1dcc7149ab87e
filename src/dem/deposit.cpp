// Deposition protocol and cloud generation (see deposit.hpp).
#include "dem/deposit.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

#include "core/constants.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"

namespace fluidize::dem {

Packing random_cloud(const DepositParams& p) {
  if (p.count < 1) throw std::invalid_argument("random_cloud: count must be >= 1");
  Rng rng(p.seed);
  const std::size_t n = static_cast<std::size_t>(p.count);
  Packing out;
  out.period_x = p.period_x;
  out.period_z = p.period_z;
  out.periodic_x = p.system.boundaries.periodic_x;
  out.periodic_z = p.system.boundaries.periodic_z;
  out.radii.resize(n);
  double vs = 0.0, rmax = 0.0;
  for (double& r : out.radii) {
    r = 0.5 * p.diameter * (1.0 + rng.uniform(-p.spread, p.spread));
    vs += 4.0 / 3.0 * kPi * r * r * r;
    rmax = std::max(rmax, r);
  }
  const bool px = p.system.boundaries.periodic_x, pz = p.system.boundaries.periodic_z;
  const double lx = p.period_x, lz = p.period_z;
  const double height = vs / (p.cloud_fraction * lx * lz) + 2.0 * rmax;
  // Grid of cells of size 2 rmax for the overlap test.
  const double cs = 2.0 * rmax;
  const int nx = std::max(1, static_cast<int>(lx / cs)), nz = std::max(1, static_cast<int>(lz / cs));
  const int ny = std::max(1, static_cast<int>(height / cs) + 1);
  std::vector<std::vector<std::uint32_t>> grid(static_cast<std::size_t>(nx) * ny * nz);
  auto cell = [&](double v, double L, int nc) {
    return std::clamp(static_cast<int>(v / L * nc), 0, nc - 1);
  };
  out.centers.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = out.radii[i];
    bool placed = false;
    for (int attempt = 0; attempt < 10000 && !placed; ++attempt) {
      Vec3 c{px ? rng.uniform(0.0, lx) : rng.uniform(r, lx - r), rng.uniform(r, height - r),
             pz ? rng.uniform(0.0, lz) : rng.uniform(r, lz - r)};
      const int cx = cell(c.x, lx, nx), cy = std::clamp(static_cast<int>(c.y / cs), 0, ny - 1),
                cz = cell(c.z, lz, nz);
      bool ok = true;
      for (int dy = -1; dy <= 1 && ok; ++dy) {
        const int yy = cy + dy;
        if (yy < 0 || yy >= ny) continue;
        for (int dz = -1; dz <= 1 && ok; ++dz) {
          int zz = cz + dz;
          if (pz) zz = (zz + nz) % nz;
          else if (zz < 0 || zz >= nz) continue;
          for (int dx = -1; dx <= 1 && ok; ++dx) {
            int xx = cx + dx;
            if (px) xx = (xx + nx) % nx;
            else if (xx < 0 || xx >= nx) continue;
            for (std::uint32_t j : grid[(static_cast<std::size_t>(yy) * nz + zz) * nx + xx]) {
              Vec3 d = out.centers[j] - c;
              if (px) d.x -= lx * std::round(d.x / lx);
              if (pz) d.z -= lz * std::round(d.z / lz);
              const double s = r + out.radii[j];
              if (norm2(d) < s * s) { ok = false; break; }
            }
          }
        }
      }
      if (ok) {
        out.centers[i] = c;
        grid[(static_cast<std::size_t>(cy) * nz + cz) * nx + cx].push_back(static_cast<std::uint32_t>(i));
        placed = true;
      }
    }
    if (!placed)
      throw std::runtime_error("random_cloud: could not place every sphere; lower deposit.cloud_fraction");
  }
  return out;
}

namespace {

double top_of(const System& s) {
  double t = 0.0;
  const auto x = s.positions();
  const auto r = s.radii();
  for (std::size_t i = 0; i < s.size(); ++i) t = std::max(t, x[i].y + r[i]);
  return t;
}

}  // namespace

void check_finite(const System& s, double kinetic) {
  bool ok = std::isfinite(kinetic);
  for (const Vec3& x : s.positions()) ok = ok && std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z);
  if (!ok)
    throw std::runtime_error(fmt::format(
        "dem: the particle state became non-finite at step {} (t = {} s, dt = {} s): the contact law cannot "
        "be integrated with these parameters (contact.young, particles.density, particles.diameter, "
        "time.dt_factor)", s.steps(), format_number(s.time()), format_number(s.dt())));
}

DepositResult deposit(const DepositParams& p, const DepositObserver& observer) {
  const auto wall0 = std::chrono::steady_clock::now();
  if (p.check_interval < 1) throw std::invalid_argument("deposit: check_interval must be >= 1");
  Packing cloud = random_cloud(p);
  sort_spatially(cloud, 2.0 * p.diameter);
  SystemConfig cfg = p.system;
  cfg.contact.friction_deg = p.friction_deg;
  cfg.local_damping = p.local_damping;
  System sys(cloud, cfg);

  // Kinetic-energy scale: N <weight> D.
  const double vol_mean = kPi / 6.0 * p.diameter * p.diameter * p.diameter;
  const double ke_scale = static_cast<double>(sys.size()) *
                          std::max(cfg.density - cfg.fluid_density, 1e-30) * vol_mean *
                          std::max(cfg.gravity, 1e-30) * p.diameter;

  DepositResult res;
  bool converged = true;
  for (int phase = 1; phase <= 2; ++phase) {
    if (phase == 2) sys.set_friction_deg(p.system.contact.friction_deg);
    const double t_end = sys.time() + p.max_time;
    bool done = false;
    while (!done) {
      for (long s = 0; s < p.check_interval; ++s) {
        sys.step();
        if (p.vtk_interval > 0 && observer.snapshot && sys.steps() % p.vtk_interval == 0)
          observer.snapshot(sys, sys.steps());
      }
      DepositSample smp;
      smp.phase = phase;
      smp.step = sys.steps();
      smp.time = sys.time();
      smp.kinetic = sys.kinetic_energy();
      smp.kinetic_translation = sys.translational_kinetic_energy();
      smp.unbalanced = sys.unbalanced_force();
      smp.top = top_of(sys);
      smp.contacts = sys.pair_contact_count();
      check_finite(sys, smp.kinetic);
      if (observer.sample) observer.sample(sys, smp);
      if (smp.unbalanced < p.unbalanced && smp.kinetic_translation < p.kinetic * ke_scale) done = true;
      if (!done && sys.time() >= t_end) {
        converged = false;
        done = true;
      }
    }
  }
  if (observer.snapshot && (p.vtk_interval <= 0 || sys.steps() % p.vtk_interval != 0) &&
      p.vtk_interval > 0)
    observer.snapshot(sys, sys.steps());

  res.packing = sys.packing();
  // The packing format wants y >= r: lift the layer by the largest bottom overlap (a few
  // micrometres; inter-particle contacts are unchanged).
  double lift = 0.0;
  for (std::size_t i = 0; i < res.packing.size(); ++i)
    lift = std::max(lift, res.packing.radii[i] - res.packing.centers[i].y);
  for (Vec3& c : res.packing.centers) c.y += lift;
  res.bottom_lift = lift;
  sort_spatially(res.packing, 2.0 * p.diameter);
  res.steps = sys.steps();
  res.time = sys.time();
  res.converged = converged;
  res.dt = sys.dt();
  res.unbalanced = sys.unbalanced_force();
  res.kinetic = sys.kinetic_energy();
  res.max_overlap = sys.max_relative_overlap();
  res.coordination = 2.0 * static_cast<double>(sys.pair_contact_count()) / static_cast<double>(sys.size());
  res.timings = sys.timings();
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace fluidize::dem
