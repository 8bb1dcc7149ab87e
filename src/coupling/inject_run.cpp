#include "coupling/inject_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <optional>

#include "analytic/band.hpp"
#include "core/binary.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "core/version.hpp"
#include "core/team.hpp"
#include "coupling/adapters.hpp"
#include "coupling/run_measures.hpp"
#include "dem/deposit.hpp"
#include "dem/params.hpp"
#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
#include "io/scenario.hpp"
#include "io/packing_file.hpp"
#include "io/vtk.hpp"
#include "measure/bed.hpp"

namespace fluidize::coupling {

namespace {

/// Writes the tables and VTK files as the loop produces them, and drives the progress line.
class FileObserver final : public LoopObserver {
 public:
  FileObserver(const std::filesystem::path& out, long vtk_levels, bool vtk_network, bool vtk_ascii, bool quiet,
               int nlevels, RunMeasures& measures)
      : out_(out),
        levels_(out / "levels.csv"),
        series_(out / "series.csv"),
        particles_pvd_(out / "particles.pvd"),
        network_pvd_(out / "network.pvd"),
        pores_pvd_(out / "pores.pvd"),
        vtk_levels_(vtk_levels),
        vtk_network_(vtk_network),
        vtk_ascii_(vtk_ascii),
        progress_("inject", "levels", quiet),
        nlevels_(nlevels),
        measures_(measures) {}

  void on_series(const SeriesRecord& r) override {
    poll();
    SeriesRecord row = r;
    measures_.on_series(row);
    series_.add(row);
  }

  void on_start(const GranularModel&, const FlowModel&) override { measures_.on_start(); }

  void on_level(const LevelRecord& r, const GranularModel& g, const FlowModel& f,
                std::span<const Vec3> fluid_force) override {
    LevelRecord row = r;
    const measure::ParticleFields* pf = measures_.on_level(row, fluid_force);
    levels_.add(row);
    ++levels_done_;
    series_.checkpoint();
    if (vtk_levels_ > 0 && (r.level % vtk_levels_ == 0 || r.level + 1 == nlevels_)) {
      const std::string pname = fmt::format("particles_{:04}.vtp", r.level);
      write_particles(out_ / pname, g, fluid_force, r.sim_time_s, pf,
                      vtk_ascii_ ? io::VtkFormat::ascii : io::VtkFormat::binary);
      particles_pvd_.add(r.sim_time_s, pname);
      if (vtk_network_) {
        const std::string nname = fmt::format("network_{:04}.vtp", r.level);
        const std::string tname = fmt::format("pores_{:04}.vtu", r.level);
        f.write_network_vtk(out_ / nname, out_ / tname, vtk_ascii_);
        network_pvd_.add(r.sim_time_s, nname);
        pores_pvd_.add(r.sim_time_s, tname);
      }
    }
  }

  void on_progress(const ProgressInfo& p) override {
    poll();
    progress_.update(p.fraction, p.levels,
                     fmt::format("level {}/{}  q*={:.3e}  p*={:.3f}  {:.0f} steps/s  t={:.3f} s",
                                 p.level + 1, p.levels, p.q_star, p.p_star, p.steps_per_s, p.sim_time_s));
  }

  std::function<void()> poll_user;  ///< InjectOptions::poll (the Python module's Ctrl-C)
  /// Levels written so far.
  [[nodiscard]] int levels_done() const { return levels_done_; }
  std::function<int()> poll_signal;  ///< InjectOptions::poll_signal (the CLI's SIGINT/SIGTERM)

  // --- checkpoints (io/checkpoint.hpp) ---------------------------------------------------------
  double checkpoint_interval = 0.0;    ///< wall seconds between checkpoints inside a level (0: none)
  bool checkpoints = false;            ///< write them at all (a run with an output folder)
  nlohmann::json scenario;             ///< recorded in the checkpoint
  std::uint64_t packing_hash = 0;      ///< of the initial layer, checked on resume
  long checkpoints_written = 0;
  double checkpoint_seconds = 0.0, checkpoint_bytes = 0.0;  ///< time and size of the last one
  double checkpoint_total_s = 0.0;                          ///< time of all of them

  bool checkpoint_due() override {
    if (pending_signal_) return true;
    if (!(checkpoint_interval > 0.0)) return false;
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - last_checkpoint_).count() >=
           checkpoint_interval;
  }

