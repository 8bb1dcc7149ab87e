// `fluidize bench dem PACKING [--steps N] [--threads T] [--json]`: times DEM steps on a packing
// under (buoyant) gravity with the deposit's contact law, and reports microseconds per
// particle-step with the split neighbour search / contacts / integration.
#include <fmt/format.h>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "app/cli.hpp"
#include "core/error.hpp"
#include "dem/params.hpp"
#include "dem/system.hpp"
#include "io/packing_file.hpp"

namespace fluidize::app {

void register_bench_dem(CLI::App& bench, Action& action) {
  struct Opts {
    std::string packing;
    long steps = 2000;
    long warmup = 200;
    int repeat = 3;
    int threads = 1;
    double friction = 0, damping = 0, young = 0, density = 0, fluid_density = 0, dt_factor = 0, skin = 0;
    bool sort = true;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = bench.add_subcommand(
      "dem", "Time DEM steps on a packing under gravity (periodic x/z, bottom plane, contact law "
             "of `fluidize deposit`); prints us per particle-step and its split");
  cmd->add_option("packing", o->packing, "packing file (fluidize packing v1)")->required();
  cmd->add_option("--steps", o->steps, "timed steps")->check(CLI::Range(1L, 100000000L))
      ->capture_default_str();
  cmd->add_option("--warmup", o->warmup, "untimed steps before timing")
      ->check(CLI::Range(0L, 100000000L))->capture_default_str();
  cmd->add_option("--repeat", o->repeat, "timed repeats of --steps; the fastest is reported")
      ->check(CLI::Range(1, 1000))->capture_default_str();
  cmd->add_option("--threads", o->threads, "OpenMP threads")->check(CLI::Range(1, 256))
      ->capture_default_str();
  // the material options take the meaning, default and range of the scenario keys
  add_param_option(cmd, "--friction", dem::contact_table(), "contact.friction_deg", o->friction);
  add_param_option(cmd, "--damping", dem::damping_table(), "contact.local_damping", o->damping);
  add_param_option(cmd, "--young", dem::contact_table(), "contact.young", o->young);
  add_param_option(cmd, "--density", dem::particles_table(), "particles.density", o->density);
  add_param_option(cmd, "--fluid-density", dem::buoyancy_table(), "fluid.density", o->fluid_density);
  add_param_option(cmd, "--dt-factor", dem::time_table(), "time.dt_factor", o->dt_factor);
  add_param_option(cmd, "--skin", dem::neighbour_table(), "neighbour.skin", o->skin);
  cmd->add_flag("!--no-sort", o->sort, "keep the file's particle order (default: sort by cells)");
  cmd->add_flag("--json", o->json, "print a JSON summary on stdout");
  cmd->callback([o, &action] {
    action = [o] {
      if (!(o->fluid_density < o->density))
        throw bad_input("option", "--fluid-density", format_number(o->fluid_density),
                        fmt::format("must be below --density = {}", format_number(o->density)));
      Packing p = io::read_packing(o->packing);
      double rmax = 0.0;
      for (double r : p.radii) rmax = std::max(rmax, r);
      if (o->sort) dem::sort_spatially(p, 2.0 * rmax);
      dem::SystemConfig cfg;
      cfg.density = o->density;
      cfg.fluid_density = o->fluid_density;
      cfg.contact.young = o->young;
      cfg.contact.friction_deg = o->friction;
      cfg.local_damping = o->damping;
      cfg.dt_factor = o->dt_factor;
      cfg.skin = o->skin;
      cfg.threads = o->threads;
      dem::System sys(p, cfg);
      sys.run(o->warmup);
      auto cpu_now = [] {
        timespec ts{};
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
        return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
      };
      double wall = std::numeric_limits<double>::infinity(), cpu = 0.0;
      std::vector<double> walls;
      dem::StepTimings tm;
      for (int rep = 0; rep < o->repeat; ++rep) {
        sys.reset_timings();
        const double c0 = cpu_now();
        const auto t0 = std::chrono::steady_clock::now();
        sys.run(o->steps);
        const double w =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        walls.push_back(w);
        if (w < wall) {
          wall = w;
          cpu = cpu_now() - c0;
          tm = sys.timings();
        }
      }
      const double ps = static_cast<double>(sys.size()) * static_cast<double>(o->steps);
      const double us = wall / ps * 1e6;
      nlohmann::json j;
      j["packing"] = o->packing;
      j["N"] = sys.size();
      j["steps"] = o->steps;
      j["threads"] = o->threads;
      j["dt"] = sys.dt();
      j["wall_s"] = wall;
      j["wall_s_repeats"] = walls;
      j["cpu_s"] = cpu;
      j["cpu_us_per_particle_step"] = cpu / ps * 1e6;
      j["us_per_particle_step"] = us;
      j["split_us_per_particle_step"] = {{"neighbour", tm.neighbour_s / ps * 1e6},
                                         {"contacts", tm.contacts_s / ps * 1e6},
                                         {"integration", tm.integration_s / ps * 1e6}};
      j["neighbour_s"] = tm.neighbour_s;
      j["contacts_s"] = tm.contacts_s;
      j["integration_s"] = tm.integration_s;
      j["rebuilds"] = tm.rebuilds;
      j["pair_contacts"] = sys.pair_contact_count();
      j["list_entries"] = sys.neighbour_entries();
      j["unbalanced"] = sys.unbalanced_force();
      j["kinetic_energy"] = sys.kinetic_energy();
      if (o->json) {
        fmt::print("{}\n", j.dump(2));
      } else {
        fmt::print("bench dem: N={} steps={} threads={} dt={:.3e} s\n", sys.size(), o->steps,
                   o->threads, sys.dt());
        fmt::print("  {:.4f} us per particle-step (neighbour {:.4f}, contacts {:.4f}, integration {:.4f})\n",
                   us, tm.neighbour_s / ps * 1e6, tm.contacts_s / ps * 1e6,
                   tm.integration_s / ps * 1e6);
        fmt::print("  fastest of {} repeats; process CPU time {:.4f} us per particle-step\n",
                   o->repeat, cpu / ps * 1e6);
        fmt::print("  rebuilds {}  pair contacts {}  list entries {}  unbalanced {:.3g}\n",
                   tm.rebuilds, sys.pair_contact_count(), sys.neighbour_entries(),
                   sys.unbalanced_force());
      }
      return 0;
    };
  });
}

}  // namespace fluidize::app
