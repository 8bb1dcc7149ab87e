// Output tables of an injection run.
//
// levels.csv — one row per flux level, written (and made visible) as soon as the level ends:
//   q_star, Q [m³/s], p_star (mean over the level's last window), p_star_std, p_inlet_pa [Pa],
//   qk_star (q*_k with K from the current mean porosity above the inlet, Kozeny–Carman),
//   height [m], porosity (mean over the band above the inlet), steady (1 steady, 0 capped),
//   sim_time_s (simulated time at the end of the level), wall_time_s (since the run started),
//   then level (index), direction (+1 up, −1 down, 0 flat), steps (DEM steps so far),
//   qk_pfv_star (q*_k with the PFV permeability of the initial packing, Scales::kc_factor),
//   p_star_sem (standard error of p*: four batches of the last window, or the whole-period
//   batches of a level held on for it, coupling/schedule.hpp), oscillation_period_s (period of
//   the inlet pressure in the level, 0 when none was found), extended (1 when held beyond
//   schedule.max_duration until p_star_sem <= schedule.sem_bound),
//   then the level-end measures (measure.fields; -1 when off): porosity_laguerre (Laguerre cell
//   porosity of the particles in the band above the inlet, beside the slab `porosity`),
//   cavity_height (H_c / H, the sigma'_yy criterion), regime (0 static/expansion, 1 cavity,
//   2 chimney), bubbling (0/1), cavity_height_motion (H_c / H by the grain-motion criterion).
// series.csv — one row every output.series_interval steps:
//   time_s, level, Q, q_star, p_inlet_pa, p_star, height, kinetic_energy_j, then column_peak_height
//   [m] and column_peak_porosity: the slab of largest porosity in the band above the inlet (slabs
//   of one D; -1 when measure.fields is off), whose rise marks bubbles.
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