  void on_checkpoint(const InjectionLoop& loop, bool /*level_end*/) override {
    if (checkpoints) {
      const auto t0 = std::chrono::steady_clock::now();
      series_.checkpoint();  // the series rows so far are on disk with the checkpoint
      io::Checkpoint c;
      c.version = kVersion;
      c.scenario = scenario;
      c.scenario_hash = io::scenario_hash(scenario);
      c.state = save_state(loop);
      // encoded here, written, fsync'ed and renamed on the writer's thread while the run goes on
      checkpoint_bytes = static_cast<double>(writer_.submit(out_ / io::kCheckpointName, c));
      last_checkpoint_ = std::chrono::steady_clock::now();
      checkpoint_seconds = std::chrono::duration<double>(last_checkpoint_ - t0).count();
      checkpoint_total_s += checkpoint_seconds;
      ++checkpoints_written;
    }
    if (pending_signal_) {
      writer_.wait();  // the interrupted run's checkpoint is on disk before the run ends
      throw InjectInterrupted{pending_signal_, levels_done_};
    }
  }

  /// Waits for the checkpoint being written; throws its error. Returns the writer's own seconds.
  double wait_checkpoint() {
    writer_.wait();
    return writer_.background_seconds();
  }

  /// The run state: the loop and the models, the measures, the tables and collections so far.
  std::string save_state(const InjectionLoop& loop) const {
    ByteWriter w;
    w.put(kRunStateTag);
    w.put(packing_hash);
    w.put<std::int32_t>(levels_done_);
    loop.save(w);
    measures_.save(w);
    for (const io::CsvWriter* t : {&levels_.csv(), &series_.csv()}) {
      w.put_string(t->text());
      w.put<std::uint64_t>(t->rows());
    }
    for (const io::PvdWriter* p : {&particles_pvd_, &network_pvd_, &pores_pvd_}) {
      w.put<std::uint64_t>(p->entries().size());
      for (const auto& [t, f] : p->entries()) {
        w.put(t);
        w.put_string(f);
      }
    }
    return w.take();
  }

  /// Puts back a state of save_state (before the loop's begin), rewrites the tables as they were
  /// then and removes the per-level files of the levels after it. Throws std::runtime_error when
  /// the state is not one of this run.
  void restore_state(std::string_view state, InjectionLoop& loop) {
    ByteReader r(state);
    if (r.get<std::uint32_t>() != kRunStateTag) throw std::runtime_error("checkpoint: no run state");
    if (r.get<std::uint64_t>() != packing_hash)
      throw std::runtime_error("checkpoint: the initial layer (packing) is not the one the run started from");
    levels_done_ = r.get<std::int32_t>();
    loop.load(r);
    if (loop.levels_done() != levels_done_) throw std::runtime_error("checkpoint: level counts disagree");
    measures_.load(r);
    for (io::CsvWriter* t : {&levels_.csv(), &series_.csv()}) {
      std::string text = r.get_string();
      const auto rows = r.get<std::uint64_t>();
      t->restore(std::move(text), static_cast<std::size_t>(rows));
      t->checkpoint();
    }
    for (io::PvdWriter* p : {&particles_pvd_, &network_pvd_, &pores_pvd_}) {
      const auto n = r.get<std::uint64_t>();
      if (n > r.left()) throw std::runtime_error("checkpoint: collection longer than the data left");
      std::vector<std::pair<double, std::string>> e;
      for (std::uint64_t k = 0; k < n; ++k) {
        const double t = r.get<double>();
        e.emplace_back(t, r.get_string());
      }
      p->restore(std::move(e));
    }
    r.expect_end();
    remove_level_files_from(levels_done_);
  }

  /// Removes what the levels from `first` on wrote (a killed run may have written a level's files
  /// after its last checkpoint); they are written again when those levels end.
  void remove_level_files_from(int first) const {
    auto level_of = [](const std::string& name, const std::string& prefix, const std::string& suffix) -> int {
      if (name.size() != prefix.size() + 4 + suffix.size() || name.rfind(prefix, 0) != 0 ||
          name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
        return -1;
      const std::string digits = name.substr(prefix.size(), 4);
      if (digits.find_first_not_of("0123456789") != std::string::npos) return -1;
      return std::stoi(digits);
    };
    const std::pair<const char*, const char*> kinds[] = {
        {"particles_", ".vtp"}, {"network_", ".vtp"}, {"pores_", ".vtu"}, {"level_", ".snap"}, {"fields_", ".csv"}};
    std::error_code ec;
    for (const auto& dir : {out_, out_ / "snapshots", out_ / "measure"}) {
      if (!std::filesystem::is_directory(dir, ec)) continue;
      for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
        const std::string name = e.path().filename().string();
        for (const auto& [prefix, suffix] : kinds)
          if (const int lev = level_of(name, prefix, suffix); lev >= first) std::filesystem::remove(e.path(), ec);
      }
    }
  }

  void finish(const std::string& text) {
    measures_.close();
    levels_.close();
    series_.close();
    progress_.finish(text);
  }

