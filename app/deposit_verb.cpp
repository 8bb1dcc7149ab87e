// `fluidize deposit SCENARIO.toml --out DIR [--quiet] [--json]`: gravitational deposition of a
// random cloud into the initial layer. Writes DIR/packing.csv (fluidize packing v1),
// DIR/summary.json, DIR/series.csv and, when deposit.vtk_interval > 0, DIR/vtk/deposit.pvd with
// its .vtp snapshots. `--help-scenario` prints the scenario reference; `--set section.key=value`
// overrides a key of the scenario (and of the files it extends).
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "app/cli.hpp"
#include "app/verbs.hpp"
#include "core/params.hpp"
#include "core/progress.hpp"
#include "core/version.hpp"
#include "dem/deposit.hpp"
#include "io/atomic_file.hpp"
#include "io/columns.hpp"
#include "io/csv.hpp"
#include "io/packing_file.hpp"
#include "io/scenario.hpp"
#include "io/vtk.hpp"
#include "measure/bed.hpp"

namespace fluidize::app {

namespace {

io::VtkPolyData particles_vtk(const dem::System& sys) {
  io::VtkPolyData d;
  const std::size_t n = sys.size();
  d.points.assign(sys.positions().begin(), sys.positions().end());
  io::VtkArray id{"id", 1, {}}, rad{"radius_m", 1, {}}, vel{"velocity_m_per_s", 3, {}}, spin{"spin_rad_per_s", 3, {}},
      frc{"force_N", 3, {}}, coord{"coordination", 1, {}};
  rad.values.assign(sys.radii().begin(), sys.radii().end());
  vel.values.reserve(3 * n);
  frc.values.reserve(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 v = sys.velocities()[i], f = sys.forces()[i], w = sys.angular_velocities()[i];
    id.values.push_back(static_cast<double>(i));
    vel.values.insert(vel.values.end(), {v.x, v.y, v.z});
    spin.values.insert(spin.values.end(), {w.x, w.y, w.z});
    frc.values.insert(frc.values.end(), {f.x, f.y, f.z});
  }
  for (int c : sys.contact_counts()) coord.values.push_back(c);
  d.point_data = {id, rad, vel, spin, frc, coord};
  d.field_data = {{"time_s", sys.time()}};
  return d;
}

/// The layer measures of the summary (measure/bed.hpp): surface height with columns of one mean
/// diameter, porosity of the slab from one diameter above the bottom to one below that height.
double layer_height(const Packing& p) {
  return measure::bed_height(p.centers, p.radii, p.period_x, p.period_z, measure::mean_diameter(p.radii));
}

nlohmann::json deposit_summary(const dem::DepositParams& p, const dem::DepositResult& res, const io::Scenario& sc) {
  const Packing& pk = res.packing;
  const double D = measure::mean_diameter(pk.radii);
  const double H = layer_height(pk);
  double top = 0.0;
  for (std::size_t i = 0; i < pk.size(); ++i) top = std::max(top, pk.centers[i].y + pk.radii[i]);
  nlohmann::json j;
  j["fluidize_version"] = kVersion;
  j["N"] = pk.size();
  j["porosity_volume"] = measure::layer_porosity(pk.centers, pk.radii, pk.period_x, pk.period_z);
  j["porosity_note"] = "slab from one mean diameter above the bottom to one below H";
  j["H"] = H;
  j["H_over_D"] = H / D;
  j["H_max"] = top;
  j["mean_diameter"] = D;
  j["period_x"] = pk.period_x;
  j["period_z"] = pk.period_z;
  j["l_over_D"] = pk.period_x / D;
  j["s_over_D"] = pk.period_z / D;
  j["coordination"] = res.coordination;
  j["steps"] = res.steps;
  j["simulated_time_s"] = res.time;
  j["wall_time_s"] = res.wall_s;
  j["dt"] = res.dt;
  j["converged"] = res.converged;
  j["unbalanced"] = std::isfinite(res.unbalanced) ? res.unbalanced : -1.0;
  j["kinetic_energy"] = res.kinetic;
  j["max_overlap_over_radius"] = res.max_overlap;
  j["bottom_lift"] = res.bottom_lift;
  j["friction_deg"] = p.system.contact.friction_deg;
  j["deposit_friction_deg"] = p.friction_deg;
  j["seed"] = p.seed;
  j["threads"] = p.system.threads;
  j["timings_s"] = {{"neighbour", res.timings.neighbour_s},
                    {"contacts", res.timings.contacts_s},
                    {"integration", res.timings.integration_s},
                    {"rebuilds", res.timings.rebuilds}};
  j["scenario"] = sc.record();
  return j;
}

/// Runs the protocol with its outputs: series.csv, the VTK series, the progress line.
dem::DepositResult deposit_with_outputs(const dem::DepositParams& p, const std::filesystem::path& out, bool quiet,
                                        const Poll& poll) {
  io::CsvWriter series(out / "series.csv", io::columns::deposit_series().names());
  std::unique_ptr<io::PvdWriter> pvd;
  if (p.vtk_interval > 0) {
    std::filesystem::create_directories(out / "vtk");
    pvd = std::make_unique<io::PvdWriter>(out / "vtk" / "deposit.pvd");
  }
  Progress progress("deposit", "steps", quiet);
  double total_steps = 0.0;
  dem::DepositObserver obs;
  obs.sample = [&](const dem::System& sys, const dem::DepositSample& s) {
    if (poll) poll();
    if (total_steps == 0.0) total_steps = 2.0 * p.max_time / sys.dt();
    const double unb = std::isfinite(s.unbalanced) ? s.unbalanced : -1.0;
    const double height = layer_height(sys.packing());
    series.row({static_cast<double>(s.phase), static_cast<double>(s.step), s.time, s.kinetic,
                s.kinetic_translation, unb, height, s.top, static_cast<double>(s.contacts)});
    progress.update(static_cast<double>(s.step), total_steps,
                    fmt::format("phase {} t={:.3f} s unbalanced={:.3g} H={:.4f} m", s.phase, s.time, unb, height));
  };
  obs.snapshot = [&](const dem::System& sys, long step) {
    const std::string name = fmt::format("deposit_{:09d}.vtp", step);
    io::write_vtp(out / "vtk" / name, particles_vtk(sys), p.vtk_ascii ? io::VtkFormat::ascii : io::VtkFormat::binary);
    pvd->add(sys.time(), name);
  };
  dem::DepositResult res = dem::deposit(p, obs);
  series.close();
  progress.finish(fmt::format("{} steps, converged={}", res.steps, res.converged));
  return res;
}

}  // namespace

nlohmann::json deposit_run(const io::Scenario& sc, const std::filesystem::path& out, bool quiet, const Poll& poll) {
  const dem::DepositParams p = dem::deposit_params(sc);
  io::ensure_output_dir(out);
  const dem::DepositResult res = deposit_with_outputs(p, out, quiet, poll);
  io::write_packing(out / "packing.csv", res.packing);
  const nlohmann::json j = deposit_summary(p, res, sc);
  io::write_json_atomic(out / "summary.json", j);
  if (!res.converged)
    fmt::print(stderr,
               "fluidize deposit: warning: equilibrium criteria not met within deposit.max_time "
               "(outputs written, summary.json has converged = false)\n");
  return j;
}

void register_deposit(CLI::App& parent, Action& action) {
  auto o = std::make_shared<ScenarioOptions>();
  auto* cmd = parent.add_subcommand(
      "deposit",
      "Gravitational deposition of a random cloud of spheres into a settled layer (periodic or "
      "walled x/z, bottom plane; walls are recorded in the packing header). Writes packing.csv, "
      "summary.json, series.csv (and vtk/ when "
      "deposit.vtk_interval > 0) in --out.");
  add_scenario_options(cmd, *o);
  cmd->callback([o, &action] {
    action = [o] {
      if (print_help_or_check(*o, dem::deposit_schema(), "# fluidize deposit scenario keys")) return 0;
      const io::Scenario sc(o->file, dem::deposit_schema(), o->overrides());
      if (sc.none_given() && !o->quiet)
        fmt::print(stderr, "fluidize deposit: note: {} sets no key: every key takes its default (the paper's "
                           "layer; see --help-scenario)\n", o->file);
      const nlohmann::json j = deposit_run(sc, o->out, o->quiet);
      if (o->json) fmt::print("{}\n", j.dump(2));
      return 0;
    };
  });
}

}  // namespace fluidize::app
