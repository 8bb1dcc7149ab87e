// The DEM engine's parameter tables (see params.hpp): key, unit, range and meaning of each
// SystemConfig field a scenario may set; the defaults are SystemConfig's.
#include "dem/params.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "core/constants.hpp"
#include "core/run.hpp"

namespace fluidize::dem {

const ParamTable<SystemConfig>& particles_table() {
  static const auto t = ParamTable<SystemConfig>("particles", "Grain material.")
      .real("density", &SystemConfig::density, "kg/m^3", positive(), "solid density rho_s");
  return t;
}

const ParamTable<SystemConfig>& buoyancy_table() {
  static const auto t = [] {
    SystemConfig oil;  // the paper's fluid (SystemConfig{} is dry, for closed-form tests)
    oil.fluid_density = kPaperFluidDensity;
    return ParamTable<SystemConfig>("fluid", "Fluid seen by the grains.", oil)
        .real("density", &SystemConfig::fluid_density, "kg/m^3", non_negative(),
              "rho_f; the weight is (rho_s - rho_f) V g, 0 = dry");
  }();
  return t;
}

const ParamTable<ContactParams>& contact_table() {
  static const auto t =
      ParamTable<ContactParams>(
          "contact", "Contact law (Cundall-Strack): kn = 2 E r1 r2/(r1+r2), ks = alpha kn, Coulomb friction.")
          .real("young", &ContactParams::young, "Pa", positive(), "Young modulus E")
          .real("stiffness_ratio", &ContactParams::stiffness_ratio, "-", closed(0, 1e3), "alpha = ks/kn")
          .real("friction_deg", &ContactParams::friction_deg, "deg", closed_open(0, 90),
                "friction angle phi (in a deposit: restored at the end)")
          .real("restitution", &ContactParams::restitution, "-", open_closed(0, 1),
                "normal restitution e of the viscous damping; 1 = none");
  return t;
}

const ParamTable<SystemConfig>& damping_table() {
  static const auto t = ParamTable<SystemConfig>("contact", "")
      .real("local_damping", &SystemConfig::local_damping, "-", closed_open(0, 1),
            "YADE-style local damping of a coupled run (paper: 0)");
  return t;
}

const ParamTable<SystemConfig>& time_table() {
  static const auto t = ParamTable<SystemConfig>("time", "Explicit time step.")
      .real("dt_factor", &SystemConfig::dt_factor, "-", open_closed(0, 1), "c in dt = c min sqrt(m/(E r))");
  return t;
}

const ParamTable<SystemConfig>& neighbour_table() {
  static const auto t = ParamTable<SystemConfig>("neighbour", "Neighbour search (cell list + Verlet list).")
      .real("skin", &SystemConfig::skin, "-", open_closed(0, 2), "Verlet skin as a fraction of the mean diameter");
  return t;
}

const ParamTable<Boundaries>& walls_table() {
  static const auto t = ParamTable<Boundaries>("box", "Lateral boundaries: periodic axes, or frictional walls.")
      .flag("periodic_x", &Boundaries::periodic_x,
            "periodic along x (false: walls at x = 0 and l, for the grains and the fluid)")
      .flag("periodic_z", &Boundaries::periodic_z,
            "periodic along z (false: walls at z = 0 and s, for the grains and the fluid)");
  return t;
}

SystemConfig system_config(const ParamSource& s) {
  SystemConfig c;
  particles_table().read(s, c);
  buoyancy_table().read(s, c);
  contact_table().read(s, c.contact);
  damping_table().read(s, c);
  time_table().read(s, c);
  neighbour_table().read(s, c);
  walls_table().read(s, c.boundaries);
  RunParams run;
  run_table().read(s, run);
  c.threads = run.threads;
  if (!(c.fluid_density < c.density))
    throw s.error("fluid.density", fmt::format("must be below particles.density = {} kg/m^3 (grains must sink)",
                                               format_number(c.density)));
  return c;
}

double estimated_time_step(const SystemConfig& c, double rmin) {
  const double m = c.density * 4.0 / 3.0 * kPi * rmin * rmin * rmin;
  return c.dt_factor * std::sqrt(m / (c.contact.young * rmin));
}

void check_run_size(const ParamSource& s, const SystemConfig& c, double rmin, double diameter, double height,
                    double sim_time, const std::string& time_key, const std::string& diameter_key) {
  const SystemConfig d0;
  const double D0 = 0.0166;  // the paper's mean diameter, DepositParams' default
  // how far each key moved the time step down (< 1) or up (> 1) from its default: dt grows as
  // dt_factor r sqrt(rho / E)
  struct Factor {
    std::string key;
    double dt_ratio;
  };
  const std::vector<Factor> f = {{"contact.young", std::sqrt(c.contact.young > 0 ? d0.contact.young / c.contact.young : 0.0)},
                                 {"time.dt_factor", c.dt_factor / d0.dt_factor},
                                 {"particles.density", std::sqrt(c.density / d0.density)},
                                 {diameter_key, diameter / D0}};
  auto farthest = [&](bool down) {
    std::string key = f.front().key;
    double best = std::numeric_limits<double>::infinity();
    for (const auto& x : f) {
      const double r = down ? x.dt_ratio : 1.0 / x.dt_ratio;
      if (!std::isfinite(r) || r == 0.0) return x.key;
      if (r < best) {
        best = r;
        key = x.key;
      }
    }
    return key;
  };
  const double dt = estimated_time_step(c, rmin);
  const std::string dt_text = "dt = time.dt_factor sqrt(m / (E r)) of the smallest sphere";
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw s.error(farthest(!(dt > 1.0)), fmt::format("gives no usable time step ({} = {} s)", dt_text, format_number(dt)));
  const double steps = sim_time / dt;
  if (!(steps <= kMaxSteps)) {
    const double dt_default = estimated_time_step(d0, 0.5 * D0 * (rmin / (0.5 * diameter)));
    const std::string key = dt < 1e-2 * dt_default ? farthest(true) : time_key;
    throw s.error(key, fmt::format("makes the run impossible: {} = {} s and {} s of simulated time ({}) "
                                   "would take {} steps, more than {}",
                                   dt_text, format_number(dt), format_number(sim_time), time_key,
                                   format_number(std::round(steps)), format_number(kMaxSteps)));
  }
  // the weight of the layer on its bottom grains against their stiffness
  const double overlap = (c.density - c.fluid_density) * c.gravity * height / c.contact.young;
  if (!(overlap <= kMaxLayerOverlap)) {
    const double soft = d0.contact.young / c.contact.young, heavy = c.density / d0.density;
    const std::string key = soft >= heavy ? "contact.young" : "particles.density";
    throw s.error(key, fmt::format("makes the grains overlap by about {} of their radius under the weight of "
                                   "the layer ((rho_s - rho_f) g H / E with H = {} m); at most {} is a "
                                   "granular layer", format_number(overlap), format_number(height),
                                   format_number(kMaxLayerOverlap)));
  }
}

std::optional<ParamViolation> check_config(const SystemConfig& c) {
  for (const ParamTable<SystemConfig>* t :
       {&particles_table(), &buoyancy_table(), &damping_table(), &time_table(), &neighbour_table()})
    if (auto v = t->check(c)) return v;
  return contact_table().check(c.contact);
}

}  // namespace fluidize::dem
