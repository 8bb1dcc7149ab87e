// An injection run that a program drives: the models of `fluidize inject` (prepare_inject: the
// same layer, inlet, calibration, DEM and pore model), stepped, held level by level at fluxes the
// caller chooses, with the state readable in between. The Python module's `fluidize.Injection`
// is a thin binding over it. It writes no files; the level records and series rows are kept.
//
// A session that holds the scenario's levels in order (hold_level(settings().levels_Q[k]) for
// k = 0, 1, ...) runs exactly the steps of `fluidize inject` on the same scenario: its level
// records equal levels.csv's (the level-end measures of [measure] aside).
//
// Arrays: positions(), velocities(), fluid_force() and pore_pressure() point into the models'
// storage. Particle arrays keep their size and order for the whole run (the DEM does not
// reorder during a run); their values change at every step. pore_pressure() is resized at each
// remesh (remeshes() counts them): a pointer taken before a remesh is then invalid.
#pragma once

#include <functional>
#include <span>
#include <vector>

#include "coupling/inject_run.hpp"
#include "coupling/loop.hpp"
#include "coupling/records.hpp"

namespace fluidize::coupling {

class InjectSession {
 public:
  /// Builds the models (InputError naming file and key on bad input, before any work).
  InjectSession(const InjectConfig& config, const InjectOptions& options);
  ~InjectSession();
  InjectSession(const InjectSession&) = delete;
  InjectSession& operator=(const InjectSession&) = delete;

  /// First remesh and settle; the other calls do it first when it has not been done.
  void begin();
  /// `count` coupled steps at the current flux.
  void step(long count = 1);
  /// Imposed total flux Q [m^3/s] for the next steps (q* through scales().flux(q*)).
  void set_flux(double Q);
  [[nodiscard]] double flux() const { return Q_; }
  /// A level at Q, ended by the scenario's hold rule; the flux stays Q afterwards.
  LevelRecord hold_level(double Q);
  /// Called at the end of every level (by hold_level) with its record.
  std::function<void(const LevelRecord&)> on_level;
  /// Called every 100 steps; may throw to stop (the Python module's Ctrl-C).
  std::function<void()> poll;

  [[nodiscard]] const LoopSettings& settings() const { return setup_.settings; }
  [[nodiscard]] const Scales& scales() const { return setup_.result.scales; }
  /// Before-run figures: kappa0_pfv, kappa0_kc, aperture_star, aspect, dt, particles.
  [[nodiscard]] const InjectResult& setup_figures() const { return setup_.result; }
  [[nodiscard]] const std::vector<LevelRecord>& levels() const { return levels_; }
  [[nodiscard]] const std::vector<SeriesRecord>& series() const { return series_; }
  [[nodiscard]] RunSummary summary();

  [[nodiscard]] std::span<const Vec3> positions() const { return setup_.granular->positions(); }
  [[nodiscard]] std::span<const Vec3> velocities() const { return setup_.granular->velocities(); }
  [[nodiscard]] std::span<const double> radii() const { return setup_.granular->radii(); }
  [[nodiscard]] std::span<const Vec3> fluid_force() const { return loop_->fluid_force(); }
  /// Pressure of each pore after the last solve [Pa] (excess pressure; size = pores()).
  [[nodiscard]] std::span<const double> pore_pressure() const;
  /// The pore network of the current mesh (a copy: centres, volumes, pressures, throats).
  [[nodiscard]] PoreNetwork network() const { return setup_.flow->solver().network(); }
  [[nodiscard]] double inlet_pressure() const { return loop_->inlet_pressure(); }  ///< [Pa]
  [[nodiscard]] double time() const { return loop_->time(); }                       ///< [s]
  [[nodiscard]] long steps() const { return loop_->timings().steps; }
  [[nodiscard]] long remeshes() const { return loop_->timings().remeshes; }
  [[nodiscard]] double period_x() const { return setup_.granular->period_x(); }
  [[nodiscard]] double period_z() const { return setup_.granular->period_z(); }

 private:
  class Recorder;
  InjectSetup setup_;
  std::unique_ptr<Recorder> recorder_;
  std::unique_ptr<InjectionLoop> loop_;
  std::vector<LevelRecord> levels_;
  std::vector<SeriesRecord> series_;
  double Q_ = 0.0;
};

}  // namespace fluidize::coupling