 private:
  static void write_particles(const std::filesystem::path& file, const GranularModel& g,
                              std::span<const Vec3> fluid_force, double time,
                              const measure::ParticleFields* pf, io::VtkFormat format) {
    io::VtkPolyData d;
    const auto pos = g.positions();
    d.points.assign(pos.begin(), pos.end());
    const auto rad = g.radii();
    io::VtkArray r{"radius_m", 1, {rad.begin(), rad.end()}};
    io::VtkArray v{"velocity_m_per_s", 3, {}}, ff{"fluid_force_N", 3, {}};
    for (const auto& x : g.velocities()) v.values.insert(v.values.end(), {x.x, x.y, x.z});
    for (std::size_t i = 0; i < pos.size(); ++i) {
      const Vec3 x = i < fluid_force.size() ? fluid_force[i] : Vec3{};
      ff.values.insert(ff.values.end(), {x.x, x.y, x.z});
    }
    io::VtkArray id{"id", 1, {}};
    for (std::size_t i = 0; i < pos.size(); ++i) id.values.push_back(static_cast<double>(i));
    d.point_data = {id, r, v, ff};
    if (const auto w = g.spins(); w.size() == pos.size()) {
      io::VtkArray spin{"spin_rad_per_s", 3, {}};
      for (const auto& x : w) spin.values.insert(spin.values.end(), {x.x, x.y, x.z});
      d.point_data.push_back(std::move(spin));
    }
    if (pf)  // per-particle Laguerre porosity and Love-Weber stress (measure.fields)
      for (auto& a : measure::particle_vtk_arrays(*pf)) d.point_data.push_back(std::move(a));
    d.field_data.emplace_back("time_s", time);
    io::write_vtp(file, d, format);
  }

  std::filesystem::path out_;
  LevelsWriter levels_;
  SeriesWriter series_;
  io::PvdWriter particles_pvd_, network_pvd_, pores_pvd_;
  long vtk_levels_;
  bool vtk_network_, vtk_ascii_;
  Progress progress_;
  int nlevels_;
  RunMeasures& measures_;
  int levels_done_ = 0;
  static constexpr std::uint32_t kRunStateTag = 0x52554e31;  // "RUN1"

  void poll() {
    if (poll_user) poll_user();
    if (!poll_signal || pending_signal_) return;
    // a signal ends the run at the next whole step, after a checkpoint (on_checkpoint)
    pending_signal_ = poll_signal();
  }
  int pending_signal_ = 0;
  std::chrono::steady_clock::time_point last_checkpoint_ = std::chrono::steady_clock::now();
  io::CheckpointWriter writer_;
};

}  // namespace

namespace {

constexpr double kMaxQStar = 1.0;     ///< largest q* of a level
constexpr double kMaxQkStar = 1000.0;  ///< largest q*_k = q* / kappa0 of a level

/// The initial layer: read from packing.file, or deposited from packing.deposit (its scenario
/// is validated first; the deposit runs once the output folder exists).
struct Layer {
  Packing packing;
  std::string source;        ///< the packing file read or written
  nlohmann::json deposit;    ///< the deposit scenario's record (null for a file)
};

/// The box of the scenario (box.periodic_x / box.periodic_z) must be the one the layer was made
/// in: its packing header's walls=, or its deposit scenario's box. A periodic layer has spheres
/// across x = 0 that walls would cut, a walled one a loose seam across a period. The DEM walls
/// and the pore model's no-flux walls are then the same planes x = 0, l and z = 0, s.
void check_same_box(const InjectConfig& c, const std::string& layer, bool made_x, bool made_z) {
  auto same = [&](const std::string& origin, const char* key, bool value, bool made, char axis) {
    if (value == made) return;
    throw bad_input(origin, key, value ? "true" : "false",
                    fmt::format("must be {}: the layer {} is made {} along {} (a packing header "
                                "names its walled axes: walls=x, z or xz)",
                                made ? "true" : "false", layer, made ? "periodic" : "between walls", axis));
  };
  same(c.box_origin_x, "box.periodic_x", c.granular.boundaries.periodic_x, made_x, 'x');
  same(c.box_origin_z, "box.periodic_z", c.granular.boundaries.periodic_z, made_z, 'z');
}

/// A signal during the start-up (InjectOptions::poll_signal) stops it here, before any run file.
void stop_if_signalled(const InjectOptions& opt) {
  if (!opt.poll_signal) return;
  if (const int sig = opt.poll_signal()) throw InjectInterrupted{sig, 0, true};
}

Layer load_layer(const InjectConfig& c, const InjectOptions& opt) {
  const PackingSource& src = c.packing;
  Layer layer;
  if (src.deposit.empty()) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(src.file, ec)) {
      const std::string rule = "must name a readable packing file (fluidize packing v1; relative paths are "
                               "relative to the scenario file that sets the key)";
      if (opt.source) throw opt.source->error("packing.file", rule);
      throw bad_input("scenario", "packing.file", src.file.string(), rule);
    }
    layer.packing = io::read_packing(src.file);
    layer.source = src.file.string();
    check_same_box(c, layer.source, layer.packing.periodic_x, layer.packing.periodic_z);
  } else {
    const io::Scenario sc(src.deposit, dem::deposit_schema());
    const dem::DepositParams dep = dem::deposit_params(sc);
    check_same_box(c, src.deposit.string(), dep.system.boundaries.periodic_x, dep.system.boundaries.periodic_z);
    layer.deposit = sc.record();
    if (!opt.resume_state.empty()) {  // resumed: the layer deposited when the run started
      layer.source = (opt.out / "packing.csv").string();
      layer.packing = io::read_packing(layer.source);
      return layer;
    }
    io::prepare_run_dir(opt.out, opt.force);
    if (!opt.quiet) fmt::print(stderr, "inject: depositing {} spheres ({})\n", dep.count, src.deposit.string());
    dem::DepositObserver watch;  // a signal ends the deposit at its next sample
    watch.sample = [&opt](const dem::System&, const dem::DepositSample&) { stop_if_signalled(opt); };
    layer.packing = dem::deposit(dep, watch).packing;
    stop_if_signalled(opt);
    layer.source = (opt.out / "packing.csv").string();
    io::write_packing(layer.source, layer.packing);
  }
  if (layer.packing.size() < 4)
    throw bad_input(layer.source, "spheres", std::to_string(layer.packing.size()), "must be at least 4");
  return layer;
}

