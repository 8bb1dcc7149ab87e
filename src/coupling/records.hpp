// Output tables of an injection run.
//
// levels.csv — one row per flux level, written (and made visible) as soon as the level ends;
// series.csv — one row every output.series_interval steps. Their columns, units and definitions
// are io::columns::levels() and io::columns::series() (io/columns.hpp, docs/outputs.md); the
// records below hold the values in that order (level_values, series_values).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "io/csv.hpp"

namespace fluidize::coupling {

struct LevelRecord {
  double q_star = 0.0, Q = 0.0, p_star = 0.0, p_star_std = 0.0, p_inlet_pa = 0.0, qk_star = 0.0;
  double height = 0.0, porosity = 0.0;
  bool steady = false;
  double sim_time_s = 0.0, wall_time_s = 0.0;
  int level = 0, direction = 0;
  long steps = 0;
  double qk_pfv_star = 0.0;
  double p_star_sem = 0.0;        ///< standard error of p* (batch means)
  double oscillation_period_s = 0.0;  ///< period of the inlet pressure found in the level [s] (0: none)
  bool extended = false;          ///< held beyond schedule.max_duration for its standard error
  double porosity_laguerre = -1.0, cavity_height = -1.0;
  int regime = -1, bubbling = -1;
  double cavity_height_motion = -1.0;
};

struct SeriesRecord {
  double time_s = 0.0;
  int level = 0;
  double Q = 0.0, q_star = 0.0, p_inlet_pa = 0.0, p_star = 0.0, height = 0.0, kinetic_energy_j = 0.0;
  double column_peak_height = -1.0, column_peak_porosity = -1.0;
};

/// Column names, in order.
const std::vector<std::string>& level_columns();
const std::vector<std::string>& series_columns();
/// A record's values in the order of its columns (what a CSV row holds).
std::vector<double> level_values(const LevelRecord& r);
std::vector<double> series_values(const SeriesRecord& r);

/// levels.csv; each row is visible on disk once written (checkpoint).
class LevelsWriter {
 public:
  explicit LevelsWriter(const std::filesystem::path& path);
  void add(const LevelRecord& r);
  void close() { csv_.close(); }
  [[nodiscard]] io::CsvWriter& csv() { return csv_; }  ///< for checkpoints
  [[nodiscard]] const io::CsvWriter& csv() const { return csv_; }

 private:
  io::CsvWriter csv_;
};

/// series.csv; rows become visible at every checkpoint() (called at the end of each level).
class SeriesWriter {
 public:
  explicit SeriesWriter(const std::filesystem::path& path);
  void add(const SeriesRecord& r);
  void checkpoint() { csv_.checkpoint(); }
  void close() { csv_.close(); }
  [[nodiscard]] io::CsvWriter& csv() { return csv_; }  ///< for checkpoints
  [[nodiscard]] const io::CsvWriter& csv() const { return csv_; }

 private:
  io::CsvWriter csv_;
};

/// +1 when `value` is above `previous`, −1 below, 0 equal (direction of the level in the cycle).
int level_direction(double previous, double value);

}  // namespace fluidize::coupling
