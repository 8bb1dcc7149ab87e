#include "coupling/records.hpp"

#include "io/columns.hpp"

namespace fluidize::coupling {

const std::vector<std::string>& level_columns() {
  static const std::vector<std::string> c = io::columns::levels().names();
  return c;
}

const std::vector<std::string>& series_columns() {
  static const std::vector<std::string> c = io::columns::series().names();
  return c;
}

LevelsWriter::LevelsWriter(const std::filesystem::path& path) : csv_(path, level_columns()) {}

std::vector<double> level_values(const LevelRecord& r) {
  return {r.q_star, r.Q, r.p_star, r.p_star_std, r.p_inlet_pa, r.qk_star, r.height, r.porosity,
            r.steady ? 1.0 : 0.0, r.sim_time_s, r.wall_time_s, static_cast<double>(r.level),
            static_cast<double>(r.direction), static_cast<double>(r.steps), r.qk_pfv_star,
            r.p_star_sem, r.oscillation_period_s, r.extended ? 1.0 : 0.0,
            r.porosity_laguerre, r.cavity_height, static_cast<double>(r.regime), static_cast<double>(r.bubbling),
            r.cavity_height_motion};
}

std::vector<double> series_values(const SeriesRecord& r) {
  return {r.time_s, static_cast<double>(r.level), r.Q, r.q_star, r.p_inlet_pa, r.p_star, r.height,
          r.kinetic_energy_j, r.column_peak_height, r.column_peak_porosity};
}

void LevelsWriter::add(const LevelRecord& r) {
  csv_.row(level_values(r));
  csv_.checkpoint();
}

SeriesWriter::SeriesWriter(const std::filesystem::path& path) : csv_(path, series_columns()) {}

void SeriesWriter::add(const SeriesRecord& r) { csv_.row(series_values(r)); }

int level_direction(double previous, double value) {
  if (value > previous) return 1;
  if (value < previous) return -1;
  return 0;
}

}  // namespace fluidize::coupling
