#include "measure/level.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <optional>
#include <stdexcept>

#include "analytic/band.hpp"
#include "analytic/regime.hpp"
#include "core/constants.hpp"
#include "core/error.hpp"
#include "io/columns.hpp"
#include "io/csv.hpp"
#include "measure/bed.hpp"
#include "pfv/tessellation.hpp"
#include "pfv/types.hpp"

namespace fluidize::measure {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Runs a() and b() at once on two threads when `parallel`, else one after the other; an
/// exception of either is thrown here once both have ended.
template <typename A, typename B>
void both(bool parallel, A& a, B& b) {
  std::exception_ptr ea, eb;
  auto run = [](auto& f, std::exception_ptr& e) {
    try {
      f();
    } catch (...) {
      e = std::current_exception();
    }
  };
  if (!parallel) {
    run(a, ea);
    if (!ea) run(b, eb);
  } else {
#pragma omp parallel sections num_threads(2)
    {
#pragma omp section
      run(a, ea);
#pragma omp section
      run(b, eb);
    }
  }
  if (ea) std::rethrow_exception(ea);
  if (eb) std::rethrow_exception(eb);
}

double wrap_unit(double v) { return v - std::round(v); }

/// Inlet region of the pressure comparison: within a/2 + kInletReach D of the inlet centre line
/// on the bottom (periodic in x); the rest of the layer is the far field.
constexpr double kInletReach = 3.0;

/// The grain-motion cavity must reach a cell of the aperture with its centre below 1.5 D: the
/// second grain layer, above the grains that rest on the solid DEM bottom over the orifice
/// (measure/reading.hpp MotionParams).
constexpr double kMotionSeedHeight = 1.5;

}  // namespace

const ParamTable<MeasureParams>& measure_table() {
  static const auto t =
      ParamTable<MeasureParams>("measure", "Level-end measures (src/measure/level.hpp, docs/measure.md).")
          .real("kernel_width", &MeasureParams::kernel_width, "D", open_closed(0, 100),
                "standard deviation w of the Gaussian coarse-graining kernel")
          .real("grid_spacing", &MeasureParams::grid_spacing, "D", open_closed(0, 100), "cell size of the (x, y) maps")
          .real("fluidized_threshold", &MeasureParams::threshold, "-", open(0, 1),
                "fluidized where sigma'_yy / sigma'_yy,0 < threshold (paper: 0.1)")
          .real("chimney_margin", &MeasureParams::chimney_margin, "D", closed(0, 100),
                "rows within this of the bed top are not evaluated by the ratio criterion")
          .real("bubble_rise", &MeasureParams::bubble_rise, "-", open_closed(0, 1),
                "bubbling: the column porosity peak climbs at least this fraction of H")
          .real("bubble_slack", &MeasureParams::bubble_slack, "D", closed(0, 100),
                "bubbling: largest fall of the peak height tolerated during a rise")
          .real("bubble_p_std", &MeasureParams::bubble_p_std, "-", closed(0, 10),
                "bubbling: least standard deviation of p* over the second half of the level's series rows")
          .real("motion_threshold", &MeasureParams::motion_threshold, "m/s", open_closed(0, 100),
                "grain-motion criterion of the cavity: moving where the time-averaged grain speed exceeds this");
  return t;
}

void validate(const MeasureParams& p, const std::string& where) {
  if (const auto v = measure_table().check(p)) throw bad_input(where, v->key, v->value, v->rule);
  if (!(p.ghost_band >= 1.0 && p.ghost_band <= pfv::kGhostBandMax))
    throw bad_input(where, "ghost_band", format_number(p.ghost_band),
                    fmt::format("must be in [1, {}]", format_number(pfv::kGhostBandMax)));
}

const char* zone_field_name(const std::string& shape) { return shape == "disc" ? "sigma_yy_slab" : "sigma_yy_mean"; }
const char* motion_field_name(const std::string& shape) { return shape == "disc" ? "speed_slab" : "speed"; }