/// The run's size against what the engine can do, before any work (opt.source given): the time
/// step of the packing's smallest sphere and the steps of the whole schedule, the layer's weight
/// against its stiffness, the rows and files written, the largest flux.
void check_run_size(const ParamSource& s, const InjectConfig& c, const Packing& p, const Scales& scales) {
  double rmin = 1e300, top = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    rmin = std::min(rmin, p.radii[i]);
    top = std::max(top, p.centers[i].y + p.radii[i]);
  }
  const double D = measure::mean_diameter(p.radii);
  const ScheduleParams& sch = c.schedule;
  const std::vector<double> levels = c.level_values();
  const auto& h = sch.hold;
  const bool duration = h.mode == HoldSpec::Mode::Duration;
  const double per_level = duration ? h.duration : (h.sem_bound > 0.0 ? h.sem_max_duration : h.max_duration);
  const char* level_key = duration ? "schedule.duration"
                                   : (h.sem_bound > 0.0 ? "schedule.sem_max_duration" : "schedule.max_duration");
  const double dt = dem::estimated_time_step(c.granular, rmin);
  const double level_time = per_level * static_cast<double>(levels.size());
  // the time key: settle when it alone is too long, else the hold of the levels
  const bool settle_long = !(sch.settle / dt <= dem::kMaxSteps) && std::isfinite(dt) && dt > 0;
  dem::check_run_size(s, c.granular, rmin, D, top, sch.settle + level_time,
                      settle_long ? "schedule.settle" : level_key,
                      c.packing.deposit.empty() ? "packing.file" : "packing.deposit");
  const double steps = (sch.settle + level_time) / dt;
  if (steps / static_cast<double>(c.output.series_interval) > dem::kMaxSeriesRows)
    throw s.error("output.series_interval",
                  fmt::format("would write up to {} series.csv rows ({} steps); at most {}: raise it to {} or more",
                              format_number(std::round(steps / static_cast<double>(c.output.series_interval))),
                              format_number(std::round(steps)), format_number(dem::kMaxSeriesRows),
                              format_number(std::ceil(steps / dem::kMaxSeriesRows))));
  if (c.output.vtk_levels > 0) {
    const double files = (c.output.vtk_network ? 2.0 : 1.0) * static_cast<double>(levels.size()) /
                         static_cast<double>(c.output.vtk_levels);
    if (files > dem::kMaxOutputFiles)
      throw s.error("output.vtk_levels", fmt::format("would write {} VTK files for {} levels; at most {}",
                                                     format_number(std::round(files)), levels.size(),
                                                     format_number(dem::kMaxOutputFiles)));
  }
  // fluxes: q* up to kMaxQStar, far above the paper's chimney (q* = 1.45e-3)
  double qmax = 0.0;
  for (double v : levels) qmax = std::max(qmax, sch.unit == FluxUnit::q_star ? v : scales.q_star(v));
  if (!(qmax <= kMaxQStar))
    throw s.error(sch.levels.empty() ? "schedule.max" : "schedule.levels",
                  fmt::format("reaches q* = {}; at most q* = {} ({} times the paper's chimney flux q* = 1.45e-3)",
                              format_number(qmax), format_number(kMaxQStar), format_number(kMaxQStar / 1.45e-3)));
}

