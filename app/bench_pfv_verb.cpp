// `fluidize bench pfv PACKING [--repeat N] [--steps M] [--solver cholmod|pcg]
// [--precision double|single] [--tolerance T] [--redraw F] [--cold MB] [--json]`: times
// the PFV phases on a packing: one remesh (triangulation, geometry + conductances,
// factorization) and one coupled step (volume rates from velocities, one solve, forces), with a
// band injection a* = 0.1 at the box centre. Minimum over the repeats.
#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "app/cli.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"
#include "io/packing_file.hpp"
#include "pfv/flow.hpp"

namespace fluidize::app {

void register_bench_pfv(CLI::App& bench, Action& action) {
  struct Opts {
    std::string packing;
    int repeat = 3;
    int steps = 50;
    std::string solver, ordering, precision;
    double tolerance = -1.0;
    double redraw = 1.0;
    bool json = false;
    double cold_mb = 0.0;
    double jitter = 0.0;
    double reuse = -1.0;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = bench.add_subcommand(
      "pfv", "Time the PFV phases on a packing: triangulate, geometry, factorize (one remesh) and "
             "volume rates + solve + forces (one step); minimum over repeats");
  cmd->add_option("packing", o->packing, "packing file (fluidize packing v1)")->required();
  cmd->add_option("--repeat", o->repeat, "remeshes timed")->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--steps", o->steps, "steps timed per remesh")->check(CLI::Range(1, 100000))
      ->capture_default_str();
  add_choice_option(cmd, "--solver", pfv::fluid_table(), "fluid.solver", o->solver);
  add_choice_option(cmd, "--ordering", pfv::model_table(), "pfv.ordering", o->ordering);
  add_choice_option(cmd, "--precision", pfv::fluid_table(), "fluid.factor_precision", o->precision);
  cmd->add_option("--tolerance", o->tolerance,
                  "fluid.solve_tolerance of the single-precision solve (default: the model's)")
      ->check(CLI::Range(1e-14, 1e-4));
  cmd->add_option("--redraw", o->redraw,
                  "fraction of the random sphere velocities redrawn at each step, v = (1 - F) v + F u "
                  "(1: new velocities every step; small: consecutive right-hand sides close, as in a "
                  "coupled run, where the single-precision solve starts from the last pressure)")
      ->check(CLI::Range(0.0, 1.0))->capture_default_str();
  cmd->add_option("--cold", o->cold_mb,
                  "MB of other data read after every step, as the DEM and the forces do between two "
                  "solves of a coupled run (0: the factor stays warm in the caches)")
      ->check(CLI::Range(0.0, 4096.0))->capture_default_str();
  cmd->add_option("--jitter", o->jitter,
                  "before each remesh after the first, move every sphere by a uniform random vector of "
                  "up to this many mean diameters per axis (the pore graph then changes between remeshes, "
                  "as in a run; 0: the same packing every time)")
      ->check(CLI::Range(0.0, 1.0))->capture_default_str();
  cmd->add_option("--ordering-reuse", o->reuse,
                  "pfv.ordering_reuse: fill growth allowed before a fresh ordering (0: order afresh every "
                  "remesh; default: the model's)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_flag("--json", o->json, "print a JSON summary on stdout");
  cmd->callback([o, &action] {
    action = [o] {
      const Packing p = io::read_packing(o->packing);
      pfv::FlowParams params;
      OptionValues names;  // the names parsed into the enums by the tables
      names.v = {{"fluid.solver", o->solver}, {"pfv.ordering", o->ordering},
                 {"fluid.factor_precision", o->precision}};
      if (o->tolerance > 0.0) names.v["fluid.solve_tolerance"] = o->tolerance;
      if (o->reuse >= 0.0) names.v["pfv.ordering_reuse"] = o->reuse;
      pfv::fluid_table().read(names, params);
      pfv::model_table().read(names, params);
      pfv::FlowSolver flow(params);
      const double inf = std::numeric_limits<double>::infinity();
      double tri = inf, geo = inf, fac = inf, remesh = inf, rates = inf, solve = inf, forces = inf,
             step = inf;
      double tri_c = inf, geo_c = inf, fac_c = inf, remesh_c = inf, step_c = inf;
      Rng rng(1);
      std::vector<Vec3> v(p.size());
      // --cold: a buffer read (and touched, so the reads are not optimized away) between steps
      std::vector<double> other(static_cast<std::size_t>(o->cold_mb * 131072.0), 0.0);
      double sink = 0.0;
      std::vector<Vec3> centers(p.centers.begin(), p.centers.end());
      double mean_d = 0.0;
      for (double r : p.radii) mean_d += 2.0 * r / static_cast<double>(p.radii.size());
      Rng jrng(7);
      // sums over the remeshes after the first (those that can keep the ordering)
      double later_cpu = 0.0, later_fac_cpu = 0.0, later_analyse = 0.0, later_fill = 0.0, kept = 0.0;
      long reused = 0;
      long iterations = 0, solves = 0;
      int max_iterations = 0;
      for (int r = 0; r < o->repeat; ++r) {
        if (r > 0 && o->jitter > 0.0) {
          const double a = o->jitter * mean_d;
          for (std::size_t i = 0; i < centers.size(); ++i) {
            centers[i] += Vec3{jrng.uniform(-a, a), jrng.uniform(-a, a), jrng.uniform(-a, a)};
            centers[i].y = std::max(centers[i].y, 0.5 * p.radii[i]);  // above the bottom
          }
        }
        flow.remesh(centers, p.radii, {p.period_x, p.period_z, 0.0});
        const auto& t = flow.timings();
        if (r > 0) {
          later_cpu += t.triangulate_cpu_s + t.geometry_cpu_s + t.factorize_cpu_s;
          later_fac_cpu += t.factorize_cpu_s;
          later_analyse += t.analyse_cpu_s;
          later_fill += t.factor_nnz;
          kept += t.pores_kept;
          reused += t.ordering_reused ? 1 : 0;
        }
        tri = std::min(tri, t.triangulate_s);
        geo = std::min(geo, t.geometry_s);
        fac = std::min(fac, t.factorize_s);
        remesh = std::min(remesh, t.triangulate_s + t.geometry_s + t.factorize_s);
        tri_c = std::min(tri_c, t.triangulate_cpu_s);
        geo_c = std::min(geo_c, t.geometry_cpu_s);
        fac_c = std::min(fac_c, t.factorize_cpu_s);
        remesh_c = std::min(remesh_c, t.triangulate_cpu_s + t.geometry_cpu_s + t.factorize_cpu_s);
        flow.set_injection({pfv::Aperture::band, 0.5 * p.period_x, 0, 0.1 * p.period_x, 1e-4});
        for (int s = 0; s < o->steps; ++s) {
          for (auto& x : v) {
            const Vec3 u{rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3)};
            x = o->redraw == 1.0 ? u : (1.0 - o->redraw) * x + o->redraw * u;
          }
          flow.set_velocities(v);
          flow.solve();
          flow.compute_forces();
          for (std::size_t q = 0; q < other.size(); q += 8) sink += (other[q] += 1.0);
          iterations += t.solve_iterations;
          ++solves;
          max_iterations = std::max(max_iterations, t.solve_iterations);
          rates = std::min(rates, t.rates_s);
          solve = std::min(solve, t.solve_s);
          forces = std::min(forces, t.forces_s);
          step = std::min(step, t.rates_s + t.solve_s + t.forces_s);
          step_c = std::min(step_c, t.rates_cpu_s + t.solve_cpu_s + t.forces_cpu_s);
        }
      }
      if (!(sink >= 0.0)) throw std::logic_error("bench pfv: the --cold buffer was not read");
      if (o->json) {
        nlohmann::json j;
        j["spheres"] = p.size();
        j["cells"] = flow.pores();
        j["throats"] = flow.throats();
        j["solver"] = o->solver;
        j["ordering"] = o->ordering;
        j["repeat"] = o->repeat;
        j["steps"] = o->steps;
        j["cold_mb"] = o->cold_mb;
        j["triangulate_s"] = tri;
        j["geometry_s"] = geo;
        j["factorize_s"] = fac;
        j["remesh_s"] = remesh;
        j["rates_ms"] = 1e3 * rates;
        j["solve_ms"] = 1e3 * solve;
        j["precision"] = o->precision;
        j["redraw"] = o->redraw;
        j["iterations_per_solve"] = static_cast<double>(iterations) / static_cast<double>(solves);
        j["max_iterations"] = max_iterations;
        j["forces_ms"] = 1e3 * forces;
        j["step_ms"] = 1e3 * step;
        j["triangulate_cpu_s"] = tri_c;
        j["geometry_cpu_s"] = geo_c;
        j["factorize_cpu_s"] = fac_c;
        j["remesh_cpu_s"] = remesh_c;
        j["step_cpu_ms"] = 1e3 * step_c;
        j["analyse_cpu_s"] = flow.timings().analyse_cpu_s;
        j["factor_nnz"] = flow.timings().factor_nnz;
        j["factor_flops"] = flow.timings().factor_flops;
        j["jitter_d"] = o->jitter;
        if (o->repeat > 1) {
          const double n = o->repeat - 1;
          j["later_remeshes"] = {{"count", o->repeat - 1}, {"mean_cpu_s", later_cpu / n},
                                 {"mean_factorize_cpu_s", later_fac_cpu / n},
                                 {"mean_analyse_cpu_s", later_analyse / n}, {"mean_factor_nnz", later_fill / n},
                                 {"mean_pores_kept", kept / n}, {"orderings_reused", reused}};
        }
        fmt::print("{}\n", j.dump(2));
      } else {
        fmt::print("spheres {}  pores {}  throats {}  solver {}  (min of {} remeshes x {} steps)\n",
                   p.size(), flow.pores(), flow.throats(), o->solver, o->repeat, o->steps);
        fmt::print("remesh {:.4f} s = triangulate {:.4f} + geometry {:.4f} + factorize {:.4f}\n",
                   remesh, tri, geo, fac);
        fmt::print("step {:.3f} ms = rates {:.3f} + solve {:.3f} + forces {:.3f}\n", 1e3 * step,
                   1e3 * rates, 1e3 * solve, 1e3 * forces);
        if (iterations > 0)
          fmt::print("precision {}: {:.2f} CG iterations per solve (max {}), redraw {}\n", o->precision,
                     static_cast<double>(iterations) / static_cast<double>(solves), max_iterations, o->redraw);
        fmt::print("process CPU: remesh {:.4f} s (triangulate {:.4f}, geometry {:.4f}, factorize "
                   "{:.4f}), step {:.3f} ms\n", remesh_c, tri_c, geo_c, fac_c, 1e3 * step_c);
        if (o->repeat > 1) {
          const double n = o->repeat - 1;
          fmt::print("remeshes 2..{} (jitter {} D): mean CPU {:.4f} s, factorize {:.4f} (ordering + analysis "
                     "{:.4f}), factor entries {:.3g}, pores kept {:.3f}, orderings reused {}\n",
                     o->repeat, o->jitter, later_cpu / n, later_fac_cpu / n, later_analyse / n, later_fill / n,
                     kept / n, reused);
        }
      }
      return 0;
    };
  });
}

}  // namespace fluidize::app
