// Deposition protocol, cloud generation and layer measures (see deposit.hpp).
#include "dem/deposit.hpp"

#include "measure/bed.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "core/constants.hpp"
#include "core/rng.hpp"

namespace fluidize::dem {

Schema deposit_schema() {
  const double inf = std::numeric_limits<double>::infinity();
  Schema s;
  s.push_back({"particles", "The spheres of the layer.",
               {int_param("particles.count", 5000, 1, 1e7, "number of spheres"),
                real_param("particles.diameter", "m", 0.0166, 0, inf, "mean diameter D", true, true),
                real_param("particles.spread", "-", 0.02, 0, 0.5,
                           "diameters uniform in D (1 +- spread)", false, true),
                real_param("particles.density", "kg/m^3", 2230, 0, inf, "solid density rho_s", true, true),
                int_param("particles.seed", 1, 0, 9007199254740992.0, "seed of the random cloud")}});
  s.push_back({"box", "Box: periodic in x and z by default, bottom plane at y = 0.",
               {real_param("box.period_x", "m", 0.5312, 0, inf, "width l along x (period or wall distance)", true, true),
                real_param("box.period_z", "m", 0.1162, 0, inf, "depth s along z (period or wall distance)", true, true),
                bool_param("box.periodic_x", true, "periodic along x (false: frictional walls at x = 0 and l)"),
                bool_param("box.periodic_z", true, "periodic along z (false: frictional walls at z = 0 and s)"),
                bool_param("box.lid", false, "frictional lid at y = box.lid_height"),
                real_param("box.lid_height", "m", 2.0, 0, inf, "height of the lid (used when box.lid)", true, true)}});
  s.push_back({"fluid", "Fluid seen by the particles during deposition.",
               {real_param("fluid.density", "kg/m^3", 850, 0, inf,
                           "rho_f; weight is (rho_s - rho_f) V g; 0 = dry", false, true)}});
  s.push_back({"contact", "Contact law (Cundall-Strack): kn = 2 E r1 r2/(r1+r2), ks = alpha kn, Coulomb friction.",
               {real_param("contact.young", "Pa", 1e7, 0, inf, "Young modulus E", true, true),
                real_param("contact.stiffness_ratio", "-", 0.5, 0, 1e3, "alpha = ks/kn"),
                real_param("contact.friction_deg", "deg", 30, 0, 90, "friction angle phi (restored at the end of deposition)", false, true),
                real_param("contact.restitution", "-", 1.0, 0, 1,
                           "normal restitution e of the viscous damping; 1 = none", true, false)}});
  s.push_back({"time", "Explicit time step.",
               {real_param("time.dt_factor", "-", 0.3, 0, 1, "c in dt = c min sqrt(m/(E r))", true, false)}});
  s.push_back({"neighbour", "Neighbour search (cell list + Verlet list).",
               {real_param("neighbour.skin", "-", 0.1, 0, 2, "Verlet skin as a fraction of the mean diameter", true, false)}});
  s.push_back({"deposit", "Deposition protocol.",
               {real_param("deposit.friction_deg", "deg", 5, 0, 90, "friction angle during the fall", false, true),
                real_param("deposit.local_damping", "-", 0.2, 0, 1, "YADE-style local damping during deposition", false, true),
                real_param("deposit.unbalanced", "-", 0.01, 0, 1, "equilibrium when the unbalanced force ratio is below this", true, false),
                real_param("deposit.kinetic", "-", 1e-6, 0, 1, "and translational kinetic energy / (N <weight> D) below this", true, false),
                real_param("deposit.cloud_fraction", "-", 0.2, 0, 0.35, "solid fraction of the initial random cloud", true, false),
                real_param("deposit.max_time", "s", 20, 0, 1e4, "simulated time limit of each phase", true, false),
                int_param("deposit.check_interval", 200, 1, 1e9, "steps between equilibrium checks and series rows"),
                int_param("deposit.vtk_interval", 0, 0, 1e12, "steps between VTK snapshots (0 = none)")}});
  s.push_back({"run", "Execution.",
               {int_param("run.threads", 1, 1, 256, "OpenMP threads")}});
  return s;
}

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

double layer_height(const Packing& p) {
  return measure::bed_height(p.centers, p.radii, p.period_x, p.period_z, mean_diameter(p));
}

double layer_porosity(const Packing& p) {
  return measure::layer_porosity(p.centers, p.radii, p.period_x, p.period_z);
}

double mean_diameter(const Packing& p) { return measure::mean_diameter(p.radii); }

namespace {

double top_of(const System& s) {
  double t = 0.0;
  const auto x = s.positions();
  const auto r = s.radii();
  for (std::size_t i = 0; i < s.size(); ++i) t = std::max(t, x[i].y + r[i]);
  return t;
}

}  // namespace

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
      const Packing pk = sys.packing();
      smp.height = layer_height(pk);
      smp.top = top_of(sys);
      smp.contacts = sys.pair_contact_count();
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