/// The inlet on this packing (shape, centre, width; the flux is set level by level).
pfv::Injection inlet_on(const InletParams& in, const Packing& p, const std::string& source) {
  const double l = p.period_x, s = p.period_z;
  pfv::Injection inlet;
  inlet.shape = in.shape == InletShape::band ? pfv::Aperture::band : pfv::Aperture::disc;
  inlet.x0 = in.x0_star * l;
  inlet.z0 = in.z0_star * s;
  inlet.width = in.shape == InletShape::band ? in.a_star * l : in.diameter;
  if (in.shape == InletShape::disc && inlet.width > std::min(l, s))
    throw bad_input(source, "injection.diameter", format_number(inlet.width),
                    fmt::format("must be <= the smaller period {} m of the packing", format_number(std::min(l, s))));
  return inlet;
}

/// The loop's settings: levels as fluxes, hold rule, remesh policy and measures in metres.
LoopSettings loop_settings(const InjectConfig& c, const Scales& scales, double D, const pfv::Injection& inlet,
                           double period_x) {
  LoopSettings ls;
  for (double v : c.level_values())
    ls.levels_Q.push_back(c.schedule.unit == FluxUnit::q_star ? scales.flux(v) : v);
  ls.hold = c.schedule.hold;
  ls.settle = c.schedule.settle;
  ls.scales = scales;
  ls.remesh_interval = c.remesh.interval;
  ls.remesh_displacement = c.remesh.max_displacement * D;
  ls.remesh_min_displacement = c.remesh.min_displacement * D;
  ls.fluid_interval = c.remesh.fluid_interval;
  ls.remesh_lag = c.remesh.background_lag;
  ls.inlet_x0 = inlet.x0;
  ls.region_width = c.measure.region_width > 0.0 ? std::min(c.measure.region_width, period_x) : inlet.width;
  ls.exclude_bottom = c.measure.exclude_bottom * D;
  ls.exclude_top = c.measure.exclude_top * D;
  ls.height_column = c.measure.height_column * D;
  ls.series_interval = c.output.series_interval;
  return ls;
}

/// Kozeny–Carman calibrated on the pore model: the PFV permeability of the initial layer
/// against the KC κ0 of the initial porosity above the inlet.
struct Calibration {
  pfv::PermeabilityResult perm;
  double kappa0_kc = 0.0;
};
Calibration calibrate(const pfv::FlowParams& fp, const pfv::FlowBox& box, const GranularModel& g,
                      double porosity) {
  Calibration cal;
  cal.perm = pfv::measure_permeability(g.positions(), g.radii(), box, fp);
  cal.kappa0_kc = kozeny_carman_kappa0(porosity);
  return cal;
}

