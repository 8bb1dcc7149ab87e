#include "io/columns.hpp"

#include <fmt/format.h>

#include <cctype>
#include <set>

namespace fluidize::io {

std::vector<std::string> ColumnTable::names() const {
  std::vector<std::string> out;
  out.reserve(columns.size());
  for (const auto& c : columns) out.emplace_back(c.name);
  return out;
}

const Column* ColumnTable::find(std::string_view name) const {
  for (const auto& c : columns)
    if (c.name == name) return &c;
  return nullptr;
}

namespace columns {

// Phrases shared by several definitions (one wording for one quantity).
namespace {
constexpr std::string_view kQStar = "dimensionless imposed flux q* = Q mu / (s D^2 sigma'0) of the level";
constexpr std::string_view kQ = "imposed flux Q through the inlet";
constexpr std::string_view kPStar = "inlet pressure p* = p_inlet / sigma'0, mean over the level's last window";
constexpr std::string_view kPInlet = "inlet excess pressure p_inlet, mean over the level's last window";
constexpr std::string_view kHeight = "layer height H: mean of the column tops max(y + r), columns of about one D";
constexpr std::string_view kPorosityVolume =
    "porosity 1 - V_spheres / V_region of the band above the inlet (schedule's measure region: "
    "measure.region_width wide, between measure.exclude_bottom and H - measure.exclude_top), exact sphere volumes";
constexpr std::string_view kPorosityLaguerre =
    "porosity of the Laguerre (power) cells of the particles in the band above the inlet: "
    "1 - sum V_sphere / sum V_cell (measure.fields)";
constexpr std::string_view kCavityRatio = "cavity height H_c / H by the sigma'_yy criterion (-1: not measured)";
constexpr std::string_view kCavityRatioMotion = "cavity height H_c / H by the grain-motion criterion (-1: not measured)";
constexpr std::string_view kRegime = "regime: 0 static/expansion, 1 cavity, 2 chimney (-1: not measured)";
constexpr std::string_view kLevel = "index of the flux level in the schedule (0 first)";
constexpr std::string_view kDirection = "+1 flux raised to this level, -1 lowered, 0 unchanged";
constexpr std::string_view kPeakHeight =
    "height of the centre of the slab (one D thick) of largest porosity in the band above the inlet (-1: off)";
constexpr std::string_view kPeakPorosity = "porosity_volume of that slab (-1: off); its rise marks bubbles";
constexpr std::string_view kXStar = "x* = (x - x0) / l, inlet centre at 0, in [-1/2, 1/2)";
constexpr std::string_view kYStar = "y* = y / H, bottom 0, top 1";
}  // namespace

const ColumnTable& levels() {
  static const ColumnTable t{
      "OUT/levels.csv", "inject",
      {{"q_star", "-", kQStar},
       {"Q_m3_per_s", "m^3/s", kQ},
       {"p_star", "-", kPStar},
       {"p_star_std", "-", "standard deviation of p* over the level's last window"},
       {"p_inlet_Pa", "Pa", kPInlet},
       {"qk_star", "-", "q*_k = q* / kappa0 with K from porosity_volume by Kozeny-Carman"},
       {"height_m", "m", kHeight},
       {"porosity_volume", "-", kPorosityVolume},
       {"steady", "-", "1 the level reached its steady criterion, 0 it was capped at schedule.max_duration"},
       {"sim_time_s", "s", "simulated time at the end of the level"},
       {"wall_time_s", "s", "wall-clock time since the run started"},
       {"level", "-", kLevel},
       {"direction", "-", kDirection},
       {"steps", "-", "DEM steps so far"},
       {"qk_pfv_star", "-", "q*_k with the PFV permeability of the initial packing (Scales::kc_factor)"},
       {"p_star_sem", "-", "standard error of p* (batch means of the last window, or whole-period batches)"},
       {"oscillation_period_s", "s", "period of the inlet pressure in the level (0: none found)"},
       {"extended", "-", "1 held beyond schedule.max_duration until p_star_sem <= schedule.sem_bound"},
       {"porosity_laguerre", "-", kPorosityLaguerre},
       {"cavity_ratio", "-", kCavityRatio},
       {"regime", "-", kRegime},
       {"bubbling", "-", "1 bubbling, 0 not (-1: not measured)"},
       {"cavity_ratio_motion", "-", kCavityRatioMotion}}};
  return t;
}

const ColumnTable& series() {
  static const ColumnTable t{
      "OUT/series.csv", "inject",
      {{"time_s", "s", "simulated time (one row every output.series_interval steps)"},
       {"level", "-", kLevel},
       {"Q_m3_per_s", "m^3/s", kQ},
       {"q_star", "-", "dimensionless imposed flux q*"},
       {"p_inlet_Pa", "Pa", "inlet excess pressure at this step"},
       {"p_star", "-", "p_inlet / sigma'0 at this step"},
       {"height_m", "m", kHeight},
       {"kinetic_energy_J", "J", "kinetic energy of the spheres (translation and rotation)"},
       {"column_peak_height_m", "m", kPeakHeight},
       {"column_peak_porosity_volume", "-", kPeakPorosity}}};
  return t;
}

const ColumnTable& measure_summary() {
  static const ColumnTable t{
      "OUT/measure/measure.csv", "measure",
      {{"level", "-", kLevel},
       {"q_star", "-", kQStar},
       {"direction", "-", kDirection},
       {"p_star", "-", kPStar},
       {"p_star_std", "-", "standard deviation of p* over the level's last window"},
       {"p_star_fluctuation", "-", "standard deviation of p* over the second half of the level's series rows"},
       {"qk_pfv_star", "-", "q*_k with the PFV permeability of the initial packing"},
       {"height_m", "m", kHeight},
       {"porosity_volume", "-", kPorosityVolume},
       {"porosity_laguerre", "-", kPorosityLaguerre},
       {"porosity_laguerre_bulk", "-",
        "porosity of the Laguerre cells of the whole width, from measure.exclude_bottom to chimney_margin D below H"},
       {"cavity_ratio", "-", kCavityRatio},
       {"regime", "-", kRegime},
       {"bubbling", "-", "1 bubbling (a chimney with rises of the porosity peak and a fluctuating p*), else 0"},
       {"bubble_rises", "-", "rises of column_peak_height_m counted in the level"},
       {"fluidized_fraction", "-", "share of the evaluated grid cells that are fluidized"},
       {"column_peak_height_m", "m", kPeakHeight},
       {"column_peak_porosity_volume", "-", kPeakPorosity},
       {"cavity_ratio_analytic", "-", "H_c / H of the closed form at qk_pfv_star (band inlets; 0 otherwise)"},
       {"cavity_ratio_analytic_k0", "-", "H_c / H of the closed form at q*_k of the initial porosity"},
       {"p_error_inlet_max", "-", "largest |p*_pfv - p*_analytic| / p*_inlet,analytic near the inlet"},
       {"p_error_far_mean", "-", "mean |p*_pfv - p*_analytic| / p*_inlet,analytic away from the inlet"},
       {"time_s", "s", "simulated time of the snapshot"},
       {"cavity_height_m", "m", "cavity height H_c by the sigma'_yy criterion"},
       {"cavity_ratio_motion", "-", kCavityRatioMotion},
       {"cavity_height_motion_m", "m", "cavity height H_c by the grain-motion criterion"},
       {"regime_motion", "-", "regime by the grain-motion criterion (0, 1, 2 as regime)"}}};
  return t;
}

const ColumnTable& measure_fields() {
  static const ColumnTable t{
      "OUT/measure/fields_NNNN.csv", "measure",
      {{"i", "-", "grid column index"},
       {"j", "-", "grid row index"},
       {"x_m", "m", "x of the cell centre"},
       {"y_m", "m", "y of the cell centre"},
       {"x_star", "-", kXStar},
       {"y_star", "-", kYStar},
       {"solid_fraction", "-", "coarse-grained solid volume fraction (Gaussian kernel of measure.kernel_width D)"},
       {"porosity_coarse", "-", "1 - solid_fraction"},
       {"porosity_laguerre", "-", "coarse-grained Laguerre-cell porosity of the particles"},
       {"sigma_xx_Pa", "Pa", "coarse-grained Love-Weber stress, xx"},
       {"sigma_yy_Pa", "Pa", "coarse-grained Love-Weber stress, yy (compression positive)"},
       {"sigma_zz_Pa", "Pa", "coarse-grained Love-Weber stress, zz"},
       {"sigma_xy_Pa", "Pa", "coarse-grained Love-Weber stress, xy"},
       {"sigma_star", "-", "sigma_yy / sigma'0"},
       {"sigma_yy_mean_Pa", "Pa", "sigma_yy from the time-averaged contact moments of the snapshot"},
       {"sigma_star_mean", "-", "sigma_yy_mean / sigma'0"},
       {"velocity_x_m_per_s", "m/s", "coarse-grained grain velocity, x (time-averaged when the snapshot has it)"},
       {"velocity_y_m_per_s", "m/s", "coarse-grained grain velocity, y"},
       {"speed_m_per_s", "m/s", "coarse-grained grain speed"},
       {"pressure_Pa", "Pa", "coarse-grained pore excess pressure"},
       {"p_star", "-", "pressure / sigma'0"},
       {"sigma_yy_slab_Pa", "Pa", "disc inlets: sigma_yy on the vertical slab through the orifice centre"},
       {"speed_slab_m_per_s", "m/s", "disc inlets: speed on that slab"},
       {"porosity_coarse_slab", "-", "disc inlets: porosity_coarse on that slab"},
       {"moving", "-", "1 the cell moves (speed above measure.motion_threshold), else 0"},
       {"moving_connected", "-", "1 moving and connected to the inlet, else 0"},
       {"sigma_ratio", "-", "sigma'_yy of the level / sigma'_yy at the start of the run"},
       {"fluidized", "-", "1 sigma_ratio below measure.threshold, else 0"},
       {"connected", "-", "1 fluidized and connected to the inlet, else 0"},
       {"chimney_path", "-", "1 on a fluidized path from the inlet to the top, else 0"},
       {"p_analytic_star", "-", "closed-form p* at qk_pfv_star (band inlets)"},
       {"p_error", "-", "(p_star - p_analytic_star) / closed-form inlet p*"},
       {"sigma_star_analytic", "-", "closed-form sigma'* = (1 - y*) - q*_k f(x*, y*) at qk_pfv_star"},
       {"sigma_star_analytic_k0", "-", "the same at q*_k of the initial porosity"}}};
  return t;
}

const ColumnTable& deposit_series() {
  static const ColumnTable t{
      "OUT/series.csv", "deposit",
      {{"phase", "-", "1 fall with the deposition friction, 2 contact friction restored"},
       {"step", "-", "DEM step"},
       {"time_s", "s", "simulated time"},
       {"kinetic_energy_J", "J", "kinetic energy of the spheres (translation and rotation)"},
       {"kinetic_energy_translation_J", "J", "translational kinetic energy"},
       {"unbalanced", "-", "unbalanced force ratio of the deposit criterion (-1 before the first contact)"},
       {"height_m", "m", kHeight},
       {"top_m", "m", "highest sphere top max(y + r)"},
       {"contacts", "-", "number of contacts"}}};
  return t;
}

const ColumnTable& analytic_field() {
  static const ColumnTable t{
      "OUT/field.csv", "analytic field",
      {{"x_star", "-", kXStar},
       {"y_star", "-", kYStar},
       {"p_star", "-", "closed-form excess pressure p / sigma'0"},
       {"sigma_star", "-", "closed-form effective vertical stress sigma'_yy / sigma'0 = (y* - 1) + p*"}}};
  return t;
}

const ColumnTable& analytic_diagram() {
  static const ColumnTable t{
      "OUT/diagram.csv", "analytic diagram",
      {{"a_star", "-", "aperture a* = a / l"},
       {"cavity_qk_star", "-", "q*_k at the cavity onset"},
       {"chimney_qk_star", "-", "q*_k at the chimney onset"},
       {"cavity_q_star", "-", "q* at the cavity onset (kappa0 q*_k)"},
       {"chimney_q_star", "-", "q* at the chimney onset"},
       {"cavity_y_star", "-", "y* where the cavity first opens"}}};
  return t;
}

const ColumnTable& analytic_cavity_band() {
  static const ColumnTable t{"OUT/cavity.csv", "analytic cavity --geometry band",
                             {{"qk_star", "-", "q*_k"},
                              {"q_star", "-", "q* = kappa0 q*_k"},
                              {"cavity_ratio", "-", "closed-form cavity height H_c / H"}}};
  return t;
}

const ColumnTable& analytic_cavity_disc() {
  static const ColumnTable t{"OUT/cavity.csv", "analytic cavity --geometry disc",
                             {{"Q_m3_per_s", "m^3/s", "imposed flux Q through the orifice"},
                              {"Q_l_per_h", "l/h", "the same in litres per hour (the experiment's unit)"},
                              {"cavity_height_m", "m", "closed-form cavity height H_c"},
                              {"cavity_ratio", "-", "H_c / H"}}};
  return t;
}

const ColumnTable& permeability_band() {
  static const ColumnTable t{
      "--band-check FILE", "permeability",
      {{"x_star", "-", "bin centre, x* = (x - x0) / l"},
       {"y_star", "-", "bin centre, y* = y / H"},
       {"p_pfv_Pa", "Pa", "pore-volume-weighted PFV pressure in the bin"},
       {"p_analytic_Pa", "Pa", "closed-form pressure there, same flux"},
       {"rel_error", "-", "(p_pfv_Pa - p_analytic_Pa) / p_analytic_Pa"},
       {"away_from_inlet", "-", "1 the bin counts in the check (away from the inlet and the top), else 0"}}};
  return t;
}

// The VTK files: the arrays of one file (point data, "line data" of the throats, "field data").
namespace {
constexpr std::string_view kRadius = "sphere radius";
constexpr std::string_view kId = "index of the sphere in the run (fixed for the run)";
constexpr std::string_view kVelocity = "sphere velocity (3 components)";
constexpr std::string_view kSpin = "sphere angular velocity (3 components)";
constexpr std::string_view kFluidForce = "force of the fluid on the sphere from the last pressure solve (3 components)";
constexpr std::string_view kPorosityCell = "porosity of the particle's Laguerre cell, 1 - V_sphere / V_cell (measure.fields)";
constexpr std::string_view kCellVolume = "volume of the particle's Laguerre cell";
constexpr std::string_view kStress = "Love-Weber stress of the particle over its cell (9 components, row-major)";
constexpr std::string_view kSigmaYY = "its yy component (compression positive)";
constexpr std::string_view kTime = "field data: simulated time of the file";
}  // namespace

const ColumnTable& particles_vtk() {
  static const ColumnTable t{"OUT/particles_NNNN.vtp", "inject",
                             {{"id", "-", kId},
                              {"radius_m", "m", kRadius},
                              {"velocity_m_per_s", "m/s", kVelocity},
                              {"fluid_force_N", "N", kFluidForce},
                              {"spin_rad_per_s", "rad/s", kSpin},
                              {"porosity_laguerre", "-", kPorosityCell},
                              {"cell_volume_m3", "m^3", kCellVolume},
                              {"stress_Pa", "Pa", kStress},
                              {"sigma_yy_Pa", "Pa", kSigmaYY},
                              {"time_s", "s", kTime}}};
  return t;
}

const ColumnTable& deposit_vtk() {
  static const ColumnTable t{"OUT/vtk/deposit_NNNNNNNNN.vtp", "deposit",
                             {{"id", "-", kId},
                              {"radius_m", "m", kRadius},
                              {"velocity_m_per_s", "m/s", kVelocity},
                              {"spin_rad_per_s", "rad/s", kSpin},
                              {"force_N", "N", "resultant force on the sphere at the last step (3 components)"},
                              {"coordination", "-", "number of contacts of the sphere"},
                              {"time_s", "s", kTime}}};
  return t;
}

const ColumnTable& measure_particles_vtk() {
  static const ColumnTable t{
      "OUT/measure/particles_NNNN.vtp", "measure",
      {{"radius_m", "m", kRadius},
       {"velocity_m_per_s", "m/s", kVelocity},
       {"mean_velocity_m_per_s", "m/s", "sphere velocity averaged over the snapshot's velocity window"},
       {"mean_speed_m_per_s", "m/s", "sphere speed averaged over that window"},
       {"fluid_force_N", "N", kFluidForce},
       {"porosity_laguerre", "-", kPorosityCell},
       {"cell_volume_m3", "m^3", kCellVolume},
       {"stress_Pa", "Pa", kStress},
       {"sigma_yy_Pa", "Pa", kSigmaYY},
       {"time_s", "s", kTime},
       {"q_star", "-", "field data: q* of the level"},
       {"level", "-", "field data: index of the level"}}};
  return t;
}

const ColumnTable& network_vtk() {
  static const ColumnTable t{
      "OUT/network_NNNN.vtp, permeability --vtk DIR/pore_network.vtp", "inject, permeability",
      {{"pressure_Pa", "Pa", "excess pressure of the pore (a point at its weighted circumcentre)"},
       {"volume_m3", "m^3", "volume of the pore (tetrahedron)"},
       {"fluid_volume_m3", "m^3", "its fluid volume (the tetrahedron minus the sphere sectors)"},
       {"kind", "-", "0 interior, 1 bottom, 2 top (p = 0)"},
       {"conductance_m3_per_Pa_s", "m^3/(Pa s)", "line data: hydraulic conductance of the throat"},
       {"flux_m3_per_s", "m^3/s", "line data: flux through the throat"},
       {"top_m", "m", "field data: the top plane of the pore network"}}};
  return t;
}

const ColumnTable& pores_vtk() {
  static const ColumnTable t{"OUT/pores_NNNN.vtu, permeability --vtk DIR/pores.vtu", "inject, permeability",
                             {{"pressure_Pa", "Pa", "cell data: excess pressure of the pore"},
                              {"volume_m3", "m^3", "cell data: volume of the tetrahedron"},
                              {"fluid_volume_m3", "m^3", "cell data: its fluid volume"},
                              {"kind", "-", "cell data: 0 interior, 1 bottom, 2 top (p = 0)"},
                              {"pore_id", "-", "cell data: index of the pore (the network file's point)"},
                              {"top_m", "m", "field data: the top plane of the pore network"}}};
  return t;
}

const std::vector<const ColumnTable*>& all() {
  static const std::vector<const ColumnTable*> v = {
      &levels(),         &series(),         &measure_summary(),      &measure_fields(),
      &deposit_series(), &analytic_field(), &analytic_diagram(),     &analytic_cavity_band(),
      &analytic_cavity_disc(), &permeability_band(),
      &particles_vtk(), &deposit_vtk(), &measure_particles_vtk(), &network_vtk(), &pores_vtk()};
  return v;
}

}  // namespace columns

std::string unit_suffix(std::string_view unit) {
  if (unit == "-" || unit.empty()) return "";
  std::string s = "_";
  for (std::size_t i = 0; i < unit.size(); ++i) {
    const char c = unit[i];
    if (c == '/')
      s += "_per_";
    else if (c == ' ')
      s += '_';
    else if (c != '^' && c != '(' && c != ')')
      s += c;
  }
  return s;
}

std::vector<std::string> check_column_names(const std::vector<const ColumnTable*>& tables) {
  std::vector<std::string> bad;
  for (const ColumnTable* t : tables) {
    std::set<std::string_view> seen;
    for (const Column& c : t->columns) {
      const std::string where = fmt::format("{} ({}): {}", t->file, t->verb, c.name);
      if (!seen.insert(c.name).second) bad.push_back(where + ": appears twice");
      const std::string suf = unit_suffix(c.unit);
      std::string_view stem = c.name;
      if (!suf.empty() && stem.ends_with(suf)) stem.remove_suffix(suf.size());
      if (stem.starts_with("Q_") || stem == "Q") stem.remove_prefix(1);  // the paper's symbol of the flux
      for (char ch : stem)
        if (!(std::islower(static_cast<unsigned char>(ch)) || std::isdigit(static_cast<unsigned char>(ch)) || ch == '_')) {
          bad.push_back(where + ": not snake_case (only the flux symbol Q and the unit may be upper case)");
          break;
        }
      if (!suf.empty() && !c.name.ends_with(suf)) bad.push_back(where + fmt::format(": unit {} but no suffix {}", c.unit, suf));
      if (suf.empty() && (c.name.ends_with("_m") || c.name.ends_with("_s") || c.name.ends_with("_Pa") || c.name.ends_with("_J")))
        bad.push_back(where + ": a unit suffix on a dimensionless column");
      if (c.name.find("porosity") != std::string_view::npos && c.name == "porosity")
        bad.push_back(where + ": a porosity must name its definition");
      if (c.definition.empty()) bad.push_back(where + ": no definition");
    }
  }
  return bad;
}

std::string columns_markdown() {
  std::string out;
  for (const ColumnTable* t : columns::all()) {
    out += fmt::format("### `{}` ({})\n\n| column | unit | definition |\n|---|---|---|\n", t->file, t->verb);
    for (const Column& c : t->columns) out += fmt::format("| `{}` | {} | {} |\n", c.name, c.unit, c.definition);
    out += "\n";
  }
  return out;
}

}  // namespace fluidize::io