const GridField* LevelMeasures::field(const std::string& name) const {
  for (const auto& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

LevelMeasures measure_level(const io::Snapshot& s, const Reference* reference, const MeasureParams& p) {
  const std::size_t n = s.spheres();
  if (n < 4 || s.radius.size() != n) throw std::invalid_argument("measure_level: fewer than 4 spheres");
  LevelMeasures m;
  m.level = s.level;
  m.q_star = s.q_star;
  m.p_star = s.p_star;
  m.height = s.height > 0 ? s.height : s.top;
  m.x0 = s.x0;
  const double l = s.period_x, depth = s.period_z;
  const double D = s.diameter > 0 ? s.diameter : mean_diameter(s.radius);
  const double H = m.height;

  // --- particles and maps ---------------------------------------------------------------------
  // The power cells (CGAL, one thread) and the maps that do not need them run at once when
  // threads >= 2: task 1 builds the cells; task 2 the grid, the weights of the three point sets
  // (particles, half-branches, pores) and the maps of volume, stress, velocity and pressure.
  // Then the maps that weight by the cells (Laguerre porosity, the instantaneous mean stress)
  // on `threads`. Every value is computed by the same operations in the same order whatever
  // the split (CoarseGrainer's maps are the same for any thread count), so the maps do not
  // depend on it.
  const auto t0 = Clock::now();
  const ContactArrays contacts{s.contact_i, s.contact_j, s.contact_force, s.contact_point};
  const double top = pfv::power_cells_top(s.position, s.radius, pfv::FlowBox{l, depth, s.top, s.periodic_x, s.periodic_z});
  m.grid = make_grid(l, depth, top, p.grid_spacing * D, s.periodic_x);
  const GridSpec& g = m.grid;
  const std::size_t nc = g.cells();
  const double w = p.kernel_width * D;
  const bool overlap = p.threads >= 2;
  const int map_threads = overlap ? 1 : p.threads;  // task 2's maps, beside task 1
  std::optional<CoarseGrainer> cg;
  std::vector<double> vol(n), mass(n), vel_in(n * 3), solid_cg, dens(nc * 4, 0.0), vel;
  const bool averaged = s.velocity_window_s > 0 && s.mean_velocity.size() == n && s.mean_speed.size() == n;
  const bool disc = s.shape == "disc";

  // pore pressure, and the closed form at the pore centres (same weights: the comparison is not
  // biased by the smoothing of the steep field near the inlet)
  m.band = s.shape == "band" && s.width > 0;
  const double astar = std::clamp(s.width / l, 1e-6, 1.0);
  const double aspect = std::clamp(H / l, 0.02, 50.0);
  const std::size_t np = s.pores();
  analytic::Band unit{};
  if (m.band) {
    unit = analytic::make_band(astar, aspect, 1.0, "snapshot");
    m.analytic_qk = std::max(0.0, s.qk_pfv_star);
    m.p_inlet_analytic = m.analytic_qk * analytic::band_inlet_pressure(unit);
  }
  std::vector<double> pore_fields;
  auto cells_task = [&] {
    const auto tc = Clock::now();
    m.particles = particle_fields(s.position, s.radius, contacts, l, depth, s.top, p.ghost_band, s.periodic_x, s.periodic_z);
    m.cells_s = seconds_since(tc);
  };
  auto maps_task = [&] {
    cg.emplace(g, w, s.position, map_threads);
    for (std::size_t i = 0; i < n; ++i) {
      const double r = s.radius[i];
      vol[i] = 4.0 / 3.0 * kPi * r * r * r;
      mass[i] = vol[i];  // one density: mass weights are volume weights
      const Vec3 v = averaged ? s.mean_velocity[i] : s.velocity[i];
      vel_in[i * 3 + 0] = v.x;
      vel_in[i * 3 + 1] = v.y;
      vel_in[i * 3 + 2] = averaged ? s.mean_speed[i] : norm(s.velocity[i]);
    }
    solid_cg = cg->density(vol, 1);
    // stress: the contact moments along their half-branches (particles.hpp)
    const BranchMoments bm = branch_moments(s.position, contacts, s.periodic_x ? l : 0.0, s.periodic_z ? depth : 0.0);
    std::vector<double> mom(bm.point.size() * 4);
    for (std::size_t k = 0; k < bm.point.size(); ++k) {
      const Sym3& M = bm.moment[k];
      mom[k * 4 + 0] = M.xx;
      mom[k * 4 + 1] = M.yy;
      mom[k * 4 + 2] = M.zz;
      mom[k * 4 + 3] = M.xy;
    }
    if (!bm.point.empty()) dens = CoarseGrainer(g, w, bm.point, map_threads).density(mom, 4);
    vel = cg->ratio(mass, vel_in, 3, 0.0);
    // the closed form at the pores: bilinear interpolation in a tensor table (kTableX x kTableY
    // nodes over x* in [-1/2, 1/2), y* in [0, 1], separable evaluation): within 1e-3 of the inlet
    // pressure everywhere (measured against point evaluations), 20 ms instead of 0.1 s
    std::vector<double> pw(s.pore_volume), pv(np * 2, 0.0), table;
    constexpr int kTableX = 256, kTableY = 128;
    if (m.band && m.analytic_qk > 0) {
      std::vector<double> tx(kTableX), ty(kTableY + 1);
      for (int i = 0; i < kTableX; ++i) tx[static_cast<std::size_t>(i)] = -0.5 + static_cast<double>(i) / kTableX;
      for (int j = 0; j <= kTableY; ++j) ty[static_cast<std::size_t>(j)] = static_cast<double>(j) / kTableY;
      table = analytic::band_pressure_grid(unit, tx, ty);
    }
    auto analytic_at = [&](double xs, double ys) {
      const double fx = (xs + 0.5) * kTableX, fy = ys * kTableY;
      const int i = std::clamp(static_cast<int>(std::floor(fx)), 0, kTableX - 1);
      const int j = std::clamp(static_cast<int>(std::floor(fy)), 0, kTableY - 1);
      const double u = fx - i, v = fy - j;
      const auto at = [&](int a, int b) { return table[static_cast<std::size_t>(b) * kTableX + static_cast<std::size_t>(a % kTableX)]; };
      return (1 - u) * (1 - v) * at(i, j) + u * (1 - v) * at(i + 1, j) + (1 - u) * v * at(i, j + 1) + u * v * at(i + 1, j + 1);
    };
    for (std::size_t k = 0; k < np; ++k) {
      pv[2 * k] = s.sigma0 > 0 ? s.pore_pressure[k] / s.sigma0 : 0.0;
      if (!table.empty()) {
        const double xs = wrap_unit((s.pore_center[k].x - s.x0) / l);
        const double ys = std::clamp(s.pore_center[k].y / H, 0.0, 1.0);
        pv[2 * k + 1] = m.analytic_qk * analytic_at(xs, ys);
      }
    }
    if (np > 0) {
      pore_fields = CoarseGrainer(g, w, s.pore_center, map_threads).ratio(pw, pv, 2, 0.0);
    } else {
      pore_fields.assign(2 * nc, 0.0);
    }
  };
  both(overlap, cells_task, maps_task);
  const auto& pf = m.particles;  // its top plane is `top` (power_cells uses power_cells_top)
  if (overlap) cg->set_threads(p.threads);
  const std::vector<double> lag = cg->ratio(pf.cell_volume, pf.porosity, 1, 1.0);
  auto slice = [&](const std::vector<double>& a, std::size_t f) {
    return std::vector<double>(a.begin() + static_cast<std::ptrdiff_t>(f * nc),
                               a.begin() + static_cast<std::ptrdiff_t>((f + 1) * nc));
  };
  std::vector<double> solid = solid_cg;
  std::vector<double> porosity(nc);
  for (std::size_t c = 0; c < nc; ++c) porosity[c] = 1.0 - solid[c];
  std::vector<double> syy = slice(dens, 1), sstar(nc);
  // the time-averaged sigma'_yy of the fluidized zone: the particles' mean stress moments
  // (snapshot mean_moment_*; the instantaneous ones when absent) at their centres. The same
  // estimate for the start of the run and for the level, so that their ratio is unbiased near
  // the walls; smoother in time than one instant of the contact network.
  std::vector<double> myy(n);
  const bool mean_m = s.mean_moment_diag.size() == n;
  for (std::size_t i = 0; i < n; ++i) myy[i] = mean_m ? s.mean_moment_diag[i].y : pf.moment[i].yy;
  const std::vector<double> syy_mean = cg->density(myy, 1);
  std::vector<double> sstar_mean(nc);
  for (std::size_t c = 0; c < nc; ++c) sstar_mean[c] = s.sigma0 > 0 ? syy_mean[c] / s.sigma0 : 0.0;
  for (std::size_t c = 0; c < nc; ++c) sstar[c] = s.sigma0 > 0 ? syy[c] / s.sigma0 : 0.0;
  // disc orifice: the same estimates on the vertical slab through the orifice centre z = z0
  std::vector<double> syy_slab, speed_slab, porosity_slab;
  if (disc) {
    const std::vector<double> zw = slab_weights(s.position, s.z0, w, depth, s.periodic_z);
    std::vector<double> a(n), b(n), sp(n);
    for (std::size_t i = 0; i < n; ++i) {
      a[i] = myy[i] * zw[i];
      b[i] = vol[i] * zw[i];
      sp[i] = vel_in[i * 3 + 2];
    }
    syy_slab = cg->density(a, 1);
    porosity_slab = cg->density(b, 1);
    for (double& x : porosity_slab) x = 1.0 - x;
    speed_slab = cg->ratio(b, sp, 1, 0.0);  // mass (volume) weights times the slab factor
  }
  std::vector<double> pstar = slice(pore_fields, 0), pan = slice(pore_fields, 1);
  std::vector<double> pressure(nc);
  for (std::size_t c = 0; c < nc; ++c) pressure[c] = pstar[c] * s.sigma0;

  m.fields = {
      {"solid_fraction", "-", solid},
      {"porosity_coarse", "-", porosity},
      {"porosity_laguerre", "-", lag},
      {"sigma_xx", "Pa", slice(dens, 0)},
      {"sigma_yy", "Pa", syy},
      {"sigma_zz", "Pa", slice(dens, 2)},
      {"sigma_xy", "Pa", slice(dens, 3)},
      {"sigma_star", "-", sstar},
      {"sigma_yy_mean", "Pa", syy_mean},
      {"sigma_star_mean", "-", sstar_mean},
      {"velocity_x", "m/s", slice(vel, 0)},
      {"velocity_y", "m/s", slice(vel, 1)},
      {"speed", "m/s", slice(vel, 2)},
      {"pressure", "Pa", pressure},
      {"p_star", "-", pstar},
  };
  if (disc) {
    m.fields.push_back({"sigma_yy_slab", "Pa", syy_slab});
    m.fields.push_back({"speed_slab", "m/s", speed_slab});
    m.fields.push_back({"porosity_coarse_slab", "-", porosity_slab});
  }
  m.zone_field = zone_field_name(s.shape);
  m.motion_field = motion_field_name(s.shape);
  // a copy: m.fields grows below, and a reference into it would dangle (ASan: heap-use-after-free
  // in the fluidized-zone step once the vector reallocated)
  const std::vector<double> zone_map = m.field(m.zone_field)->values;

  // --- grain-motion criterion ------------------------------------------------------------------
  {
    MotionParams mp;
    mp.threshold = p.motion_threshold;
    mp.x0 = s.x0;
    mp.width = s.width;
    mp.height = H;
    mp.seed_height = kMotionSeedHeight * D;
    m.motion = moving_zone(g, m.field(m.motion_field)->values, mp);
    std::vector<double> mov(nc), mcon(nc);
    for (std::size_t c = 0; c < nc; ++c) {
      mov[c] = m.motion.moving[c];
      mcon[c] = m.motion.connected[c];
    }
    m.fields.push_back({"moving", "-", mov});
    m.fields.push_back({"moving_connected", "-", mcon});
  }

  // --- fluidized zone against the start of the run ---------------------------------------------
  if (reference) {
    ZoneParams zp;
    zp.threshold = p.threshold;
    zp.margin = p.chimney_margin * D;
    zp.x0 = s.x0;
    zp.width = s.width;
    zp.height = H;
    zp.sigma0 = s.sigma0;
    if (reference->field != m.zone_field)
      throw std::invalid_argument("measure_level: the reference map " + reference->field + " is not this level's " + m.zone_field);
    m.zone = fluidized_zone(g, zone_map, reference->grid, reference->sigma_yy, zp);
    m.has_reference = true;
    std::vector<double> flu(nc), con(nc), chi(nc);
    for (std::size_t c = 0; c < nc; ++c) {
      flu[c] = m.zone.fluidized[c];
      con[c] = m.zone.connected[c];
      chi[c] = m.zone.chimney[c];
    }
    m.fields.push_back({"sigma_ratio", "-", m.zone.ratio});
    m.fields.push_back({"fluidized", "-", flu});
    m.fields.push_back({"connected", "-", con});
    m.fields.push_back({"chimney_path", "-", chi});
  }

  // --- closed form (band) --------------------------------------------------------------------
  if (m.band) {
    std::vector<double> err(nc, 0.0), san(nc, 0.0), san0(nc, 0.0);
    const double qk0 = s.kappa0_pfv > 0 ? s.q_star / s.kappa0_pfv : 0.0;  // q*_k with the initial K
    std::vector<double> xs(static_cast<std::size_t>(g.nx)), ys;
    for (int i = 0; i < g.nx; ++i) xs[static_cast<std::size_t>(i)] = wrap_unit((g.x_centre(i) - s.x0) / l);
    int rows = 0;
    for (int j = 0; j < g.ny && g.y_centre(j) <= H; ++j) {
      ys.push_back(g.y_centre(j) / H);
      rows = j + 1;
    }
    const std::vector<double> f = rows > 0 ? analytic::band_pressure_grid(unit, xs, ys) : std::vector<double>{};
    double far_sum = 0.0, inlet_max = 0.0;
    std::size_t far_n = 0;
    const double reach = 0.5 * s.width + kInletReach * D;
    for (int j = 0; j < rows; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t c = g.index(i, j);
        const double ystar = ys[static_cast<std::size_t>(j)];
        const double fu = f[static_cast<std::size_t>(j) * xs.size() + static_cast<std::size_t>(i)];
        san[c] = (1.0 - ystar) - m.analytic_qk * fu;
        san0[c] = (1.0 - ystar) - qk0 * fu;
        if (!(m.p_inlet_analytic > 0)) continue;
        err[c] = (pstar[c] - pan[c]) / m.p_inlet_analytic;
        const double dx = xs[static_cast<std::size_t>(i)] * l, dy = g.y_centre(j);
        if (std::hypot(dx, dy) <= reach) {
          inlet_max = std::max(inlet_max, std::abs(err[c]));
        } else {
          far_sum += std::abs(err[c]);
          ++far_n;
        }
      }
    m.p_error_inlet_max = inlet_max;
    m.p_error_far_mean = far_n ? far_sum / static_cast<double>(far_n) : 0.0;
    m.fields.push_back({"p_analytic_star", "-", pan});
    m.fields.push_back({"p_error", "-", err});
    m.fields.push_back({"sigma_star_analytic", "-", san});
    m.fields.push_back({"sigma_star_analytic_k0", "-", san0});
    m.cavity_analytic = analytic::band_cavity_height(analytic::make_band(astar, aspect, m.analytic_qk, "snapshot"));
    m.cavity_analytic_k0 = analytic::band_cavity_height(analytic::make_band(astar, aspect, qk0, "snapshot"));
  }
  m.grid_s = std::max(0.0, seconds_since(t0) - m.cells_s);  // the rest of the wall time

  // --- scalars ------------------------------------------------------------------------------------
  const double rw = s.region_width > 0 ? std::min(s.region_width, l) : std::min(std::max(s.width, D), l);
  const double y_lo = s.exclude_bottom, y_hi = std::max(y_lo + D, H - s.exclude_top);
  const double image_x = s.periodic_x ? l : 0.0;
  m.porosity_laguerre = cell_porosity_in_band(s.position, s.radius, pf.cell_volume, image_x, s.x0, rw, y_lo, y_hi);
  if (!std::isfinite(m.porosity_laguerre)) m.porosity_laguerre = 0.0;
  m.porosity_bulk = cell_porosity_in_band(s.position, s.radius, pf.cell_volume, image_x, 0.5 * l, l, y_lo,
                                          std::max(y_lo + D, H - p.chimney_margin * D));
  if (!std::isfinite(m.porosity_bulk)) m.porosity_bulk = 0.0;
  m.column = column_porosity_peak(s.position, s.radius, l, depth, s.x0, rw, y_lo, y_hi, D, s.periodic_x);
  return m;
}

Reference reference_of(const LevelMeasures& start) {
  Reference r;
  r.grid = start.grid;
  const GridField* f = start.field(start.zone_field);
  if (!f) throw std::logic_error("reference_of: no " + start.zone_field + " map");
  r.sigma_yy = f->values;
  r.field = start.zone_field;
  return r;
}

void write_fields_csv(const std::filesystem::path& path, const LevelMeasures& m) {
  // the grid columns, then each map under its name and unit (io/columns.hpp: measure_fields)
  const io::ColumnTable& dict = io::columns::measure_fields();
  std::vector<std::string> head(6);
  std::transform(dict.columns.begin(), dict.columns.begin() + 6, head.begin(),
                 [](const io::Column& c) { return std::string(c.name); });
  for (const auto& f : m.fields) {
    head.push_back(f.name + io::unit_suffix(f.unit));
    if (!dict.find(head.back()))
      throw std::logic_error("write_fields_csv: map " + head.back() + " is not in io::columns::measure_fields()");
  }
  io::CsvWriter csv(path, head);
  const GridSpec& g = m.grid;
  std::vector<double> row(head.size());
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t c = g.index(i, j);
      row[0] = i;
      row[1] = j;
      row[2] = g.x_centre(i);
      row[3] = g.y_centre(j);
      row[4] = wrap_unit((g.x_centre(i) - m.x0) / g.period_x);
      row[5] = m.height > 0 ? g.y_centre(j) / m.height : 0.0;
      for (std::size_t f = 0; f < m.fields.size(); ++f) row[6 + f] = m.fields[f].values[c];
      csv.row(row);
    }
  csv.close();
}

const std::vector<std::string>& summary_columns() {
  static const std::vector<std::string> c = io::columns::measure_summary().names();
  return c;
}

std::vector<double> summary_row(const LevelMeasures& m, const io::Snapshot& s, int rises, double fluctuation,
                                bool bubbling) {
  return {static_cast<double>(s.level), s.q_star, static_cast<double>(s.direction), s.p_star, s.p_star_std, fluctuation,
          s.qk_pfv_star, m.height, s.porosity, m.porosity_laguerre, m.porosity_bulk, m.zone.cavity_ratio,
          static_cast<double>(static_cast<int>(m.zone.regime)), bubbling ? 1.0 : 0.0, static_cast<double>(rises),
          m.zone.fluidized_fraction, m.column.height, m.column.porosity, m.cavity_analytic, m.cavity_analytic_k0,
          m.p_error_inlet_max, m.p_error_far_mean, s.time_s,
          m.zone.cavity_height, m.motion.cavity_ratio, m.motion.cavity_height,
          static_cast<double>(static_cast<int>(m.motion.regime))};
}

}  // namespace fluidize::measure