nlohmann::json summary_json(const InjectResult& res, const Layer& layer, const InjectConfig& c,
                            const pfv::PermeabilityResult& perm, const PfvFlow& flow,
                            const DemGranular& granular, const InjectOptions& opt) {
  const auto& sum = res.summary;
  const auto& t = sum.timings;
  double peak = 0.0, peak_q = 0.0;
  for (const auto& r : sum.levels)
    if (r.direction >= 0 && r.p_star > peak) {
      peak = r.p_star;
      peak_q = r.q_star;
    }
  nlohmann::json j;
  j["fluidize_version"] = kVersion;
  j["packing"] = layer.source;
  j["particles"] = res.particles;
  j["walls"] = std::string(c.granular.boundaries.periodic_x ? "" : "x") + (c.granular.boundaries.periodic_z ? "" : "z");
  j["levels"] = sum.levels.size();
  j["steps"] = t.steps;
  j["dt_s"] = res.dt;
  j["sim_time_s"] = sum.sim_time_s;
  j["wall_time_s"] = t.total_s;
  j["sigma0_Pa"] = res.scales.sigma0;
  j["diameter_m"] = res.scales.diameter;
  j["viscosity_Pa_s"] = c.flow.viscosity;
  j["aperture_star"] = res.aperture_star;
  j["aspect"] = res.aspect;
  // the closed form is the band's: a disc run has none
  j["analytic_inlet_slope"] = c.injection.shape == InletShape::band ? nlohmann::json(res.analytic_slope) : nlohmann::json(nullptr);
  j["kappa0_pfv"] = res.kappa0_pfv;
  j["kappa0_kc"] = res.kappa0_kc;
  const double D = res.scales.diameter;
  // null for a layer one sphere thick (no bulk fit, pfv::PermeabilityResult::bulk_fit)
  j["kappa0_pfv_bulk"] = perm.bulk_fit ? nlohmann::json(perm.K_bulk * c.flow.viscosity / (D * D)) : nlohmann::json(nullptr);
  j["height_equivalent_m"] = perm.bulk_fit ? nlohmann::json(perm.height_equivalent) : nlohmann::json(nullptr);
  j["porosity_pfv"] = perm.porosity;
  j["porosity_note"] = {
      {"initial_porosity_volume, final_porosity_volume, levels.csv porosity_volume",
       "slab porosity of the band above the inlet (measure.region_width), measure.exclude_bottom D above the bottom "
       "to measure.exclude_top D below the bed height"},
      {"porosity_pfv", "pore model: fluid volume / volume of all pores, bottom to the top plane (the surface region "
                       "included)"},
      {"levels.csv porosity_laguerre", "mean Laguerre-cell porosity of the particles in the same band"}};
  j["initial_porosity_volume"] = sum.initial_porosity;
  j["final_porosity_volume"] = sum.final_porosity;
  j["initial_height_m"] = sum.initial_height;
  j["final_height_m"] = sum.final_height;
  j["peak_p_star"] = peak;
  j["peak_q_star"] = peak_q;
  j["max_mass_residual"] = sum.max_mass_residual;
  j["cells"] = flow.cells();
  j["ghost_band"] = flow.ghost_band();
  j["ghost_widenings"] = flow.ghost_widenings();
  j["remeshes"] = t.remeshes;
  j["remesh_start_s"] = t.remesh_start_s;  // the first remesh (in time_split_s.remesh too)
  j["remeshes_deferred"] = t.remeshes_deferred;
  j["solves"] = t.solves;
  j["time_split_s"] = {{"dem", t.dem_s}, {"remesh", t.remesh_s}, {"solve", t.solve_s},
                       {"forces", t.forces_s}, {"other", t.other_s}};
  {
    const auto& r = flow.remesh_split();
    j["remesh_cpu_split_s"] = {{"triangulate", r.triangulate_cpu_s}, {"geometry", r.geometry_cpu_s},
                               {"factorize", r.factorize_cpu_s}, {"of_which_ordering_analyse", r.analyse_cpu_s}};
    j["remesh_orderings_reused"] = r.orderings_reused;
  }
  {
    // the DEM's own split of its steps (dem::StepTimings; the wall time of a run resumed from a
    // checkpoint covers the resumed part only, the rebuild count the whole run)
    const dem::StepTimings& d = granular.system().timings();
    j["dem_split_s"] = {{"neighbour", d.neighbour_s}, {"contacts", d.contacts_s},
                        {"integration", d.integration_s}, {"rebuilds", d.rebuilds}};
  }
  if (const auto team = granular.system().team()) {
    // the one team of the step (DEM, volume rates, solve, forces: core/team.hpp); a helper that
    // often slept before a job, or jobs run alone, show a machine busy with other work
    j["thread_team"] = {{"threads", team->size()},
                        {"jobs", team->jobs()},
                        {"helper_sleeps", team->helper_sleeps()},
                        {"jobs_alone", team->jobs_alone()},
                        {"round_trip_ns_start", res.round_trip_ns_start},
                        {"round_trip_ns_end", team->round_trip_ns()}};
  }
  j["step_ms"] = t.steps ? 1e3 * t.total_s / static_cast<double>(t.steps) : 0.0;
  {
    // per level, the coupled step (DEM + solve + forces) over all its steps and over its steady
    // ones (not the first two on a new mesh: YADE's rule in bench/peers/yade_inject.py)
    auto per_step = [](double s, long n) { return n > 0 ? 1e3 * s / static_cast<double>(n) : 0.0; };
    nlohmann::json lv = nlohmann::json::array();
    for (std::size_t l = 0; l < sum.level_timings.size(); ++l) {
      const auto& x = sum.level_timings[l];
      lv.push_back({{"level", l}, {"steps", x.steps}, {"step_ms", per_step(x.coupled_s, x.steps)},
                    {"steady_steps", x.steady_steps}, {"steady_step_ms", per_step(x.steady_coupled_s, x.steady_steps)},
                    {"first_steps", x.first_steps}, {"first_step_ms", per_step(x.first_coupled_s, x.first_steps)}});
    }
    j["level_step_ms"] = lv;
  }
  if (!opt.scenario.is_null()) j["scenario"] = opt.scenario;
  if (!layer.deposit.is_null()) j["deposit_scenario"] = layer.deposit;
  return j;
}

}  // namespace

