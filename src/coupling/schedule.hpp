// The flux schedule of an injection run and the rule that ends each level.
//
// Levels: either an explicit list, or a ramp Δ, 2Δ, …, NΔ (N = the largest count with NΔ ≤ max)
// followed, when `down` is set, by (N−1)Δ, …, Δ, 0 — the paper's cycle with Δq* = 0.000057.
// Values are in the schedule's unit (q* or physical Q); the run converts them.
//
// Ending a level (LevelClock): in `duration` mode after a fixed simulated time; in `steady` mode
// when the mean inlet pressure over the last `window` differs from the mean over the window before
// by less than `tolerance` σ'0 (that is, in p* units) and has done so continuously for a quarter
// of a window (so that a fluctuating signal whose window means merely cross is not taken as
// steady), not before `min_duration`, and at the latest at `max_duration` (the level is then
// flagged as capped). The level's p* and its standard
// deviation are those of the samples of the last window.
#pragma once

#include <cstddef>
#include <deque>
#include <string>
#include <utility>
#include <vector>

namespace fluidize::coupling {

/// Ramp Δ..NΔ (then back to 0 if `down`). max ≥ step > 0. Each value is k·step, no accumulation.
std::vector<double> ramp_levels(double max, double step, bool down);

struct HoldSpec {
  enum class Mode { Duration, Steady };
  Mode mode = Mode::Steady;
  double duration = 0.2;      ///< Duration mode: simulated time per level [s]
  double window = 0.05;       ///< averaging window [s] (both modes: p* is the mean over it)
  double tolerance = 0.005;   ///< Steady mode: change of the windowed mean, in units of σ'0
  double min_duration = 0.1;  ///< Steady mode: no decision before this time [s]
  double max_duration = 1.0;  ///< Steady mode: cap [s]

  /// Throws std::invalid_argument on an inconsistent spec (non-positive window, window longer
  /// than the duration or the cap, min > max).
  void check() const;
};

/// Statistics of the last window of a level.
struct WindowStats {
  double mean = 0.0;     ///< mean of the samples in the last window
  double std = 0.0;      ///< population standard deviation of those samples
  std::size_t count = 0;
};

/// Watches the inlet pressure of one level and says when the level ends.
class LevelClock {
 public:
  /// `scale` converts the tolerance into pressure units (σ'0 [Pa]); > 0.
  LevelClock(HoldSpec spec, double scale);

  /// Adds a sample at time `t` since the level started (non-decreasing) with value `p`.
  void add(double t, double p);
  /// True when the level is over (duration reached, steady, or capped).
  [[nodiscard]] bool done() const { return done_; }
  /// True when the steady criterion held at the end (in duration mode: evaluated at the end).
  [[nodiscard]] bool steady() const { return steady_; }
  /// Mean and standard deviation over the last window (all samples if fewer).
  [[nodiscard]] WindowStats last_window() const;
  /// Time of the last sample.
  [[nodiscard]] double time() const { return t_last_; }
  /// Time still to go at most (for the ETA): cap or duration minus the time so far.
  [[nodiscard]] double remaining_max() const;

 private:
  [[nodiscard]] bool criterion() const;
  HoldSpec spec_;
  double scale_;
  std::deque<std::pair<double, double>> samples_;  // (t, p), covering the last two windows
  double t_last_ = 0.0;
  double ok_since_ = -1.0;  // time from which the criterion held continuously (< 0: not holding)
  bool done_ = false, steady_ = false;
};

}  // namespace fluidize::coupling
