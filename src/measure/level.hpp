// All measures of one level-end snapshot, shared by `fluidize measure` (on saved snapshots) and
// by `inject` (at each level end): per-particle porosity and effective stress, the coarse-grained
// maps, the fluidized zone and cavity height against the start of the run, the Laguerre porosity
// above the inlet, and (band inlet) the comparison with the closed form. Knows nothing of the
// time loop: a Snapshot in, values out.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/params.hpp"
#include "io/csv.hpp"
#include "io/snapshot.hpp"
#include "io/vtk.hpp"
#include "measure/coarse.hpp"
#include "measure/particles.hpp"
#include "measure/reading.hpp"

namespace fluidize::measure {

/// Parameters of the measures (the [measure] keys of the inject scenario, the options of
/// `fluidize measure`); documented once in measure_param_section().
struct MeasureParams {
  double kernel_width = 1.0;    ///< Gaussian kernel deviation w [D], > 0
  double grid_spacing = 0.5;    ///< grid cell size [D], > 0
  double threshold = 0.1;       ///< fluidized where σ'_yy/σ'_yy,0 < threshold (paper: 0.1)
  double chimney_margin = 2.0;  ///< rows within this of the bed top are not evaluated [D]
  double bubble_rise = 0.1;     ///< a bubble rise climbs at least this fraction of H [-]
  double bubble_slack = 1.0;    ///< ... without falling back by more than this [D]
  double bubble_p_std = 0.01;   ///< and p* fluctuates by at least this over the level [σ'0]
  double motion_threshold = 0.005;  ///< grain-motion criterion: moving where the time-averaged
                                    ///< grain speed exceeds this [m/s] (a calibration, docs/measure.md)
  double ghost_band = 2.5;      ///< ghost band of the power cells [max diameters] (widened when
                                ///< too narrow; inject passes fluid.ghost_band)
  int threads = 1;              ///< threads of the coarse-grained maps (not a key: inject passes
                                ///< run.threads; the maps are the same for any count)
};

/// The [measure] keys of these fields (core/params.hpp): key, unit, default, range, meaning.
/// `ghost_band` and `threads` are not keys (inject passes fluid.ghost_band and run.threads). The inject scenario composes this
/// table beside coupling's own [measure] keys.
const ParamTable<MeasureParams>& measure_table();
/// Throws InputError("<where>: <key> = <value>: <rule>") when a field is outside its spec.
void validate(const MeasureParams& p, const std::string& where);

struct GridField {
  std::string name;
  std::string unit;
  std::vector<double> values;  ///< per cell (GridSpec::index)
};

/// The time-averaged σ'_yy map of the start of the run (the zone field: sigma_yy_mean, or
/// sigma_yy_slab for a disc orifice): the reference of the fluidized zone.
struct Reference {
  GridSpec grid;
  std::vector<double> sigma_yy;
  std::string field;  ///< the map it was taken from
};

/// The maps the cavity criteria read: a band inlet is 2D-invariant, so the z-averaged maps
/// (sigma_yy_mean, speed); a disc orifice's cavity is a dome over the orifice, diluted by the
/// depth average, so the maps of the vertical slab through the orifice centre z = z0 (the 3D
/// kernel on that plane, coarse.hpp slab_weights: sigma_yy_slab, speed_slab).
const char* zone_field_name(const std::string& shape);
const char* motion_field_name(const std::string& shape);

struct LevelMeasures {
  int level = -1;
  double q_star = 0.0, p_star = 0.0, height = 0.0;
  double x0 = 0.0;                ///< inlet centre [m] (x_star of the maps is relative to it)
  GridSpec grid;
  std::vector<GridField> fields;  ///< the maps, in the order of the fields CSV
  ParticleFields particles;
  FluidizedZone zone;             ///< empty without a reference
  bool has_reference = false;
  MotionZone motion;              ///< the grain-motion criterion (always evaluated)
  std::string zone_field, motion_field;  ///< the maps the two criteria read
  ColumnPeak column;              ///< porosity peak of the column above the inlet
  double porosity_laguerre = 0.0; ///< Laguerre porosity of the band above the inlet
  double porosity_bulk = 0.0;     ///< Laguerre porosity of the whole width, from exclude_bottom up
                                  ///< to chimney_margin below the bed top (the paper's "average,
                                  ///< excluding the free surface")
  bool band = false;              ///< band inlet: the closed-form comparison below is filled
  double analytic_qk = 0.0;       ///< q*_k of the comparison (the run's current K: qk_pfv_star)
  double p_inlet_analytic = 0.0;  ///< analytic inlet p* at that q*_k
  double p_error_inlet_max = 0.0; ///< max |p error| over the inlet region (see docs/measure.md)
  double p_error_far_mean = 0.0;  ///< mean |p error| over the far field
  double cavity_analytic = 0.0;   ///< analytic H_c/H at the current K
  double cavity_analytic_k0 = 0.0;///< analytic H_c/H at the initial K (q*/κ0_pfv)
  double cells_s = 0.0, grid_s = 0.0;  ///< wall seconds: power cells + stress, maps

  [[nodiscard]] const GridField* field(const std::string& name) const;
};

/// Measures `s`. With `reference` the fluidized zone and cavity height are evaluated; without
/// (the start snapshot itself) they are left empty. Throws std::invalid_argument on an unusable
/// snapshot.
LevelMeasures measure_level(const io::Snapshot& s, const Reference* reference, const MeasureParams& p);

/// The reference of a run from its start snapshot's measures.
Reference reference_of(const LevelMeasures& start);

/// Writes the maps of `m` as CSV (one row per cell: i, j, x, y, x_star, y_star, then the fields).
void write_fields_csv(const std::filesystem::path& path, const LevelMeasures& m);

/// Columns of the per-level summary table (measure.csv), and one row of it.
const std::vector<std::string>& summary_columns();
std::vector<double> summary_row(const LevelMeasures& m, const io::Snapshot& s, int rises, double fluctuation,
                                bool bubbling);

/// measure.csv, one row per measured level, each row visible on disk once added.
class SummaryWriter {
 public:
  explicit SummaryWriter(const std::filesystem::path& path) : csv_(path, summary_columns()) {}
  void add(const LevelMeasures& m, const io::Snapshot& s, int rises, double fluctuation, bool bubbling) {
    csv_.row(summary_row(m, s, rises, fluctuation, bubbling));
    csv_.checkpoint();
  }
  void close() { csv_.close(); }
  [[nodiscard]] io::CsvWriter& csv() { return csv_; }  ///< for checkpoints (text, restore)

 private:
  io::CsvWriter csv_;
};

/// Per-particle arrays for a particle VTK file: porosity, cell_volume [m^3], stress (the
/// symmetric σ' as 9 components, Pa) and sigma_yy [Pa].
std::vector<io::VtkArray> particle_vtk_arrays(const ParticleFields& f);

/// A particle VTK file of a snapshot with its measures (position, radius, velocity, mean
/// velocity and speed, fluid force, then particle_vtk_arrays).
void write_particles_vtk(const std::filesystem::path& path, const io::Snapshot& s, const ParticleFields& f);

}  // namespace fluidize::measure