InjectSetup prepare_inject(const InjectConfig& c, const InjectOptions& opt) {
  InjectSetup st;
  // --- inputs, checked before any output ------------------------------------------------------
  const bool resuming = !opt.resume_state.empty();
  if (resuming && opt.out.empty()) throw std::logic_error("prepare_inject: resuming needs the output folder");
  // empty: a driven run writing nothing; resumed: the folder of the run
  if (!opt.out.empty() && !resuming) io::check_run_dir(opt.out, opt.force);
  stop_if_signalled(opt);
  Layer layer = load_layer(c, opt);
  stop_if_signalled(opt);
  st.packing_source = layer.source;
  st.deposit_record = layer.deposit;
  const Packing& packing = layer.packing;
  const double l = packing.period_x, s = packing.period_z;
  const double D = measure::mean_diameter(packing.radii);
  st.inlet = inlet_on(c.injection, packing, layer.source);
  InjectResult& res = st.result;
  res.particles = packing.size();
  res.scales = Scales{sigma0_from_weight(packing.radii, c.granular.density, c.granular.fluid_density, l, s), D,
                      c.flow.viscosity, s};
  res.scales.check();
  res.aperture_star = st.inlet.width / l;
  st.settings = loop_settings(c, res.scales, D, st.inlet, l);
  if (opt.source) check_run_size(*opt.source, c, packing, res.scales);

  // --- models ---------------------------------------------------------------------------------
  dem::sort_spatially(layer.packing, D);
  st.granular = std::make_unique<DemGranular>(packing, c.granular);
  res.dt = st.granular->time_step();
  const BedState bed0 = measure_bed(st.settings, *st.granular);
  res.aspect = bed0.height / l;
  // the pore model's box: the periods, or walls on the axes the layer was made walled on
  const pfv::FlowBox flow_box{l, s, 0.0, c.granular.boundaries.periodic_x, c.granular.boundaries.periodic_z};
  stop_if_signalled(opt);
  const Calibration cal = calibrate(c.flow, flow_box, *st.granular, bed0.porosity);
  stop_if_signalled(opt);  // the triangulation and its solve done, no output yet
  st.permeability = cal.perm;
  res.kappa0_pfv = cal.perm.K * c.flow.viscosity / (D * D);  // D of the packing as read
  res.kappa0_kc = cal.kappa0_kc;
  res.scales.kc_factor = res.kappa0_pfv / res.kappa0_kc;
  st.settings.scales = res.scales;
  if (opt.source) {
    // the excess pressure at the inlet grows as q*_k = q* / kappa0 (the analytic slope is of
    // order one): a pore model so tight that it exceeds kMaxQkStar lifts the layer at once
    double qmax = 0.0;
    for (double Q : st.settings.levels_Q) qmax = std::max(qmax, res.scales.q_star(Q));
    const double qk = qmax / res.kappa0_pfv;
    if (!(qk <= kMaxQkStar) || !(res.kappa0_pfv > 0.0))
      throw opt.source->error(
          c.flow.permeability_factor != 1.0 ? "fluid.permeability_factor"
                                            : (c.schedule.levels.empty() ? "schedule.max" : "schedule.levels"),
          fmt::format("makes the largest flux q*_k = q* / kappa0 = {} (kappa0 = {} measured on the packing with "
                      "fluid.permeability_factor = {}); at most {}: the inlet pressure would be about that many "
                      "times the weight of the layer", format_number(qk), format_number(res.kappa0_pfv),
                      format_number(c.flow.permeability_factor), format_number(kMaxQkStar)));
  }
  if (!opt.out.empty()) {
    if (c.packing.deposit.empty() && !resuming) io::prepare_run_dir(opt.out, opt.force);
    else io::ensure_output_dir(opt.out);  // made, and emptied of an old run, by the deposit
    io::remove_stale_temporaries(opt.out);
  }
  st.flow = std::make_unique<PfvFlow>(c.flow, st.inlet, flow_box);
  // one team of threads for the whole step: the DEM's serves the fluid's parallel parts too
  // (core/team.hpp: two pools on two cores made the two-thread step bimodal)
  if (auto team = st.granular->system().team()) {
    res.round_trip_ns_start = team->round_trip_ns();  // the host's placement of the cores, for the record
    st.flow->solver().share_team(std::move(team));
  }
  if (c.injection.shape == InletShape::band)
    res.analytic_slope = analytic::band_inlet_pressure(
        analytic::make_band(res.aperture_star, std::clamp(res.aspect, 0.02, 50.0), 1.0));
  return st;
}

