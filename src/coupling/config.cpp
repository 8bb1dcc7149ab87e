#include "coupling/config.hpp"

#include <fmt/format.h>

#include <limits>

#include "core/error.hpp"

namespace fluidize::coupling {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

ParamSpec real_array(std::string key, std::string unit, double lo, double hi, std::string doc) {
  auto p = real_param(std::move(key), std::move(unit), 0.0, lo, hi, std::move(doc));
  p.kind = ParamSpec::Kind::RealArray;
  return p;
}

Schema build_schema() {
  return {
      {"packing", "Initial layer",
       {string_param("packing.file", "", {},
                     "packing file in the fluidize v1 format (what `fluidize deposit` writes), "
                     "relative to the scenario file"),
        string_param("packing.deposit", "", {},
                     "instead of a file: a `fluidize deposit` scenario, relative to this file; the "
                     "layer is deposited first and written to packing.csv in --out")}},
      {"box", "Lateral boundaries (the layer must have been made in the same box: its packing header's walls=)",
       {bool_param("box.periodic_x", true, "periodic along x (false: walls at x = 0 and l for the grains and the fluid)"),
        bool_param("box.periodic_z", true, "periodic along z (false: walls at z = 0 and s for the grains and the fluid)")}},
      {"particles", "Grains (same keys and meaning as in the deposit scenario)",
       {real_param("particles.density", "kg/m^3", 2230.0, 0.0, 1e5, "grain density rho_s", true)}},
      {"contact", "Contact law (same keys as in the deposit scenario)",
       {real_param("contact.young", "Pa", 1e7, 0.0, 1e12, "contact Young modulus E, kn = 2 E r1 r2/(r1+r2)", true),
        real_param("contact.stiffness_ratio", "-", 0.5, 0.0, 1e3, "ks/kn"),
        real_param("contact.friction_deg", "deg", 30.0, 0.0, 90.0, "contact friction angle", false, true),
        real_param("contact.restitution", "-", 1.0, 0.0, 1.0, "normal restitution; 1 = no viscous damping", true),
        real_param("contact.local_damping", "-", 0.0, 0.0, 1.0, "YADE-style local damping (paper: 0 during injection)", false, true)}},
      {"time", "Time step",
       {real_param("time.dt_factor", "-", 0.3, 0.0, 1.0, "dt = c min sqrt(m/kn)", true)}},
      {"fluid", "Pore fluid",
       {real_param("fluid.density", "kg/m^3", 850.0, 0.0, 1e5, "fluid density rho_f (gravity acts on the buoyant weight)"),
        real_param("fluid.viscosity", "Pa s", 0.0183, 0.0, 1e3, "dynamic viscosity mu", true),
        real_param("fluid.permeability_factor", "-", 1.0, 0.0, 1e3, "factor on every throat conductance", true),
        string_param("fluid.solver", "cholmod", {"cholmod", "pcg"}, "pressure solver: Cholesky once per remesh + back-substitution, or warm-started PCG"),
        real_param("fluid.pcg_tolerance", "-", 1e-8, 0.0, 1.0, "pcg: relative residual", true, true),
        real_param("fluid.ghost_band", "D", 2.5, 1.0, 10.0, "width of the periodic ghost band of the pore model, in max diameters")}},
      {"injection", "Bottom inlet",
       {string_param("injection.shape", "band", {"band", "disc"}, "band |x - x0| < a/2 over the whole depth, or a disc"),
        real_param("injection.a_star", "-", 0.1, 0.0, 1.0, "band: aperture a* = a / l", true),
        real_param("injection.diameter", "m", 0.0, 0.0, kInf, "disc: diameter (required for a disc)", false, true),
        real_param("injection.x0_star", "-", 0.5, 0.0, 1.0, "inlet centre x0 / l"),
        real_param("injection.z0_star", "-", 0.5, 0.0, 1.0, "disc centre z0 / s")}},
      {"schedule", "Flux levels and the rule that ends each level",
       {string_param("schedule.unit", "q_star", {"q_star", "flux"}, "unit of levels, max, step: q* or Q [m^3/s]"),
        real_array("schedule.levels", "q* or m^3/s", 0.0, kInf, "explicit levels; when given, max/step/down are ignored"),
        real_param("schedule.max", "q* or m^3/s", 2.3e-3, 0.0, kInf, "ramp: highest level (largest multiple of step not above it)", true, true),
        real_param("schedule.step", "q* or m^3/s", 5.7e-5, 0.0, kInf, "ramp: increment (paper: 5.7e-5)", true, true),
        bool_param("schedule.down", true, "ramp: come back down to 0 after the top"),
        string_param("schedule.hold", "steady", {"steady", "duration"}, "a level ends when steady (with a cap) or after a fixed duration"),
        real_param("schedule.duration", "s", 0.2, 0.0, kInf, "duration mode: simulated time per level", true, true),
        real_param("schedule.window", "s", 0.05, 0.0, kInf, "averaging window; p* of a level is the mean over its last window", true, true),
        real_param("schedule.tolerance", "-", 0.005, 0.0, kInf, "steady mode: change of the windowed mean inlet pressure between two windows, in units of sigma'0", true, true),
        real_param("schedule.min_duration", "s", 0.1, 0.0, kInf, "steady mode: no decision before this time", false, true),
        real_param("schedule.max_duration", "s", 1.0, 0.0, kInf, "steady mode: cap on the level time (level flagged steady = 0)", true, true),
        real_param("schedule.settle", "s", 0.0, 0.0, kInf, "zero-flux time before the first level", false, true)}},
      {"remesh", "Pore network updates and fluid solve frequency",
       {int_param("remesh.interval", 1000, 0, 1e9, "DEM steps between remeshes (0 = only the displacement trigger)"),
        real_param("remesh.max_displacement", "D", 0.5, 0.0, 100.0, "remesh when a grain moved more than this since the last remesh (0 = off)"),
        int_param("remesh.fluid_interval", 1, 1, 1000, "DEM steps per pressure solve (1 = every step; forces held in between)")}},
      {"measure", "Porosity and height measurements",
       {real_param("measure.region_width", "m", 0.0, 0.0, kInf, "width of the porosity band above the inlet (0 = inlet width)", false, true),
        real_param("measure.exclude_bottom", "D", 1.0, 0.0, 100.0, "layer left out of the porosity band at the bottom"),
        real_param("measure.exclude_top", "D", 1.0, 0.0, 100.0, "layer left out of the porosity band below the bed top"),
        real_param("measure.height_column", "D", 2.0, 0.0, 1000.0, "column size of the bed-height measure (mean of column tops)", true)}},
      {"output", "Files written in --out",
       {int_param("output.series_interval", 50, 1, 1e9, "DEM steps between series.csv rows"),
        int_param("output.vtk_levels", 1, 0, 1e9, "VTK files at the end of every k-th level (0 = none)"),
        bool_param("output.vtk_network", true, "VTK of the pore network too (pressure per pore)"),
        bool_param("output.plots", true, "PNG figures at the end (tools/plot/inject_*.py; skipped without python)")}},
      {"run", "Execution",
       {int_param("run.threads", 1, 1, 64, "OpenMP threads of the DEM and of the pore flow (its back-substitution uses at most 2)")}},
  };
}

}  // namespace

