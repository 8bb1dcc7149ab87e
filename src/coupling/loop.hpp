// The coupled DEM–PFV time loop of a localized-injection run.
//
// Per DEM step (every `fluid_interval` steps for the fluid part):
//   1. pore volume rates from the particle velocities and the pressure solve (FlowModel::solve);
//      with fluid_interval k > 1 the velocities passed are the mean velocities since the last
//      solve (displacement / elapsed time), so the volume change of every pore is accounted for;
//   2. fluid forces and torques into the DEM external-force arrays (held until the next solve);
//   3. one DEM step (gravity on the buoyant weight, so the pressure is the excess pressure).
// With `remesh_lag` L > 0 a remesh due after step s starts a new mesh on the positions of step s
// (FlowModel::start_remesh, built on another thread by the pfv adapter), the run goes on with the
// current mesh for L steps and the new one is used from step s + L + 1 on (after the DEM step
// s + L): a fixed lag, so the run does not depend on the machine's speed or the thread count. The
// triggers count from the start (step s) and are not looked at while a mesh is in build (L is
// below remesh_interval). A checkpoint holds a mesh in build as its positions and the steps left;
// the resumed run builds it again.
// Remesh when `remesh_interval` steps have passed or when some grain moved more than
// `remesh_displacement` since the last remesh, whichever comes first; with
// `remesh_min_displacement` > 0 the count trigger waits until some grain has moved more than that
// (a bed at rest keeps its mesh). The flow model finds its inlet cells again at each remesh.
// Levels: the injected flux is set to each value of `levels_Q` in turn; a LevelClock on the inlet
// pressure ends the level; then the porosity above the inlet and the bed height are measured and a
// LevelRecord is produced.
#pragma once

#include <chrono>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "coupling/dimensionless.hpp"
#include "coupling/models.hpp"
#include "coupling/records.hpp"
#include "coupling/schedule.hpp"

namespace fluidize::coupling {

struct LoopSettings {
  std::vector<double> levels_Q;    ///< total flux of each level [m³/s]
  HoldSpec hold;                   ///< when a level ends
  double settle = 0.0;             ///< zero-flux time before the first level [s]
  Scales scales;                   ///< σ'0, D, μ, s for p*, q*, q*_k
  long remesh_interval = 500;      ///< steps; 0 = no count trigger
  double remesh_displacement = 0;  ///< [m]; 0 = no displacement trigger
  double remesh_min_displacement = 0;  ///< [m]; count trigger only past this displacement (0 = always)
  long fluid_interval = 1;         ///< DEM steps per pressure solve
  /// Steps between the start of a remesh and its new mesh's use (FlowModel::start_remesh, which
  /// may build it on another thread); 0 = remesh in line. Below remesh_interval when that is > 0.
  long remesh_lag = 0;
  double inlet_x0 = 0.0;           ///< centre of the porosity band [m]
  double region_width = 0.0;       ///< width of the porosity band above the inlet [m]
  double exclude_bottom = 0.0;     ///< layer left out at the bottom [m]
  double exclude_top = 0.0;        ///< layer left out below the bed top [m]
  double height_column = 0.0;      ///< column size of the height measure [m]
  long series_interval = 50;       ///< steps between series records

  /// Throws std::invalid_argument on inconsistent settings.
  void check() const;
};

/// Wall-clock split of a run [s] and counters.
struct Timings {
  double dem_s = 0.0, remesh_s = 0.0, solve_s = 0.0, forces_s = 0.0, other_s = 0.0, total_s = 0.0;
  long steps = 0, solves = 0, remeshes = 0;
  long remeshes_deferred = 0;  ///< count triggers that waited for remesh_min_displacement
  double remesh_start_s = 0.0;  ///< the first remesh, at the start (in remesh_s too): its fresh
                                ///< ordering has no earlier mesh to keep, unlike a level change's
};

/// Per level: the coupled step's wall time (DEM + solve + forces) over all its steps, and over
/// its steady steps: those not among the first two on a new mesh (the first solve on a mesh
/// starts with no carried solution and on cold caches). The steady mean is the rule
/// bench/peers/yade_inject.py applies to YADE (a level's steps after its remesh step and the one
/// after it), for a like-for-like step figure; the first step on each new mesh is timed apart, as
/// YADE's remesh step includes its step. Not in checkpoints: after a resume, the resumed part
/// only.
struct LevelTiming {
  long steps = 0, steady_steps = 0;
  double coupled_s = 0.0, steady_coupled_s = 0.0;
  long first_steps = 0;         ///< first steps on a new mesh (YADE's remesh step's twin)
  double first_coupled_s = 0.0;
};

struct ProgressInfo {
  int level = 0, levels = 0;  ///< current level (0-based) and count
  double fraction = 0.0;      ///< levels done, fractional: in [level, level + 1) (the running one not done)
  double q_star = 0.0, p_star = 0.0, steps_per_s = 0.0;
  double sim_time_s = 0.0;
};

/// Receives the results as they come. Default: ignore.
class LoopObserver {
 public:
  virtual ~LoopObserver() = default;
  virtual void on_series(const SeriesRecord& /*r*/) {}
  /// The static state at the start: after the settle (schedule.settle), before the first level.
  virtual void on_start(const GranularModel& /*g*/, const FlowModel& /*f*/) {}
  /// End of a level; `fluid_force` is the force array applied to the particles.
  virtual void on_level(const LevelRecord& /*r*/, const GranularModel& /*g*/, const FlowModel& /*f*/,
                        std::span<const Vec3> /*fluid_force*/) {}
  virtual void on_progress(const ProgressInfo& /*p*/) {}
  /// Asked after every step, at a point where the loop's state is whole (the step and its
  /// level bookkeeping done): true to have on_checkpoint called now.
  virtual bool checkpoint_due() { return false; }
  /// At such a point when checkpoint_due() said so, and after every level end (after on_level):
  /// `loop.save()` then gives the whole state. May throw to stop the run (after a signal).
  virtual void on_checkpoint(const class InjectionLoop& /*loop*/, bool /*level_end*/) {}
};

struct RunSummary {
  std::vector<LevelRecord> levels;
  Timings timings;
  std::vector<LevelTiming> level_timings;  ///< index = level
  double initial_porosity = 0.0, final_porosity = 0.0;  ///< band above the inlet
  double initial_height = 0.0, final_height = 0.0;      ///< [m]
  double max_mass_residual = 0.0;                       ///< over every solve
  double sim_time_s = 0.0;
};

/// Porosity of the band above the inlet and bed height of the current positions.
struct BedState {
  double porosity = 0.0, height = 0.0;
};
BedState measure_bed(const LoopSettings& s, const GranularModel& g);

/// Largest displacement between two position sets, by the minimum image in x and z (a period
/// <= 0: a walled axis, no image).
double max_displacement(std::span<const Vec3> a, std::span<const Vec3> b, double period_x,
                        double period_z);

class InjectionLoop {
  using Clock_point = std::chrono::steady_clock::time_point;

