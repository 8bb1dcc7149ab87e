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
//
// Oscillating levels (bubbling in the chimney, period ~0.5 s, longer than a window): with
// `sem_bound` > 0, a steady-mode level still unsteady at its cap, or steady-looking while its
// samples of the last two windows spread by more than `oscillation_std` σ'0 (the window means of
// an oscillation can agree by chance), is held on in whole periods until the standard error of
// its mean is at most `sem_bound` σ'0, or until `sem_max_duration`. (An oscillation much slower
// than two windows caught quiet at a crest still passes for steady: no clock that looks at less
// than a period can tell.) The period T is read from the crossings of the mean (with a hysteresis of
// half a standard deviation, so that noise does not count); the samples after `min_duration` are
// cut into batches of max(window, T) ending at the last sample, and the standard error is that of
// the batch means (at least `sem_min_batches` of them): the usual batch-means estimate of a
// correlated signal's mean. The level's p* is then the mean over those whole batches.
#pragma once

#include <cstddef>
#include <deque>
#include <string>
#include <utility>
#include <vector>

namespace fluidize {
class ByteWriter;
class ByteReader;
}  // namespace fluidize

namespace fluidize::coupling {

/// Upper bound on the number of levels of a schedule (a ramp max / step, or a list).
inline constexpr double kMaxLevels = 1e5;
/// Ramp Δ..NΔ (then back to 0 if `down`). max ≥ step > 0, at most kMaxLevels. Each value is
/// k·step, no accumulation.
std::vector<double> ramp_levels(double max, double step, bool down);

struct HoldSpec {
  enum class Mode { Duration, Steady };
  Mode mode = Mode::Steady;
  double duration = 0.2;      ///< Duration mode: simulated time per level [s]
  double window = 0.05;       ///< averaging window [s] (both modes: p* is the mean over it)
  double tolerance = 0.005;   ///< Steady mode: change of the windowed mean, in units of σ'0
  double min_duration = 0.1;  ///< Steady mode: no decision before this time [s]
  double max_duration = 1.0;  ///< Steady mode: cap [s]
  /// Steady mode: hold a level still unsteady at the cap until the standard error of its mean
  /// is at most this, in units of σ'0 (0 = off: the level ends at the cap).
  double sem_bound = 0.0;
  double sem_max_duration = 3.0;  ///< cap of such an extended level [s], >= max_duration
  int sem_min_batches = 4;        ///< batches (whole periods) at least in that estimate
  /// Shortest batch of that estimate [s] (0: the window). A slow oscillation seen over less than
  /// two of its periods shows no period yet; batches shorter than it would make its mean look
  /// well known. The study sets the bubbling period measured on the paper cycle (about 0.5 s).
  double sem_batch = 0.0;
  /// A level is oscillating when the standard deviation of its samples over the last two windows
  /// exceeds this, in units of σ'0 (calibration: settled levels of the paper cycle spread by
  /// 0.001-0.005, bubbling ones by about 0.05).
  double oscillation_std = 0.02;

  /// Throws std::invalid_argument on an inconsistent spec (non-positive window, window longer
  /// than the duration or the cap, min > max).
  void check() const;
};

/// Statistics of the last window of a level (or of its whole batches when it was extended).
struct WindowStats {
  double mean = 0.0;     ///< mean of the samples in the last window
  double std = 0.0;      ///< population standard deviation of those samples
  std::size_t count = 0;
  double sem = 0.0;      ///< standard error of the mean (batch means; see the top of this file)
  double period = 0.0;   ///< oscillation period found [s] (0: none)
  int batches = 0;       ///< batches of that estimate
  bool extended = false; ///< the level was held beyond max_duration for its standard error
};

/// Batch-means estimate over the samples (t, p) with t >= t0: the oscillation period from the
/// crossings of the mean (hysteresis half a standard deviation), batches of max(min_batch,
/// period) ending at the last sample, their mean, the standard error of the batch means and the
/// population standard deviation of the samples they cover. Fewer than two batches: sem = inf.
/// A "period" whose half periods hold fewer than ten samples on average is noise: period 0.
WindowStats batch_stats(const std::vector<std::pair<double, double>>& samples, double t0, double min_batch);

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
  /// Mean and standard deviation over the last window (all samples if fewer), with the standard
  /// error of that window's mean from four batches.
  [[nodiscard]] WindowStats last_window() const;
  /// What the level reports: last_window(), or the whole-batch statistics of an extended level.
  [[nodiscard]] WindowStats level_stats() const;
  /// Time of the last sample.
  [[nodiscard]] double time() const { return t_last_; }
  /// Time still to go at most (for the ETA): cap or duration minus the time so far.
  [[nodiscard]] double remaining_max() const;
  /// The clock's state (samples, history, flags) for a checkpoint; load() on a clock built with
  /// the same spec and scale continues exactly where save() was called.
  void save(ByteWriter& w) const;
  void load(ByteReader& r);

 private:
  [[nodiscard]] bool criterion() const;
  [[nodiscard]] double window_std() const;  // std of the samples of the last two windows
  HoldSpec spec_;
  double scale_;
  std::deque<std::pair<double, double>> samples_;  // (t, p), covering the last two windows
  std::vector<std::pair<double, double>> history_;  // (t, p) after min_duration (sem_bound > 0)
  double next_check_ = 0.0;                         // time of the next standard-error check
  WindowStats extended_;                            // stats of an extended level
  bool extending_ = false;                          // held on for its standard error
  double t_last_ = 0.0;
  double ok_since_ = -1.0;  // time from which the criterion held continuously (< 0: not holding)
  bool done_ = false, steady_ = false;
};

}  // namespace fluidize::coupling
