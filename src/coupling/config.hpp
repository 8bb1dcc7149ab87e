// The scenario of an injection run (`fluidize inject SCENARIO.toml`): one TOML file describes the
// packing, materials, fluid, inlet, flux schedule, remesh policy, measurements and outputs. The
// keys, units, defaults and ranges are listed once in inject_schema() (config.cpp) beside the
// fields below; `fluidize inject --help-scenario` and docs/scenario.md print that table.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/params.hpp"
#include "coupling/schedule.hpp"
#include "io/scenario.hpp"

namespace fluidize::coupling {

struct InjectConfig {
  std::string scenario_file;  ///< the scenario's file name (for messages about rules found later)

  // [packing]
  std::filesystem::path packing_file;  ///< packing.file: fluidize v1 packing, relative to the scenario
  std::filesystem::path deposit_scenario;  ///< packing.deposit: deposit scenario (instead of a file)

  // [box] — must match the box the layer was made in (the packing header's walls=)
  bool periodic_x = true;  ///< box.periodic_x; false: walls at x = 0 and l (grains and fluid)
  bool periodic_z = true;  ///< box.periodic_z; false: walls at z = 0 and s (grains and fluid)

  // [particles], [contact], [time] — same keys and meaning as in the deposit scenario
  double density = 2230.0;        ///< particles.density ρs [kg/m³]
  double young = 1e7;             ///< contact.young E [Pa]; kn = 2 E r1 r2 / (r1 + r2)
  double stiffness_ratio = 0.5;   ///< contact.stiffness_ratio ks/kn [-]
  double friction_deg = 30.0;     ///< contact.friction_deg contact friction angle [deg]
  double restitution = 1.0;       ///< contact.restitution normal restitution [-]; 1 = no viscous damping
  double local_damping = 0.0;     ///< contact.local_damping YADE-style local damping [-] (paper: 0)
  double timestep_factor = 0.3;   ///< time.dt_factor c in dt = c min sqrt(m/kn) [-]

  // [fluid]
  double fluid_density = 850.0;     ///< fluid.density ρf [kg/m³]
  double viscosity = 0.0183;        ///< fluid.viscosity μ [Pa·s]
  double permeability_factor = 1.0; ///< fluid.permeability_factor multiplies every conductance [-]
  std::string solver = "cholmod";   ///< fluid.solver cholmod|pcg
  double pcg_tolerance = 1e-8;      ///< fluid.pcg_tolerance relative residual of pcg [-]
  double ghost_band = 2.5;          ///< fluid.ghost_band periodic ghost band [max diameters]

  // [injection]
  std::string shape = "band";  ///< injection.shape band|disc
  double a_star = 0.1;         ///< injection.a_star band width / l [-]
  double disc_diameter = 0.0;  ///< injection.diameter disc diameter [m] (shape = disc)
  double x0_star = 0.5;        ///< injection.x0_star inlet centre / l [-]
  double z0_star = 0.5;        ///< injection.z0_star disc centre / s [-]

  // [schedule]
  std::string unit = "q_star";  ///< schedule.unit q_star|flux (flux: Q in m³/s)
  std::vector<double> levels;   ///< schedule.levels explicit list (overrides the ramp)
  double ramp_max = 2.3e-3;     ///< schedule.max ramp top
  double ramp_step = 5.7e-5;    ///< schedule.step ramp increment
  bool ramp_down = true;        ///< schedule.down ramp back to 0
  HoldSpec hold;                ///< schedule.hold, .duration, .window, .tolerance, .min_duration, .max_duration
  double settle = 0.0;          ///< schedule.settle zero-flux time before the first level [s]

  // [remesh]
  long remesh_interval = 1000;    ///< remesh.interval steps between remeshes (0 = no count trigger)
  double remesh_displacement = 0.5; ///< remesh.max_displacement in D since the last remesh (0 = off)
  long fluid_interval = 1;        ///< remesh.fluid_interval DEM steps per pressure solve

  // [measure]
  double region_width = 0.0;     ///< measure.region_width porosity band width [m] (0 = inlet width)
  double exclude_bottom_d = 1.0; ///< measure.exclude_bottom layer left out at the bottom [D]
  double exclude_top_d = 1.0;    ///< measure.exclude_top layer left out below the bed top [D]
  double height_column_d = 2.0;  ///< measure.height_column column size of the height measure [D]

  // [output]
  long series_interval = 50;  ///< output.series_interval steps between series.csv rows
  long vtk_levels = 1;        ///< output.vtk_levels VTK at the end of every k-th level (0 = none)
  bool vtk_network = true;    ///< output.vtk_network also the pore network
  bool plots = true;          ///< output.plots PNG figures at the end (tools/plot, needs python)

  // [run]
  long threads = 1;  ///< run.threads OpenMP threads of the DEM and the pore flow

  /// Levels in the schedule's unit (the explicit list, or the ramp).
  [[nodiscard]] std::vector<double> level_values() const;
};

/// The schema of the inject scenario (every key above with unit, default, range, doc).
const Schema& inject_schema();

/// Reads the values of a validated scenario and checks the rules that involve several keys
/// (window ≤ duration, levels or ramp, a disc needs a diameter, …), throwing InputError.
InjectConfig read_inject_config(const io::Scenario& s);

/// Convenience: parse and read a file (InputError on bad input).
InjectConfig load_inject_config(const std::filesystem::path& file);

}  // namespace fluidize::coupling
