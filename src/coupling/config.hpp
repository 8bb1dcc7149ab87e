// The scenario of an injection run (`fluidize inject SCENARIO.toml`): the packing, materials,
// fluid, inlet, flux schedule, remesh policy, measurements and outputs. The scenario is composed
// of the modules' own sections: dem's [particles] density, [fluid] density, [contact], [time],
// [neighbour] (dem/params.hpp), pfv's [fluid] (pfv/params.hpp), the [run] section (core/run.hpp)
// and coupling's [packing], [injection], [schedule], [remesh], [measure], [output] below. Each
// key is written once, in its module's table; `fluidize inject --help-scenario` and
// docs/scenario.md print them.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/params.hpp"
#include "core/run.hpp"
#include "coupling/schedule.hpp"
#include "dem/system.hpp"
#include "measure/level.hpp"
#include "pfv/types.hpp"

namespace fluidize::coupling {

/// [packing]: the initial layer, a packing file or a deposit scenario (exactly one).
struct PackingSource {
  std::filesystem::path file;     ///< fluidize v1 packing
  std::filesystem::path deposit;  ///< a `fluidize deposit` scenario, deposited first
};

enum class InletShape { band, disc };

/// [injection]: the bottom inlet.
struct InletParams {
  InletShape shape = InletShape::band;
  double a_star = 0.1;    ///< band width / l [-]
  double diameter = 0.0;  ///< disc diameter [m]
  double x0_star = 0.5;   ///< inlet centre / l [-]
  double z0_star = 0.5;   ///< disc centre / s [-]
};

/// Unit of the schedule's levels: q* or the total flux Q [m^3/s].
enum class FluxUnit { q_star, flux };

/// [schedule]: the flux levels and the rule that ends each level.
struct ScheduleParams {
  FluxUnit unit = FluxUnit::q_star;
  std::vector<double> levels;  ///< explicit list (overrides the ramp)
  double max = 2.3e-3;         ///< ramp top
  double step = 5.7e-5;        ///< ramp increment (the paper's)
  bool down = true;            ///< ramp back to 0
  HoldSpec hold;               ///< when a level ends
  double settle = 0.0;         ///< zero-flux time before the first level [s]

  /// Levels in the schedule's unit (the explicit list, or the ramp).
  [[nodiscard]] std::vector<double> level_values() const;
};

/// [remesh]: pore-network updates and fluid-solve frequency.
struct RemeshParams {
  long interval = 1000;           ///< DEM steps between remeshes (0 = no count trigger)
  double max_displacement = 0.5;  ///< in D since the last remesh (0 = off)
  double min_displacement = 0.0;  ///< in D: the interval trigger waits for this displacement (0 = off)
  long fluid_interval = 1;        ///< DEM steps per pressure solve
  long background_lag = 0;        ///< steps the next mesh is built in the background (0 = in line)
};

/// [measure]: porosity and height measurements of the run, and whether the level-end measures
/// (measure/level.hpp, whose own keys are measure::measure_table()) and snapshots are made.
struct MeasureParams {
  double region_width = 0.0;    ///< porosity band width [m] (0 = inlet width)
  double exclude_bottom = 1.0;  ///< layer left out at the bottom [D]
  double exclude_top = 1.0;     ///< layer left out below the bed top [D]
  double height_column = 2.0;   ///< column size of the height measure [D]
  bool fields = true;           ///< level-end maps, cavity height, regime (docs/measure.md)
  bool snapshots = true;        ///< snapshots/ for `fluidize measure`
};

/// [output]: what is written in --out.
struct OutputParams {
  long series_interval = 50;  ///< steps between series.csv rows
  long vtk_levels = 1;        ///< VTK at the end of every k-th level (0 = none)
  bool vtk_network = true;    ///< also the pore network
  bool vtk_ascii = false;     ///< output.vtk_format = "ascii" (default "binary")
  bool plots = true;          ///< PNG figures at the end (tools/plot)
  double checkpoint_interval = 300.0;  ///< wall seconds between checkpoints inside a level (0: level ends only)
};

struct InjectConfig {
  PackingSource packing;
  /// Engine: grain and fluid density, contact, time step, threads, and the box's walls
  /// (box.periodic_x / box.periodic_z, which must be the box the layer was made in).
  dem::SystemConfig granular;
  std::string box_origin_x = "scenario", box_origin_z = "scenario";  ///< files that set them
  pfv::FlowParams flow;        ///< pore flow: viscosity, solver, ghost band, threads
  InletParams injection;
  ScheduleParams schedule;
  RemeshParams remesh;
  MeasureParams measure;
  measure::MeasureParams reading;  ///< the level-end measures' parameters ([measure], measure module)
  OutputParams output;
  RunParams run;

  [[nodiscard]] std::vector<double> level_values() const { return schedule.level_values(); }
};

const ParamTable<PackingSource>& packing_table();
const ParamTable<InletParams>& injection_table();
const ParamTable<ScheduleParams>& schedule_table();
const ParamTable<RemeshParams>& remesh_table();
const ParamTable<MeasureParams>& measure_table();
const ParamTable<OutputParams>& output_table();

/// The schema of the inject scenario (the sections above, in the order of the docs).
const Schema& inject_schema();

/// Reads the values of a validated scenario and checks the rules that involve several keys
/// (window ≤ duration, levels or ramp, a disc needs a diameter, …), throwing InputError that
/// names the file that set the key.
InjectConfig read_inject_config(const ParamSource& s);

/// Convenience: read, compose (extends, `overrides` as `section.key=value`) and check a file.
InjectConfig load_inject_config(const std::filesystem::path& file,
                                const std::vector<std::string>& overrides = {});

}  // namespace fluidize::coupling
