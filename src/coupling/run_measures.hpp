// The level-end measures of an injection run (measure/level.hpp) and the snapshots that let
// `fluidize measure` redo them: driven by the inject run's file observer.
//
//   start  (after the settle): snapshots/start.snap, the reference σ'_yy,0 of the fluidized zone
//          (when the run has no settle, the contacts come from one probe step on a copy of the
//          layer, so the run itself is unchanged), measure/fields_start.csv;
//   series (every output.series_interval steps): exponential moving averages of every grain's
//          velocity, speed and contact stress moment (time constant schedule.window), the column
//          porosity peak above the inlet for series.csv;
//   level end: snapshots/level_NNNN.snap, measure/fields_NNNN.csv, a row of measure/measure.csv,
//          and the new levels.csv columns (porosity_laguerre, cavity_height, regime, bubbling).
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "coupling/adapters.hpp"
#include "coupling/config.hpp"
#include "coupling/dimensionless.hpp"
#include "coupling/records.hpp"
#include "io/snapshot.hpp"
#include "measure/level.hpp"

namespace fluidize::coupling {

/// What a snapshot needs besides the models' state.
struct RunInfo {
  Scales scales;
  double density = 0.0, fluid_density = 0.0, gravity = 0.0;
  double kappa0_pfv = 0.0;
  std::string shape = "band";
  double x0 = 0.0, z0 = 0.0, width = 0.0;
  double region_width = 0.0, exclude_bottom = 0.0, exclude_top = 0.0;  ///< [m]
  double height_column = 0.0;     ///< [m]
  double velocity_window = 0.0;   ///< [s]
};

class RunMeasures {
 public:
  RunMeasures(const std::filesystem::path& out, const InjectConfig& config, RunInfo info,
              const DemGranular& granular, const PfvFlow& flow);

  [[nodiscard]] bool fields() const { return fields_; }
  /// Fills the series record's column peak and updates the moving averages.
  void on_series(SeriesRecord& r);
  void on_start();
  /// Fills the level record's measure columns; returns the particle fields of the level (for
  /// the particle VTK) when measured.
  const measure::ParticleFields* on_level(LevelRecord& r, std::span<const Vec3> fluid_force);
  void close();

  /// q* of the first increasing level in the cavity regime and in the chimney regime (0 if none).
  [[nodiscard]] double cavity_onset_q() const { return cavity_q_; }
  [[nodiscard]] double chimney_q() const { return chimney_q_; }
  [[nodiscard]] double measure_seconds() const { return seconds_; }
  /// The moving averages, the level's column heights, the reference of the fluidized zone and
  /// measure.csv so far (checkpoints); load() continues a run where save() was called.
  void save(ByteWriter& w) const;
  void load(ByteReader& r);

 private:
  io::Snapshot snapshot(int level, std::span<const Vec3> fluid_force) const;
  std::filesystem::path out_;
  bool fields_, snapshots_;
  measure::MeasureParams params_;
  RunInfo info_;
  const DemGranular& granular_;
  const PfvFlow& flow_;
  std::vector<Vec3> mean_v_, mean_md_, mean_mo_;  // velocity, stress moment (diag, off-diag)
  std::vector<double> mean_s_;
  double last_sample_ = -1.0;
  std::vector<double> level_heights_, level_p_;
  int level_of_heights_ = -2;
  std::optional<measure::Reference> reference_;
  std::unique_ptr<measure::SummaryWriter> summary_;
  measure::LevelMeasures last_;
  double cavity_q_ = 0.0, chimney_q_ = 0.0, seconds_ = 0.0;
  // on_series' contact arrays, kept between samples (1784 samples of 15k contacts in the paper
  // cycle: no fresh allocation and copy per sample)
  std::vector<dem::ContactForce> sample_contacts_;
  std::vector<std::int32_t> sample_i_, sample_j_;
  std::vector<Vec3> sample_force_, sample_point_;
};

}  // namespace fluidize::coupling
