#include "coupling/config.hpp"

#include <fmt/format.h>

#include <cmath>

#include "core/error.hpp"
#include "dem/params.hpp"
#include "io/scenario.hpp"
#include "pfv/params.hpp"

namespace fluidize::coupling {

const ParamTable<PackingSource>& packing_table() {
  static const auto t =
      ParamTable<PackingSource>("packing", "Initial layer: a packing file or a deposit scenario (exactly one).")
          .path("file", &PackingSource::file,
                "packing file in the fluidize v1 format (what `fluidize deposit` writes), "
                "relative to the scenario file that sets it")
          .path("deposit", &PackingSource::deposit,
                "instead of a file: a `fluidize deposit` scenario, relative to the file that sets it; "
                "the layer is deposited first and written to packing.csv in --out");
  return t;
}

const ParamTable<InletParams>& injection_table() {
  static const auto t =
      ParamTable<InletParams>("injection", "Bottom inlet.")
          .choice("shape", &InletParams::shape, {{"band", InletShape::band}, {"disc", InletShape::disc}},
                  "band |x - x0| < a/2 over the whole depth, or a disc")
          .real("a_star", &InletParams::a_star, "-", open_closed(0, 1), "band: aperture a* = a / l")
          .real("diameter", &InletParams::diameter, "m", non_negative(), "disc: diameter (required for a disc)")
          .real("x0_star", &InletParams::x0_star, "-", closed(0, 1), "inlet centre x0 / l")
          .real("z0_star", &InletParams::z0_star, "-", closed(0, 1), "disc centre z0 / s");
  return t;
}

const ParamTable<ScheduleParams>& schedule_table() {
  static const auto t =
      ParamTable<ScheduleParams>("schedule", "Flux levels and the rule that ends each level.")
          .choice("unit", &ScheduleParams::unit, {{"q_star", FluxUnit::q_star}, {"flux", FluxUnit::flux}},
                  "unit of levels, max, step: q* or Q [m^3/s]")
          .reals("levels", &ScheduleParams::levels, "q* or m^3/s", non_negative(),
                 "explicit levels; when given, max/step/down are ignored")
          .real("max", &ScheduleParams::max, "q* or m^3/s", positive(),
                "ramp: highest level (largest multiple of step not above it)")
          .real("step", &ScheduleParams::step, "q* or m^3/s", positive(), "ramp: increment (paper: 5.7e-5)")
          .flag("down", &ScheduleParams::down, "ramp: come back down to 0 after the top")
          .choice("hold", [](auto& p) -> auto& { return p.hold.mode; },
                  {{"steady", HoldSpec::Mode::Steady}, {"duration", HoldSpec::Mode::Duration}},
                  "a level ends when steady (with a cap) or after a fixed duration")
          .real("duration", [](auto& p) -> auto& { return p.hold.duration; }, "s", positive(),
                "duration mode: simulated time per level")
          .real("window", [](auto& p) -> auto& { return p.hold.window; }, "s", positive(),
                "averaging window; p* of a level is the mean over its last window")
          .real("tolerance", [](auto& p) -> auto& { return p.hold.tolerance; }, "-", positive(),
                "steady mode: change of the windowed mean inlet pressure between two windows, in units of sigma'0")
          .real("min_duration", [](auto& p) -> auto& { return p.hold.min_duration; }, "s", non_negative(),
                "steady mode: no decision before this time")
          .real("max_duration", [](auto& p) -> auto& { return p.hold.max_duration; }, "s", positive(),
                "steady mode: cap on the level time (level flagged steady = 0)")
          .real("sem_bound", [](auto& p) -> auto& { return p.hold.sem_bound; }, "-", non_negative(),
                "steady mode: a level still unsteady at max_duration (bubbling) is held on in whole periods "
                "until the standard error of its mean p* is at most this (0 = off)")
          .real("sem_max_duration", [](auto& p) -> auto& { return p.hold.sem_max_duration; }, "s", positive(),
                "steady mode, sem_bound > 0: cap of such an extended level")
          .integer("sem_min_batches", [](auto& p) -> auto& { return p.hold.sem_min_batches; }, closed(2, 1000),
                   "steady mode, sem_bound > 0: whole periods (batches) at least in that standard error")
          .real("sem_batch", [](auto& p) -> auto& { return p.hold.sem_batch; }, "s", non_negative(),
                "steady mode, sem_bound > 0: shortest batch of that standard error (0 = the window); the "
                "study sets the bubbling period of the paper cycle, 0.5 s")
          .real("oscillation_std", [](auto& p) -> auto& { return p.hold.oscillation_std; }, "-", non_negative(),
                "steady mode, sem_bound > 0: a level whose p* spreads by more than this (standard deviation over "
                "its last two windows) when it would end is held on as oscillating (calibration: settled "
                "levels 0.001-0.005, bubbling 0.05)")
          .real("settle", &ScheduleParams::settle, "s", non_negative(), "zero-flux time before the first level");
  return t;
}

const ParamTable<RemeshParams>& remesh_table() {
  static const auto t =
      ParamTable<RemeshParams>("remesh", "Pore network updates and fluid solve frequency.")
          .integer("interval", &RemeshParams::interval, closed(0, 1e9),
                   "DEM steps between remeshes (0 = only the displacement trigger)")
          .real("max_displacement", &RemeshParams::max_displacement, "D", closed(0, 100),
                "remesh when a grain moved more than this since the last remesh (0 = off)")
          .real("min_displacement", &RemeshParams::min_displacement, "D", closed(0, 100),
                "the interval trigger waits until some grain moved more than this since the last remesh "
                "(0 = off: remesh every interval steps even in a bed at rest)")
          .integer("fluid_interval", &RemeshParams::fluid_interval, closed(1, 1000),
                   "DEM steps per pressure solve (1 = every step; forces held in between)")
          .integer("background_lag", &RemeshParams::background_lag, closed(0, 1e6),
                   "build each new mesh on a second thread while the run goes on with the current one, "
                   "and put it in use this many steps after the remesh was due (0 = build it in line; "
                   "below remesh.interval)");
  return t;
}

const ParamTable<MeasureParams>& measure_table() {
  static const auto t =
      ParamTable<MeasureParams>("measure", "Porosity and height measurements, and the level-end measures (docs/measure.md).")
          .real("region_width", &MeasureParams::region_width, "m", non_negative(),
                "width of the porosity band above the inlet (0 = inlet width)")
          .real("exclude_bottom", &MeasureParams::exclude_bottom, "D", closed(0, 100),
                "layer left out of the porosity band at the bottom")
          .real("exclude_top", &MeasureParams::exclude_top, "D", closed(0, 100),
                "layer left out of the porosity band below the bed top")
          .real("height_column", &MeasureParams::height_column, "D", open_closed(0, 1000),
                "column size of the bed-height measure (mean of column tops)")
          .flag("fields", &MeasureParams::fields,
                "at each level end: Laguerre porosity, effective stress, maps, cavity height, regime "
                "(levels.csv columns, measure/fields_NNNN.csv)")
          .flag("snapshots", &MeasureParams::snapshots,
                "write snapshots/start.snap and snapshots/level_NNNN.snap for `fluidize measure`");
  return t;
}

const ParamTable<OutputParams>& output_table() {
  static const auto t =
      ParamTable<OutputParams>("output", "Files written in --out.")
          .integer("series_interval", &OutputParams::series_interval, closed(1, 1e9), "DEM steps between series.csv rows")
          .integer("vtk_levels", &OutputParams::vtk_levels, closed(0, 1e9),
                   "VTK files at the end of every k-th level (0 = none)")
          .flag("vtk_network", &OutputParams::vtk_network,
                "VTK of the pore network too: throats network_NNNN.vtp, pores as tetrahedra pores_NNNN.vtu (pressure per pore)")
          .choice("vtk_format", &OutputParams::vtk_ascii, {{"binary", false}, {"ascii", true}},
                  "encoding of the VTK arrays: binary (raw appended, exact, smaller) or ascii (text, 9 digits)")
          .flag("plots", &OutputParams::plots,
                "PNG figures at the end (tools/plot/inject_levels.py; a failure is reported, the run's files stay)")
          .real("checkpoint_interval", &OutputParams::checkpoint_interval, "s", closed(0, 1e7),
                "wall time between the checkpoints written inside a level (checkpoint.bin, for `inject --resume`; "
                "one is written at every level end anyway); 0 = level ends only");
  return t;
}

const Schema& inject_schema() {
  static const Schema schema = {  // immutable list of the module tables, built once
      &packing_table(),          &dem::walls_table(),     &dem::particles_table(), &dem::contact_table(),
      &dem::damping_table(),     &dem::time_table(),      &dem::neighbour_table(),
      &dem::buoyancy_table(),    &pfv::fluid_table(),     &injection_table(),
      &schedule_table(),         &remesh_table(),         &measure_table(),
      &measure::measure_table(), &output_table(),         &run_table()};
  return schema;
}

std::vector<double> ScheduleParams::level_values() const {
  if (!levels.empty()) return levels;
  return ramp_levels(max, step, down);
}

namespace {

void check_schedule(const ParamSource& s, const ScheduleParams& c) {
  if (c.levels.empty() && c.step > c.max)
    throw s.error("schedule.step", fmt::format("must be <= schedule.max = {}", format_number(c.max)));
  if (c.levels.empty() && !(c.max / c.step <= kMaxLevels))
    throw s.error("schedule.step", fmt::format("must be >= schedule.max / {} = {}: the ramp would have {} levels",
                                               format_number(kMaxLevels), format_number(c.max / kMaxLevels),
                                               format_number(std::floor(c.max / c.step))));
  if (static_cast<double>(c.levels.size()) > kMaxLevels)
    throw s.error("schedule.levels", fmt::format("must hold at most {} levels", format_number(kMaxLevels)));
  const HoldSpec& h = c.hold;
  if (h.mode == HoldSpec::Mode::Duration && h.window > h.duration)
    throw s.error("schedule.window", fmt::format("must be <= schedule.duration = {} s", format_number(h.duration)));
  if (h.mode == HoldSpec::Mode::Steady) {
    if (2.0 * h.window > h.max_duration)
      throw s.error("schedule.window",
                    fmt::format("must be <= schedule.max_duration / 2 = {} s", format_number(0.5 * h.max_duration)));
    if (h.min_duration > h.max_duration)
      throw s.error("schedule.min_duration",
                    fmt::format("must be <= schedule.max_duration = {} s", format_number(h.max_duration)));
    if (h.sem_bound > 0.0 && h.sem_max_duration < h.max_duration)
      throw s.error("schedule.sem_max_duration",
                    fmt::format("must be >= schedule.max_duration = {} s", format_number(h.max_duration)));
  }
}

}  // namespace

InjectConfig read_inject_config(const ParamSource& s) {
  InjectConfig c;
  packing_table().read(s, c.packing);
  if (c.packing.file.empty() == c.packing.deposit.empty())
    throw s.error("packing.file", "give exactly one of packing.file (a packing) and packing.deposit "
                                  "(a deposit scenario)");
  c.granular = dem::system_config(s);  // threads from [run] too, walls from [box]
  c.box_origin_x = s.origin("box.periodic_x");
  c.box_origin_z = s.origin("box.periodic_z");
  pfv::fluid_table().read(s, c.flow);
  run_table().read(s, c.run);
  c.flow.threads = c.run.threads;

  injection_table().read(s, c.injection);
  if (c.injection.shape == InletShape::disc && !(c.injection.diameter > 0.0))
    throw s.error("injection.diameter", "must be > 0 m when injection.shape = \"disc\"");

  schedule_table().read(s, c.schedule);
  check_schedule(s, c.schedule);

  remesh_table().read(s, c.remesh);
  if (c.remesh.interval == 0 && c.remesh.max_displacement == 0.0)
    throw s.error("remesh.interval", "must be > 0 when remesh.max_displacement = 0 (some remesh trigger is needed)");
  if (c.remesh.interval > 0 && c.remesh.background_lag >= c.remesh.interval)
    throw s.error("remesh.background_lag",
                  fmt::format("must be < remesh.interval = {} (the mesh in build must be in use before the next "
                              "remesh is due)", c.remesh.interval));

  measure_table().read(s, c.measure);
  measure::measure_table().read(s, c.reading);
  c.reading.ghost_band = c.flow.ghost_band;
  c.reading.threads = c.run.threads;
  output_table().read(s, c.output);
  return c;
}

InjectConfig load_inject_config(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  return read_inject_config(io::Scenario(file, inject_schema(), overrides));
}

}  // namespace fluidize::coupling
