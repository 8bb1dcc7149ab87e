// Progress reporting on stderr for long runs.
//
// On a terminal one status line is redrawn in place; otherwise (a log file, CI) a plain line is
// printed at most every `interval_s` seconds. A quiet reporter prints nothing. The caller gives
// the fraction done and a short text (e.g. "step 1200  t=0.31 s  unbalanced=0.02"); the reporter
// adds the rate and the estimated time left.
#pragma once

#include <chrono>
#include <string>

namespace fluidize {

/// The counted part of a progress line: "LABEL: N/TOTAL UNIT (P%)  RATE UNIT/s  ETA T". `done`
/// may be fractional (a level under way); the count shows only the whole units finished (floor),
/// so the unit under way is not counted as done, while the percentage, rate and ETA use the
/// fraction. total <= 0: unknown (no total, no ETA). `elapsed_s`: since the start.
[[nodiscard]] std::string progress_text(const std::string& label, const std::string& unit, double done,
                                        double total, double elapsed_s);

class Progress {
 public:
  /// `label` starts every line; `unit` names what `done` counts ("steps", "levels").
  Progress(std::string label, std::string unit, bool quiet, double interval_s = 2.0);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Reports `done` units out of `total` (total <= 0: unknown, no ETA) with extra text.
  void update(double done, double total, const std::string& text = {});
  /// Ends the status line (prints a final line with the total time).
  void finish(const std::string& text = {});

 private:
  std::string label_, unit_;
  bool quiet_, tty_;
  double interval_s_;
  std::chrono::steady_clock::time_point start_, last_;
  bool printed_ = false, finished_ = false;
};

}  // namespace fluidize
