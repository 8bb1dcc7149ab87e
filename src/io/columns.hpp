// The one dictionary of the columns that fluidize writes in its CSV tables, and of the arrays of
// its VTK files: every CSV writer takes its header from here (the VTK writers name their arrays as
// listed here; tests/outputs/check_demo_vtk.py compares the files with this list), docs/outputs.md is this dictionary as printed by `fluidize columns --markdown`
// (the test cli.columns_doc compares them), and `fluidize columns` shows it to a user.
//
// Naming convention (checked by check_column_names()):
//  - snake_case; a dimensional quantity ends in its SI unit: `_m`, `_s`, `_Pa`, `_J`, `_N`,
//    `_m3_per_s`, `_m_per_s` ("/" is "_per_", powers are digits: m^3 -> m3);
//  - a dimensionless quantity scaled as in the paper ends in `_star` (p_star, q_star, qk_star,
//    x_star) and carries no unit; counts, indices and 0/1 flags carry none either;
//  - every porosity says its definition: porosity_volume (sphere volume inside a box region),
//    porosity_laguerre (Laguerre/power cells), porosity_coarse (coarse-grained solid fraction);
//  - a cavity height as a fraction of the layer height is cavity_ratio (H_c / H), in metres
//    cavity_height_m.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace fluidize::io {

struct Column {
  std::string_view name;        ///< the header cell
  std::string_view unit;        ///< SI unit, "-" when dimensionless (a star quantity, count or flag)
  std::string_view definition;  ///< what the column holds
};

struct ColumnTable {
  std::string_view file;  ///< the file, e.g. "OUT/levels.csv"
  std::string_view verb;  ///< the verb that writes it
  std::vector<Column> columns;
  /// The header row, in order.
  [[nodiscard]] std::vector<std::string> names() const;
  /// The column of that name or nullptr.
  [[nodiscard]] const Column* find(std::string_view name) const;
};

namespace columns {
const ColumnTable& levels();            ///< inject: levels.csv
const ColumnTable& series();            ///< inject: series.csv
const ColumnTable& measure_summary();   ///< measure: measure.csv
const ColumnTable& measure_fields();    ///< measure: fields_NNNN.csv (grid maps; the maps present depend on the run)
const ColumnTable& deposit_series();    ///< deposit: series.csv
const ColumnTable& analytic_field();    ///< analytic field: field.csv
const ColumnTable& analytic_diagram();  ///< analytic diagram: diagram.csv
const ColumnTable& analytic_cavity_band();  ///< analytic cavity --geometry band: cavity.csv
const ColumnTable& analytic_cavity_disc();  ///< analytic cavity --geometry disc: cavity.csv
const ColumnTable& permeability_band();     ///< permeability --band-check: the band comparison CSV
// The arrays of the VTK files (point data unless the definition says line, cell or field data).
const ColumnTable& particles_vtk();          ///< inject: particles_NNNN.vtp
const ColumnTable& deposit_vtk();            ///< deposit: vtk/deposit_NNNNNNNNN.vtp
const ColumnTable& measure_particles_vtk();  ///< measure: particles_NNNN.vtp
const ColumnTable& network_vtk();            ///< inject network_NNNN.vtp, permeability pore_network.vtp
const ColumnTable& pores_vtk();              ///< inject pores_NNNN.vtu, permeability pores.vtu
/// Every table above, in the order of the documentation.
const std::vector<const ColumnTable*>& all();
}  // namespace columns

/// The name suffix of a unit: "" for "-", else "_" + the unit with "/" as "_per_", "^" dropped,
/// "(", ")" dropped and spaces as "_" ("m^3/s" -> "_m3_per_s", "Pa" -> "_Pa").
std::string unit_suffix(std::string_view unit);

/// The convention above, over every table: a list of the violations (empty when none).
std::vector<std::string> check_column_names(const std::vector<const ColumnTable*>& tables = columns::all());

/// The dictionary as a Markdown table per file (what docs/outputs.md holds between its markers).
std::string columns_markdown();

}  // namespace fluidize::io