InjectResult run_inject(const InjectConfig& c, const InjectOptions& opt) {
  InjectSetup st = prepare_inject(c, opt);
  InjectResult& res = st.result;
  const pfv::Injection& inlet = st.inlet;
  LoopSettings& ls = st.settings;
  DemGranular& granular = *st.granular;
  PfvFlow& flow = *st.flow;
  Layer layer;
  layer.source = st.packing_source;
  layer.deposit = st.deposit_record;
  // --- run ------------------------------------------------------------------------------------
  RunInfo info;
  info.scales = res.scales;
  info.density = c.granular.density;
  info.fluid_density = c.granular.fluid_density;
  info.gravity = c.granular.gravity;
  info.kappa0_pfv = res.kappa0_pfv;
  info.shape = c.injection.shape == InletShape::band ? "band" : "disc";
  info.x0 = inlet.x0;
  info.z0 = inlet.z0;
  info.width = inlet.width;
  info.region_width = ls.region_width;
  info.exclude_bottom = ls.exclude_bottom;
  info.exclude_top = ls.exclude_top;
  info.height_column = ls.height_column;
  info.velocity_window = c.schedule.hold.window;
  RunMeasures measures(opt.out, c, info, granular, flow);
  FileObserver obs(opt.out, c.output.vtk_levels, c.output.vtk_network, c.output.vtk_ascii, opt.quiet,
                   static_cast<int>(ls.levels_Q.size()), measures);
  obs.poll_signal = opt.poll_signal;
  obs.checkpoints = !opt.out.empty();
  obs.checkpoint_interval = c.output.checkpoint_interval;
  obs.scenario = opt.scenario;
  {
    const auto pos = granular.positions();
    const auto rad = granular.radii();
    obs.packing_hash = io::fnv1a64({reinterpret_cast<const char*>(pos.data()), pos.size_bytes()}) ^
                       (io::fnv1a64({reinterpret_cast<const char*>(rad.data()), rad.size_bytes()}) * 31u);
  }
  InjectionLoop loop(ls, granular, flow);
  if (opt.poll) obs.poll_user = opt.poll;
  if (!opt.resume_state.empty()) {
    try {
      obs.restore_state(opt.resume_state, loop);
    } catch (const std::runtime_error& e) {
      throw bad_input((opt.out / io::kCheckpointName).string(), "checkpoint", "refused",
                      fmt::format("does not fit this run: {}; start over with --force", e.what()));
    }
    if (!opt.quiet)
      fmt::print(stderr, "inject: resumed from {} after {} of {} levels ({} steps)\n",
                 (opt.out / io::kCheckpointName).string(), loop.levels_done(), ls.levels_Q.size(), loop.timings().steps);
  }
  try {
    res.summary = loop.run(obs);
  } catch (const InjectInterrupted& e) {
    // the step in progress has ended; the files hold the levels done so far
    nlohmann::json j;
    j["complete"] = false;
    j["interrupted_by_signal"] = e.signal;
    j["levels_done"] = obs.levels_done();
    j["checkpoint"] = io::kCheckpointName;  // `fluidize inject SCENARIO --out DIR --resume` goes on from it
    j["levels"] = ls.levels_Q.size();
    j["packing"] = layer.source;
    j["particles"] = res.particles;
    j["dt_s"] = res.dt;
    if (!opt.scenario.is_null()) j["scenario"] = opt.scenario;
    obs.finish(fmt::format("interrupted by signal {} after {} of {} levels", e.signal, obs.levels_done(),
                           ls.levels_Q.size()));
    io::write_json_atomic(opt.out / "summary.json", j);
    throw;
  }

  // the last checkpoint's write has ended (and its error, if any, stops the run here)
  const double checkpoint_background_s = obs.wait_checkpoint();

  // --- summary --------------------------------------------------------------------------------
  res.json = summary_json(res, layer, c, st.permeability, flow, granular, opt);
  if (c.measure.fields) {
    res.json["cavity_onset_q_star"] = measures.cavity_onset_q();
    res.json["chimney_q_star"] = measures.chimney_q();
  }
  res.json["measure_s"] = measures.measure_seconds();
  res.json["complete"] = true;  // the folder holds a whole run (an interrupted one says false)
  res.json["checkpoints"] = {{"written", obs.checkpoints_written},
                             {"last_bytes", obs.checkpoint_bytes},
                             {"last_write_s", obs.checkpoint_seconds},
                             {"total_write_s", obs.checkpoint_total_s},
                             {"background_write_s", checkpoint_background_s},
                             {"resumed", !opt.resume_state.empty()}};
  io::write_json_atomic(opt.out / "summary.json", res.json);
  {
    // a complete run needs no checkpoint (--resume on it reports the run complete)
    std::error_code ec;
    std::filesystem::remove(opt.out / io::kCheckpointName, ec);
  }
  obs.finish(fmt::format("{} levels, {} steps, peak p* = {:.3f} at q* = {:.3e}", res.summary.levels.size(),
                         res.summary.timings.steps, res.json["peak_p_star"].get<double>(),
                         res.json["peak_q_star"].get<double>()));
  return res;
}

}  // namespace fluidize::coupling
