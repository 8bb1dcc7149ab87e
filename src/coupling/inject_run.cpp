#include "coupling/inject_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>

#include "analytic/band.hpp"
#include "core/constants.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "coupling/adapters.hpp"
#include "dem/deposit.hpp"
#include "io/scenario.hpp"
#include "io/atomic_file.hpp"
#include "io/packing_file.hpp"
#include "io/vtk.hpp"
#include "measure/bed.hpp"

namespace fluidize::coupling {

namespace {

/// Writes the tables and VTK files as the loop produces them, and drives the progress line.
class FileObserver final : public LoopObserver {
 public:
  FileObserver(const std::filesystem::path& out, long vtk_levels, bool vtk_network, bool quiet,
               int nlevels)
      : out_(out),
        levels_(out / "levels.csv"),
        series_(out / "series.csv"),
        particles_pvd_(out / "particles.pvd"),
        network_pvd_(out / "network.pvd"),
        vtk_levels_(vtk_levels),
        vtk_network_(vtk_network),
        progress_("inject", "levels", quiet),
        nlevels_(nlevels) {}

  void on_series(const SeriesRecord& r) override { series_.add(r); }

  void on_level(const LevelRecord& r, const GranularModel& g, const FlowModel& f,
                std::span<const Vec3> fluid_force) override {
    levels_.add(r);
    series_.checkpoint();
    if (vtk_levels_ > 0 && (r.level % vtk_levels_ == 0 || r.level + 1 == nlevels_)) {
      const std::string pname = fmt::format("particles_{:04}.vtp", r.level);
      write_particles(out_ / pname, g, fluid_force, r.sim_time_s);
      particles_pvd_.add(r.sim_time_s, pname);
      if (vtk_network_) {
        const std::string nname = fmt::format("network_{:04}.vtp", r.level);
        f.write_network_vtk(out_ / nname);
        network_pvd_.add(r.sim_time_s, nname);
      }
    }
  }

  void on_progress(const ProgressInfo& p) override {
    progress_.update(p.fraction, p.levels,
                     fmt::format("level {}/{}  q*={:.3e}  p*={:.3f}  {:.0f} steps/s  t={:.3f} s",
                                 p.level + 1, p.levels, p.q_star, p.p_star, p.steps_per_s, p.sim_time_s));
  }

  void finish(const std::string& text) {
    levels_.close();
    series_.close();
    progress_.finish(text);
  }

 private:
  static void write_particles(const std::filesystem::path& file, const GranularModel& g,
                              std::span<const Vec3> fluid_force, double time) {
    io::VtkPolyData d;
    const auto pos = g.positions();
    d.points.assign(pos.begin(), pos.end());
    const auto rad = g.radii();
    io::VtkArray r{"radius", 1, {rad.begin(), rad.end()}};
    io::VtkArray v{"velocity", 3, {}}, ff{"fluid_force", 3, {}};
    for (const auto& x : g.velocities()) v.values.insert(v.values.end(), {x.x, x.y, x.z});
    for (std::size_t i = 0; i < pos.size(); ++i) {
      const Vec3 x = i < fluid_force.size() ? fluid_force[i] : Vec3{};
      ff.values.insert(ff.values.end(), {x.x, x.y, x.z});
    }
    d.point_data = {r, v, ff};
    d.field_data.emplace_back("time", time);
    io::write_vtp(file, d);
  }

