// Scenario keys -> DepositParams / SystemConfig (the schema itself is in deposit.cpp).
#include <fmt/format.h>

#include <cmath>

#include "dem/deposit.hpp"
#include "io/scenario.hpp"

namespace fluidize::dem {

SystemConfig system_config(const io::Scenario& sc) {
  SystemConfig c;
  c.density = sc.real("particles.density");
  c.fluid_density = sc.real("fluid.density");
  if (!(c.fluid_density < c.density))
    throw sc.error("fluid.density", fmt::format("must be below particles.density = {:g}", c.density));
  c.contact.young = sc.real("contact.young");
  c.contact.stiffness_ratio = sc.real("contact.stiffness_ratio");
  c.contact.friction_deg = sc.real("contact.friction_deg");
  c.contact.restitution = sc.real("contact.restitution");
  c.boundaries.periodic_x = sc.flag("box.periodic_x");
  c.boundaries.periodic_z = sc.flag("box.periodic_z");
  c.boundaries.bottom = true;
  c.boundaries.lid = sc.flag("box.lid");
  c.boundaries.lid_height = sc.real("box.lid_height");
  c.dt_factor = sc.real("time.dt_factor");
  c.skin = sc.real("neighbour.skin");
  c.threads = static_cast<int>(sc.integer("run.threads"));
  return c;
}

DepositParams deposit_params(const io::Scenario& sc) {
  DepositParams p;
  p.system = system_config(sc);
  p.count = sc.integer("particles.count");
  p.diameter = sc.real("particles.diameter");
  p.spread = sc.real("particles.spread");
  p.seed = static_cast<std::uint64_t>(sc.integer("particles.seed"));
  p.period_x = sc.real("box.period_x");
  p.period_z = sc.real("box.period_z");
  p.friction_deg = sc.real("deposit.friction_deg");
  p.local_damping = sc.real("deposit.local_damping");
  p.unbalanced = sc.real("deposit.unbalanced");
  p.kinetic = sc.real("deposit.kinetic");
  p.cloud_fraction = sc.real("deposit.cloud_fraction");
  p.max_time = sc.real("deposit.max_time");
  p.check_interval = sc.integer("deposit.check_interval");
  p.vtk_interval = sc.integer("deposit.vtk_interval");

  const double dmax = p.diameter * (1.0 + p.spread);
  const double cutoff = dmax + p.system.skin * p.diameter;
  auto min_period = [&](const char* key, double v, bool periodic) {
    const double need = periodic ? 2.0 * cutoff : 2.0 * dmax;
    if (!(v > need))
      throw sc.error(key, fmt::format("must exceed {:g} m ({} the largest diameter plus the skin)",
                                      need, periodic ? "twice" : "twice just"));
  };
  min_period("box.period_x", p.period_x, p.system.boundaries.periodic_x);
  min_period("box.period_z", p.period_z, p.system.boundaries.periodic_z);
  if (p.system.boundaries.lid) {
    const double vs = static_cast<double>(p.count) * std::acos(-1.0) / 6.0 * p.diameter *
                      p.diameter * p.diameter * (1.0 + p.spread * p.spread);
    const double cloud = vs / (p.cloud_fraction * p.period_x * p.period_z) + 2.0 * dmax;
    if (!(p.system.boundaries.lid_height > cloud))
      throw sc.error("box.lid_height",
                     fmt::format("must exceed the initial cloud height {:g} m (raise it or "
                                 "deposit.cloud_fraction)", cloud));
  }
  return p;
}

}  // namespace fluidize::dem