namespace fluidize::measure {

std::vector<io::VtkArray> particle_vtk_arrays(const ParticleFields& f) {
  io::VtkArray por{"porosity_laguerre", 1, f.porosity}, vol{"cell_volume_m3", 1, f.cell_volume};
  io::VtkArray st{"stress_Pa", 9, {}}, syy{"sigma_yy_Pa", 1, {}};
  st.values.reserve(9 * f.stress.size());
  for (const Sym3& t : f.stress) {
    st.values.insert(st.values.end(), {t.xx, t.xy, t.xz, t.xy, t.yy, t.yz, t.xz, t.yz, t.zz});
    syy.values.push_back(t.yy);
  }
  return {por, vol, st, syy};
}

void write_particles_vtk(const std::filesystem::path& path, const io::Snapshot& s, const ParticleFields& f) {
  io::VtkPolyData d;
  d.points = s.position;
  auto vec = [](const char* name, const std::vector<Vec3>& v) {
    io::VtkArray a{name, 3, {}};
    a.values.reserve(3 * v.size());
    for (const auto& x : v) a.values.insert(a.values.end(), {x.x, x.y, x.z});
    return a;
  };
  d.point_data = {io::VtkArray{"radius_m", 1, s.radius}, vec("velocity_m_per_s", s.velocity),
                  vec("mean_velocity_m_per_s", s.mean_velocity), io::VtkArray{"mean_speed_m_per_s", 1, s.mean_speed},
                  vec("fluid_force_N", s.fluid_force)};
  for (auto& a : particle_vtk_arrays(f)) d.point_data.push_back(std::move(a));
  d.field_data = {{"time_s", s.time_s}, {"q_star", s.q_star}, {"level", static_cast<double>(s.level)}};
  io::write_vtp(path, d);
}

}  // namespace fluidize::measure
