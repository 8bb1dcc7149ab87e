// `fluidize bench measure PACKING [--repeat N] [--volumes FILE.csv] [--json]`: times the level-end
// measures on a packing: power (Laguerre) cells of the packing as read (triangulation + flag
// sums), Love-Weber stress
// moments, one coarse-grained map (solid fraction), and all the maps of a level (measure_level
// on a snapshot of the packing with its contacts from one DEM step and its pore network, both
// not timed). Minimum over the repeats. --volumes writes the per-sphere cell volumes (the
// YADE TesselationWrapper comparison of bench/peers/measure_side_by_side).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "app/cli.hpp"
#include "core/constants.hpp"
#include "dem/system.hpp"
#include "io/csv.hpp"
#include "io/packing_file.hpp"
#include "io/snapshot.hpp"
#include "measure/bed.hpp"
#include "measure/coarse.hpp"
#include "measure/level.hpp"
#include "measure/particles.hpp"
#include "pfv/flow.hpp"
#include "pfv/tessellation.hpp"

namespace fluidize::app {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

void register_bench_measure(CLI::App& bench, Action& action) {
  struct Opts {
    std::string packing, volumes;
    int repeat = 3;
    double ghost_band = 2.5;
    int threads = 1;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = bench.add_subcommand(
      "measure", "Time the level-end measures on a packing: power cells, Love-Weber stress, one "
                 "coarse-grained map, all the maps of a level; minimum over repeats");
  cmd->add_option("packing", o->packing, "packing file (fluidize packing v1)")->required();
  cmd->add_option("--repeat", o->repeat, "repeats timed")->check(CLI::Range(1, 1000))->capture_default_str();
  cmd->add_option("--ghost-band", o->ghost_band, "ghost band of the power cells [max diameters]")
      ->check(in_range(1.0, 10.0))->capture_default_str();
  cmd->add_option("--threads", o->threads, "threads of the coarse-grained maps (the same maps for any count)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option("--volumes", o->volumes, "write x,y,z,radius,volume per sphere to this CSV");
  cmd->add_flag("--json", o->json, "print a JSON summary on stdout");
  cmd->callback([o, &action] {
    action = [o] {
      const Packing p = io::read_packing(o->packing);
      const double D = measure::mean_diameter(p.radii);
      // contacts of the packing as it lies (one DEM step under its buoyant weight) and its pores
      dem::SystemConfig sc;
      sc.fluid_density = 850.0;
      sc.boundaries.periodic_x = p.periodic_x;
      sc.boundaries.periodic_z = p.periodic_z;
      dem::System sys(p, sc);
      sys.step();
      io::Snapshot s;
      s.position.assign(sys.positions().begin(), sys.positions().end());
      s.radius.assign(sys.radii().begin(), sys.radii().end());
      s.velocity.assign(p.size(), Vec3{});
      s.mean_velocity = s.velocity;
      s.mean_speed.assign(p.size(), 0.0);
      s.fluid_force = s.velocity;
      for (const auto& c : sys.contacts()) {
        s.contact_i.push_back(c.i);
        s.contact_j.push_back(c.j);
        s.contact_force.push_back(c.force);
        s.contact_branch.push_back(c.branch);
        s.contact_point.push_back(c.point);
      }
      pfv::FlowParams fp;
      fp.ghost_band = std::max(fp.ghost_band, o->ghost_band);
      pfv::FlowSolver flow(fp);
      flow.remesh(s.position, s.radius, {p.period_x, p.period_z, 0.0, p.periodic_x, p.periodic_z});
      const pfv::PoreNetwork net = flow.network();
      s.pore_center = net.pore_center;
      s.pore_volume = net.pore_volume;
      s.pore_pressure = net.pore_pressure;
      s.pore_kind.assign(net.pore_kind.begin(), net.pore_kind.end());
      s.period_x = p.period_x;
      s.period_z = p.period_z;
      s.periodic_x = p.periodic_x;
      s.periodic_z = p.periodic_z;
      s.top = flow.top();
      s.height = measure::bed_height(s.position, s.radius, p.period_x, p.period_z, 2 * D);
      double vs = 0.0;
      for (double r : s.radius) vs += 4.0 / 3.0 * kPi * r * r * r;
      s.sigma0 = (2230.0 - 850.0) * 9.81 * vs / (p.period_x * p.period_z);
      s.diameter = D;
      s.shape = "band";
      s.width = 0.1 * p.period_x;
      s.x0 = 0.5 * p.period_x;
      s.qk_pfv_star = 0.5;
      const measure::ContactArrays ca{s.contact_i, s.contact_j, s.contact_force, s.contact_point};

      const double inf = std::numeric_limits<double>::infinity();
      double tri = inf, cells = inf, lw = inf, one_map = inf, level_cells = inf, level_maps = inf, level = inf;
      pfv::PowerCells pc;
      measure::MeasureParams mp;
      mp.threads = o->threads;
      mp.ghost_band = o->ghost_band;
      for (int r = 0; r < o->repeat; ++r) {
        pc = pfv::power_cells(p.centers, p.radii, {p.period_x, p.period_z, 0.0, p.periodic_x, p.periodic_z},
                              o->ghost_band);  // as read
        tri = std::min(tri, pc.triangulate_s);
        cells = std::min(cells, pc.cells_s);
        auto t0 = Clock::now();
        const auto mom = measure::stress_moments(s.position, ca, p.periodic_x ? p.period_x : 0.0,
                                                 p.periodic_z ? p.period_z : 0.0);
        lw = std::min(lw, seconds_since(t0));
        t0 = Clock::now();
        const auto g = measure::make_grid(p.period_x, p.period_z, pc.top, 0.5 * D, p.periodic_x);
        std::vector<double> v(s.radius.size());
        for (std::size_t i = 0; i < v.size(); ++i) v[i] = 4.0 / 3.0 * kPi * s.radius[i] * s.radius[i] * s.radius[i];
        const auto nu = measure::CoarseGrainer(g, D, s.position).density(v);
        one_map = std::min(one_map, seconds_since(t0));
        if (nu.empty() || mom.empty()) throw std::logic_error("bench measure: empty result");
        t0 = Clock::now();
        const measure::LevelMeasures m = measure::measure_level(s, nullptr, mp);
        level = std::min(level, seconds_since(t0));
        level_cells = std::min(level_cells, m.cells_s);
        level_maps = std::min(level_maps, m.grid_s);
      }
      double sum = 0.0;
      for (double v : pc.volume) sum += v;
      if (!o->volumes.empty()) {
        io::CsvWriter csv(o->volumes, {"x", "y", "z", "radius", "volume"});
        for (std::size_t i = 0; i < s.position.size(); ++i)
          csv.row({p.centers[i].x, p.centers[i].y, p.centers[i].z, p.radii[i], pc.volume[i]});
        csv.close();
      }
      nlohmann::json j;
      j["spheres"] = p.size();
      j["contacts"] = s.contacts();
      j["pores"] = s.pores();
      j["repeat"] = o->repeat;
      j["threads"] = o->threads;
      j["triangulate_s"] = tri;
      j["cells_s"] = cells;
      j["power_cells_s"] = tri + cells;
      j["love_weber_s"] = lw;
      j["one_map_s"] = one_map;
      j["level_cells_s"] = level_cells;
      j["level_maps_s"] = level_maps;  // the wall time of the level beyond its cells (on 2+ threads
                                        // the cells and most maps are built at once)
      j["level_s"] = level;
      j["tiling_error"] = sum / (p.period_x * p.period_z * pc.top) - 1.0;
      j["hidden"] = pc.hidden;
      if (o->json) {
        fmt::print("{}\n", j.dump(2));
      } else {
        fmt::print("spheres {}  contacts {}  pores {}  (min of {} repeats)\n", p.size(), s.contacts(), s.pores(), o->repeat);
        fmt::print("power cells {:.4f} s = triangulate {:.4f} + flags {:.4f}; Love-Weber {:.4f} s\n", tri + cells, tri,
                   cells, lw);
        fmt::print("one map {:.4f} s; a level {:.4f} s: cells + stress {:.4f} s, the rest {:.4f} s; tiling error {:.1e}\n",
                   one_map, level, level_cells, level_maps, sum / (p.period_x * p.period_z * pc.top) - 1.0);
      }
      return 0;
    };
  });
}

}  // namespace fluidize::app
