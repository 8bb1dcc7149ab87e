// `fluidize deposit SCENARIO.toml --out DIR [--quiet] [--json]`: gravitational deposition of a
// random cloud into the initial layer. Writes DIR/packing.csv (fluidize packing v1),
// DIR/summary.json, DIR/series.csv and, when deposit.vtk_interval > 0, DIR/vtk/deposit.pvd with
// its .vtp snapshots. `--help-scenario` prints the scenario reference.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "app/cli.hpp"
#include "core/params.hpp"
#include "core/progress.hpp"
#include "dem/deposit.hpp"
#include "io/atomic_file.hpp"
#include "io/csv.hpp"
#include "io/packing_file.hpp"
#include "io/scenario.hpp"
#include "io/vtk.hpp"

namespace fluidize::app {

namespace {

io::VtkPolyData particles_vtk(const dem::System& sys) {
  io::VtkPolyData d;
  const std::size_t n = sys.size();
  d.points.assign(sys.positions().begin(), sys.positions().end());
  io::VtkArray rad{"radius", 1, {}}, vel{"velocity", 3, {}}, frc{"force", 3, {}},
      coord{"coordination", 1, {}};
  rad.values.assign(sys.radii().begin(), sys.radii().end());
  vel.values.reserve(3 * n);
  frc.values.reserve(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 v = sys.velocities()[i], f = sys.forces()[i];
    vel.values.insert(vel.values.end(), {v.x, v.y, v.z});
    frc.values.insert(frc.values.end(), {f.x, f.y, f.z});
  }
  for (int c : sys.contact_counts()) coord.values.push_back(c);
  d.point_data = {rad, vel, frc, coord};
  d.field_data = {{"time", sys.time()}};
  return d;
}

}  // namespace

void register_deposit(CLI::App& parent, Action& action) {
  struct Opts {
    std::string scenario, out;
    bool quiet = false, json = false, help_scenario = false;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = parent.add_subcommand(
      "deposit",
      "Gravitational deposition of a random cloud of spheres into a settled layer (periodic or "
      "walled x/z, bottom plane; walls are recorded in the packing header). Writes packing.csv, "
      "summary.json, series.csv (and vtk/ when "
      "deposit.vtk_interval > 0) in --out.");
  cmd->add_option("scenario", o->scenario, "scenario TOML file (see --help-scenario)");
  cmd->add_option("--out", o->out, "output folder (created)");
  cmd->add_flag("--quiet", o->quiet, "no progress line on stderr");
  cmd->add_flag("--json", o->json, "print summary.json on stdout");
  cmd->add_flag("--help-scenario", o->help_scenario,
                "print the scenario keys (unit, default, range) and exit");
  cmd->callback([o, &action] {
    action = [o] {
      if (o->help_scenario) {
        fmt::print("# fluidize deposit scenario keys\n\n{}", schema_markdown(dem::deposit_schema()));
        return 0;
      }
      if (o->scenario.empty())
        throw InputError("option: scenario: a scenario TOML file is required (see --help-scenario)");
      if (o->out.empty()) throw InputError("option: --out: an output folder is required");
      const io::Scenario sc(o->scenario, dem::deposit_schema());
      const dem::DepositParams p = dem::deposit_params(sc);
      const std::filesystem::path out(o->out);
      io::ensure_output_dir(out);

      io::CsvWriter series(out / "series.csv", {"phase", "step", "time_s", "kinetic_J", "kinetic_translation_J", "unbalanced",
                                                "height_m", "top_m", "contacts"});
      std::unique_ptr<io::PvdWriter> pvd;
      if (p.vtk_interval > 0) {
        std::filesystem::create_directories(out / "vtk");
        pvd = std::make_unique<io::PvdWriter>(out / "vtk" / "deposit.pvd");
      }
      Progress progress("deposit", "steps", o->quiet);
      double total_steps = 0.0;
      dem::DepositObserver obs;
      obs.sample = [&](const dem::System& sys, const dem::DepositSample& s) {
        if (total_steps == 0.0) total_steps = 2.0 * p.max_time / sys.dt();
        const double unb = std::isfinite(s.unbalanced) ? s.unbalanced : -1.0;
        series.row({static_cast<double>(s.phase), static_cast<double>(s.step), s.time, s.kinetic,
                    s.kinetic_translation, unb, s.height, s.top, static_cast<double>(s.contacts)});
        progress.update(static_cast<double>(s.step), total_steps,
                        fmt::format("phase {} t={:.3f} s unbalanced={:.3g} H={:.4f} m", s.phase,
                                    s.time, unb, s.height));
      };
      obs.snapshot = [&](const dem::System& sys, long step) {
        const std::string name = fmt::format("deposit_{:09d}.vtp", step);
        io::write_vtp(out / "vtk" / name, particles_vtk(sys));
        pvd->add(sys.time(), name);
      };
      const dem::DepositResult res = dem::deposit(p, obs);
      series.close();
      progress.finish(fmt::format("{} steps, converged={}", res.steps, res.converged));

      io::write_packing(out / "packing.csv", res.packing);
      const double D = dem::mean_diameter(res.packing);
      const double H = dem::layer_height(res.packing);
      double top = 0.0;
      for (std::size_t i = 0; i < res.packing.size(); ++i)
        top = std::max(top, res.packing.centers[i].y + res.packing.radii[i]);
      nlohmann::json j;
      j["N"] = res.packing.size();
      j["porosity"] = dem::layer_porosity(res.packing);
      j["porosity_note"] = "slab from one mean diameter above the bottom to one below H";
      j["H"] = H;
      j["H_over_D"] = H / D;
      j["H_max"] = top;
      j["mean_diameter"] = D;
      j["period_x"] = res.packing.period_x;
      j["period_z"] = res.packing.period_z;
      j["l_over_D"] = res.packing.period_x / D;
      j["s_over_D"] = res.packing.period_z / D;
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
      io::write_json_atomic(out / "summary.json", j);
      if (o->json) fmt::print("{}\n", j.dump(2));
      if (!res.converged)
        fmt::print(stderr,
                   "fluidize deposit: warning: equilibrium criteria not met within deposit.max_time "
                   "(outputs written, summary.json has converged = false)\n");
      return 0;
    };
  });
}

}  // namespace fluidize::app