  std::filesystem::path out_;
  LevelsWriter levels_;
  SeriesWriter series_;
  io::PvdWriter particles_pvd_, network_pvd_;
  long vtk_levels_;
  bool vtk_network_;
  Progress progress_;
  int nlevels_;
};

}  // namespace

InjectResult run_inject(const InjectConfig& c, const InjectOptions& opt) {
  // --- inputs, checked before any output ------------------------------------------------------
  // The box: periodic, or walled on the axes of box.periodic_x / box.periodic_z = false, which
  // must be the box the layer was made in (the packing header's walls=; a deposit scenario's
  // box): a periodic layer has spheres across x = 0 that walls would cut, a walled one a loose
  // seam across a period. The DEM walls and the pore model's no-flux walls are the same planes
  // x = 0, l and z = 0, s.
  const bool periodic_x = c.periodic_x, periodic_z = c.periodic_z;
  const std::string scenario = c.scenario_file.empty() ? "scenario" : c.scenario_file;
  auto same_box = [&](const std::string& layer_file, const char* key, bool value, bool layer, char axis) {
    if (value == layer) return;
    throw bad_input(scenario, key, value ? "true" : "false",
                    fmt::format("must be {}: the layer {} is made {} along {} (a packing header "
                                "names its walled axes: walls=x, z or xz)",
                                layer ? "true" : "false", layer_file, layer ? "periodic" : "between walls", axis));
  };
  // A deposit scenario is validated now (bad input before any output), deposited after the
  // output folder exists.
  std::optional<dem::DepositParams> dep;
  if (!c.deposit_scenario.empty()) {
    dep = dem::deposit_params(io::Scenario(c.deposit_scenario, dem::deposit_schema()));
    const std::string ds = c.deposit_scenario.string();
    same_box(ds, "box.periodic_x", periodic_x, dep->system.boundaries.periodic_x, 'x');
    same_box(ds, "box.periodic_z", periodic_z, dep->system.boundaries.periodic_z, 'z');
  }
  Packing packing;
  std::string pf;
  if (dep) {
    io::ensure_output_dir(opt.out);
    if (!opt.quiet) fmt::print(stderr, "inject: depositing {} spheres ({})\n", dep->count, c.deposit_scenario.string());
    const auto d = dem::deposit(*dep);
    packing = d.packing;
    pf = (opt.out / "packing.csv").string();
    io::write_packing(pf, packing);
  } else {
    packing = io::read_packing(c.packing_file);
    pf = c.packing_file.string();
  }
  if (packing.size() < 4) throw bad_input(pf, "spheres", std::to_string(packing.size()), "must be at least 4");
  const double l = packing.period_x, s = packing.period_z;
  same_box(pf, "box.periodic_x", periodic_x, packing.periodic_x, 'x');
  same_box(pf, "box.periodic_z", periodic_z, packing.periodic_z, 'z');
  const double D = measure::mean_diameter(packing.radii);
  const double width = c.shape == "band" ? c.a_star * l : c.disc_diameter;
  if (c.shape == "disc" && width > std::min(l, s))
    throw bad_input(pf, "injection.diameter", fmt::format("{:g}", width),
                    fmt::format("must be <= the smaller period {:g} m of the packing", std::min(l, s)));

  InjectResult res;
  res.particles = packing.size();
  res.scales = Scales{sigma0_from_weight(packing.radii, c.density, c.fluid_density, l, s), D, c.viscosity, s};
  res.scales.check();
  res.aperture_star = width / l;

  LoopSettings ls;
  for (double v : c.level_values()) ls.levels_Q.push_back(c.unit == "q_star" ? res.scales.flux(v) : v);
  ls.hold = c.hold;
  ls.settle = c.settle;
  ls.scales = res.scales;
  ls.remesh_interval = c.remesh_interval;
  ls.remesh_displacement = c.remesh_displacement * D;
  ls.fluid_interval = c.fluid_interval;
  ls.inlet_x0 = c.x0_star * l;
  ls.region_width = c.region_width > 0.0 ? std::min(c.region_width, l) : width;
  ls.exclude_bottom = c.exclude_bottom_d * D;
  ls.exclude_top = c.exclude_top_d * D;
  ls.height_column = c.height_column_d * D;
  ls.series_interval = c.series_interval;

  io::ensure_output_dir(opt.out);

  // --- models ---------------------------------------------------------------------------------
  dem::sort_spatially(packing, D);
  dem::SystemConfig sc;
  sc.density = c.density;
  sc.fluid_density = c.fluid_density;
  sc.gravity = kGravity;
  sc.contact.young = c.young;
  sc.contact.stiffness_ratio = c.stiffness_ratio;
  sc.contact.friction_deg = c.friction_deg;
  sc.contact.restitution = c.restitution;
  sc.dt_factor = c.timestep_factor;
  sc.local_damping = c.local_damping;
  sc.threads = static_cast<int>(c.threads);
  sc.boundaries.periodic_x = periodic_x;
  sc.boundaries.periodic_z = periodic_z;
  DemGranular granular(packing, sc);
  res.dt = granular.time_step();

  pfv::FlowParams fp;
  fp.viscosity = c.viscosity;
  fp.permeability_factor = c.permeability_factor;
  fp.solver = c.solver == "pcg" ? pfv::LinearSolver::pcg : pfv::LinearSolver::cholmod;
  fp.pcg_tolerance = c.pcg_tolerance;
  fp.threads = static_cast<int>(c.threads);
  fp.ghost_band = c.ghost_band;
  pfv::Injection inlet;
  inlet.shape = c.shape == "band" ? pfv::Aperture::band : pfv::Aperture::disc;
  inlet.x0 = c.x0_star * l;
  inlet.z0 = c.z0_star * s;
  inlet.width = width;

  const BedState bed0 = measure_bed(ls, granular);
  res.aspect = bed0.height / l;
  // The pore model's own permeability of the initial layer, to calibrate Kozeny–Carman.
  const pfv::FlowBox flow_box{l, s, 0.0, periodic_x, periodic_z};
  pfv::PermeabilityResult perm;
  for (;;) {  // widen the ghost band if this packing needs it (see PfvFlow::remesh)
    try {
      perm = pfv::measure_permeability(granular.positions(), granular.radii(), flow_box, fp);
      break;
    } catch (const std::runtime_error& e) {
      if (std::string(e.what()).find("ghost") == std::string::npos || fp.ghost_band >= 10.0) throw;
      fp.ghost_band = std::min(10.0, 1.5 * fp.ghost_band);
    }
  }
  res.kappa0_pfv = perm.K * c.viscosity / (D * D);
  res.kappa0_kc = kozeny_carman_kappa0(bed0.porosity);
  res.scales.kc_factor = res.kappa0_pfv / res.kappa0_kc;
  ls.scales = res.scales;
  PfvFlow flow(fp, inlet, flow_box);
  if (c.shape == "band") {
    res.analytic_slope = analytic::band_inlet_pressure(
        analytic::make_band(res.aperture_star, std::clamp(res.aspect, 0.02, 50.0), 1.0));
  }

  // --- run ------------------------------------------------------------------------------------
  FileObserver obs(opt.out, c.vtk_levels, c.vtk_network, opt.quiet, static_cast<int>(ls.levels_Q.size()));
  InjectionLoop loop(ls, granular, flow);
  res.summary = loop.run(obs);
  const auto& sum = res.summary;

  double peak = 0.0, peak_q = 0.0;
  for (const auto& r : sum.levels)
    if (r.direction >= 0 && r.p_star > peak) {
      peak = r.p_star;
      peak_q = r.q_star;
    }
  const auto& t = sum.timings;
  nlohmann::json j;
  j["packing"] = pf;
  j["particles"] = res.particles;
  j["walls"] = std::string(periodic_x ? "" : "x") + (periodic_z ? "" : "z");
  j["levels"] = sum.levels.size();
  j["steps"] = t.steps;
  j["dt_s"] = res.dt;
  j["sim_time_s"] = sum.sim_time_s;
  j["wall_time_s"] = t.total_s;
  j["sigma0_pa"] = res.scales.sigma0;
  j["diameter_m"] = D;
  j["viscosity_pa_s"] = c.viscosity;
  j["aperture_star"] = res.aperture_star;
  j["aspect"] = res.aspect;
  j["analytic_inlet_slope"] = res.analytic_slope;
  j["kappa0_pfv"] = res.kappa0_pfv;
  j["kappa0_kc"] = res.kappa0_kc;
  j["porosity_pfv"] = perm.porosity;
  j["kappa0_pfv_bulk"] = perm.K_bulk * c.viscosity / (D * D);
  j["height_equivalent_m"] = perm.height_equivalent;
  j["initial_porosity"] = sum.initial_porosity;
  j["final_porosity"] = sum.final_porosity;
  j["initial_height_m"] = sum.initial_height;
  j["final_height_m"] = sum.final_height;
  j["peak_p_star"] = peak;
  j["peak_q_star"] = peak_q;
  j["max_mass_residual"] = sum.max_mass_residual;
  j["cells"] = flow.cells();
  j["ghost_band"] = flow.ghost_band();
  j["ghost_widenings"] = flow.ghost_widenings();
  j["remeshes"] = t.remeshes;
  j["solves"] = t.solves;
  j["time_split_s"] = {{"dem", t.dem_s}, {"remesh", t.remesh_s}, {"solve", t.solve_s},
                       {"forces", t.forces_s}, {"other", t.other_s}};
  j["step_ms"] = t.steps ? 1e3 * t.total_s / static_cast<double>(t.steps) : 0.0;
  res.json = j;
  io::write_json_atomic(opt.out / "summary.json", j);
  obs.finish(fmt::format("{} levels, {} steps, peak p* = {:.3f} at q* = {:.3e}", sum.levels.size(),
                         t.steps, peak, peak_q));
  return res;
}

}  // namespace fluidize::coupling