 public:
  /// The models must outlive the loop; `settings.check()` is called.
  InjectionLoop(LoopSettings settings, GranularModel& granular, FlowModel& flow);
  /// Runs the whole schedule. Throws std::runtime_error if a pressure or force is not finite.
  /// The same as begin(), hold_level() for each of settings.levels_Q, summary().
  RunSummary run(LoopObserver& observer);

  // --- Driving the loop by hand (coupling/session.hpp, the Python module) ---------------------
  /// First remesh, then the zero-flux settle (settings.settle); calls on_start. Once, first.
  void begin(LoopObserver& observer);
  /// One coupled step at flux Q [m^3/s] (the injection is reset when Q changes), outside any level
  /// (series rows carry the index of the next level).
  void step(double Q, LoopObserver& observer);
  /// A whole level at flux Q, ended by the hold rule (settings.hold); calls on_level and returns
  /// its record.
  LevelRecord hold_level(double Q, LoopObserver& observer);
  /// What run() returns, for the levels held so far.
  [[nodiscard]] RunSummary summary();
  [[nodiscard]] bool begun() const { return begun_; }
  /// Fluid force on each particle [N], from the last solve (held between solves).
  [[nodiscard]] std::span<const Vec3> fluid_force() const { return force_; }
  [[nodiscard]] double inlet_pressure() const { return p_inlet_; }  ///< last solve [Pa]
  [[nodiscard]] double time() const { return sim_time_; }           ///< simulated [s]
  [[nodiscard]] const Timings& timings() const { return t_; }
  [[nodiscard]] const std::vector<LevelTiming>& level_timings() const { return level_t_; }
  [[nodiscard]] const LoopSettings& settings() const { return s_; }
  /// Levels held so far (the next level's index).
  [[nodiscard]] int levels_done() const { return level_; }

  // --- Checkpoints ------------------------------------------------------------------------------
  /// The loop's whole state at a step boundary (counters, held forces, the level in progress
  /// with its clock, the records so far) followed by the models' (save_state). Only valid where
  /// the loop calls LoopObserver::on_checkpoint.
  void save(ByteWriter& w) const;
  /// Before begin(): puts back a state written by save() of a loop with the same settings and
  /// models built the same way (the pore mesh is rebuilt on the positions of the last remesh).
  /// run() then continues where the saved run was: the rest of the settle or of the level in
  /// progress, then the next levels. Throws std::runtime_error when the state does not fit.
  void load(ByteReader& r);

 private:
  void do_step(double Q, int level, LoopObserver& obs, double& p_inlet);
  void remesh();
  void remesh_policy();  // after a DEM step: remesh (or start one) when a trigger is due
  void start_remesh();   // remesh_lag > 0: the next mesh begins on the current positions
  void finish_remesh();  // ... and is put in use remesh_lag steps later
  void settle(LoopObserver& obs);
  bool begun_ = false;
  bool restored_ = false;      // load() was called: begin() does not remesh again
  bool started_ = false;       // the settle is over (on_start called)
  long settle_done_ = 0;       // settle steps done
  // the level in progress (hold_level), kept here so a checkpoint can hold it
  bool in_level_ = false;
  std::optional<LevelClock> clock_;
  long level_k_ = 0;           // steps done in it
  double level_Q_ = 0.0;
  double p_inlet_ = 0.0, current_Q_ = 0.0, previous_Q_ = 0.0;
  int level_ = 0;  // levels held so far
  double sim_done_ = 0.0, share_used_ = 0.0;  // for the progress estimate
  Clock_point start_{};
  RunSummary sum_;
  LoopSettings s_;
  GranularModel& g_;
  FlowModel& f_;
  double image_x_, image_z_;  // periods of the periodic axes, 0 for a walled axis
  std::vector<Vec3> force_, torque_, at_remesh_, at_solve_, mean_vel_;
  long since_remesh_ = 0, since_solve_ = 0;
  long since_mesh_ = 0;  ///< steps since a mesh was put in use (timings only: LevelTiming)
  std::vector<LevelTiming> level_t_;
  // a remesh in progress (remesh_lag > 0): the steps until its mesh is used and the positions it
  // is built on; at_remesh_ stays the positions of the mesh in use (a checkpoint rebuilds it)
  bool pending_ = false;
  long pending_left_ = 0;
  std::vector<Vec3> at_build_;
  double sim_time_ = 0.0;
  Timings t_;
  double max_residual_ = 0.0;
};

}  // namespace fluidize::coupling