const Schema& inject_schema() {
  static const Schema schema = build_schema();  // immutable table built once
  return schema;
}

std::vector<double> InjectConfig::level_values() const {
  if (!levels.empty()) return levels;
  return ramp_levels(ramp_max, ramp_step, ramp_down);
}

InjectConfig read_inject_config(const io::Scenario& s) {
  InjectConfig c;
  c.packing_file = s.str("packing.file");
  c.deposit_scenario = s.str("packing.deposit");
  if (c.packing_file.empty() == c.deposit_scenario.empty())
    throw s.error("packing.file", "give exactly one of packing.file (a packing) and packing.deposit "
                                  "(a deposit scenario)");
  if (!c.packing_file.empty() && c.packing_file.is_relative()) c.packing_file = s.dir() / c.packing_file;
  if (!c.deposit_scenario.empty() && c.deposit_scenario.is_relative())
    c.deposit_scenario = s.dir() / c.deposit_scenario;

  c.scenario_file = s.file();
  c.periodic_x = s.flag("box.periodic_x");
  c.periodic_z = s.flag("box.periodic_z");

  c.density = s.real("particles.density");
  c.young = s.real("contact.young");
  c.stiffness_ratio = s.real("contact.stiffness_ratio");
  c.friction_deg = s.real("contact.friction_deg");
  c.restitution = s.real("contact.restitution");
  c.timestep_factor = s.real("time.dt_factor");
  c.local_damping = s.real("contact.local_damping");

  c.fluid_density = s.real("fluid.density");
  c.viscosity = s.real("fluid.viscosity");
  c.permeability_factor = s.real("fluid.permeability_factor");
  c.solver = s.str("fluid.solver");
  c.pcg_tolerance = s.real("fluid.pcg_tolerance");
  c.ghost_band = s.real("fluid.ghost_band");
  if (!(c.fluid_density < c.density))
    throw s.error("fluid.density", fmt::format("must be below particles.density = {:g} kg/m^3 (grains must sink)", c.density));

  c.shape = s.str("injection.shape");
  c.a_star = s.real("injection.a_star");
  c.disc_diameter = s.real("injection.diameter");
  c.x0_star = s.real("injection.x0_star");
  c.z0_star = s.real("injection.z0_star");
  if (c.shape == "disc" && !(c.disc_diameter > 0.0))
    throw s.error("injection.diameter", "must be > 0 m when injection.shape = \"disc\"");

  c.unit = s.str("schedule.unit");
  c.levels = s.reals("schedule.levels");
  c.ramp_max = s.real("schedule.max");
  c.ramp_step = s.real("schedule.step");
  c.ramp_down = s.flag("schedule.down");
  if (c.levels.empty() && c.ramp_step > c.ramp_max)
    throw s.error("schedule.step", fmt::format("must be <= schedule.max = {:g}", c.ramp_max));
  c.hold.mode = s.str("schedule.hold") == "duration" ? HoldSpec::Mode::Duration : HoldSpec::Mode::Steady;
  c.hold.duration = s.real("schedule.duration");
  c.hold.window = s.real("schedule.window");
  c.hold.tolerance = s.real("schedule.tolerance");
  c.hold.min_duration = s.real("schedule.min_duration");
  c.hold.max_duration = s.real("schedule.max_duration");
  c.settle = s.real("schedule.settle");
  if (c.hold.mode == HoldSpec::Mode::Duration && c.hold.window > c.hold.duration)
    throw s.error("schedule.window", fmt::format("must be <= schedule.duration = {:g} s", c.hold.duration));
  if (c.hold.mode == HoldSpec::Mode::Steady) {
    if (2.0 * c.hold.window > c.hold.max_duration)
      throw s.error("schedule.window", fmt::format("must be <= schedule.max_duration / 2 = {:g} s", 0.5 * c.hold.max_duration));
    if (c.hold.min_duration > c.hold.max_duration)
      throw s.error("schedule.min_duration", fmt::format("must be <= schedule.max_duration = {:g} s", c.hold.max_duration));
  }

  c.remesh_interval = s.integer("remesh.interval");
  c.remesh_displacement = s.real("remesh.max_displacement");
  c.fluid_interval = s.integer("remesh.fluid_interval");
  if (c.remesh_interval == 0 && c.remesh_displacement == 0.0)
    throw s.error("remesh.interval", "must be > 0 when remesh.max_displacement = 0 (some remesh trigger is needed)");

  c.region_width = s.real("measure.region_width");
  c.exclude_bottom_d = s.real("measure.exclude_bottom");
  c.exclude_top_d = s.real("measure.exclude_top");
  c.height_column_d = s.real("measure.height_column");

  c.series_interval = s.integer("output.series_interval");
  c.vtk_levels = s.integer("output.vtk_levels");
  c.vtk_network = s.flag("output.vtk_network");
  c.plots = s.flag("output.plots");

  c.threads = s.integer("run.threads");
  return c;
}

InjectConfig load_inject_config(const std::filesystem::path& file) {
  return read_inject_config(io::Scenario(file, inject_schema()));
}

}  // namespace fluidize::coupling
