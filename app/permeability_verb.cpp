// `fluidize permeability PACKING [--viscosity MU] [--json] [--vtk DIR]`: permeability of a frozen
// packing by the PFV model under a uniform upward flux through the whole bottom.
#include <fmt/format.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "app/cli.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/packing_file.hpp"
#include "io/vtk.hpp"
#include "pfv/flow.hpp"

namespace fluidize::app {
namespace {

void write_network_vtk(const std::filesystem::path& dir, const pfv::FlowSolver& flow) {
  io::ensure_output_dir(dir, "--vtk");
  const pfv::PoreNetwork net = flow.network();
  io::VtkPolyData d;
  d.points = net.pore_center;
  io::VtkArray pressure{"pressure_Pa", 1, net.pore_pressure};
  io::VtkArray volume{"volume_m3", 1, net.pore_volume};
  io::VtkArray fluid{"fluid_volume_m3", 1, net.pore_fluid_volume};
  io::VtkArray kind{"kind", 1, {}};
  for (int k : net.pore_kind) kind.values.push_back(k);
  d.point_data = {pressure, volume, fluid, kind};
  io::VtkArray g{"conductance_m3_per_Pa_s", 1, {}}, q{"flux_m3_per_s", 1, {}};
  for (std::size_t t = 0; t < net.throat_pores.size(); ++t) {
    if (net.throat_periodic[t]) continue;  // drawn across the box otherwise
    d.lines.push_back({net.throat_pores[t][0], net.throat_pores[t][1]});
    g.values.push_back(net.throat_conductance[t]);
    q.values.push_back(net.throat_flux[t]);
  }
  d.line_data = {g, q};
  io::write_vtp(dir / "pore_network.vtp", d);
}

}  // namespace

void register_permeability(CLI::App& parent, Action& action) {
  struct Opts {
    std::string packing;
    double viscosity = 0.0183;
    double factor = 1.0;
    bool json = false;
    std::string vtk;
    bool xyzr = false;
    std::string up = "z";
    double period_x = 0.0, period_z = 0.0;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = parent.add_subcommand(
      "permeability",
      "Permeability of a frozen packing by the PFV model: uniform upward flux through the whole "
      "bottom, p = 0 at the packing top; prints K [m^2/(Pa s)], kappa0 = K mu / D^2, porosity, "
      "pore and throat counts and phase timings");
  cmd->add_option("packing", o->packing,
                  "packing file (fluidize packing v1; with --xyzr a YADE `x y z r` export)")
      ->required();
  cmd->add_option("--viscosity", o->viscosity, "fluid viscosity mu [Pa s]")
      ->check(positive("Pa s"))->capture_default_str();
  cmd->add_option("--permeability-factor", o->factor, "factor on every throat conductance [-]")
      ->check(positive())->capture_default_str();
  cmd->add_flag("--json", o->json, "print a JSON summary on stdout");
  cmd->add_option("--vtk", o->vtk, "write the pore network DIR/pore_network.vtp for ParaView");
  cmd->add_flag("--xyzr", o->xyzr, "read a whitespace `x y z r` file (YADE export)");
  cmd->add_option("--up", o->up, "vertical axis of the --xyzr file")
      ->check(CLI::IsMember({"x", "y", "z"}))->capture_default_str();
  cmd->add_option("--period-x", o->period_x, "period along x for --xyzr [m] (0: extent + D)")
      ->check(non_negative("m"))->capture_default_str();
  cmd->add_option("--period-z", o->period_z, "period along z for --xyzr [m] (0: extent + D)")
      ->check(non_negative("m"))->capture_default_str();
  cmd->callback([o, &action] {
    action = [o] {
      const Packing p = o->xyzr ? io::read_xyzr_text(o->packing, o->up[0], o->period_x, o->period_z)
                                : io::read_packing(o->packing);
      if (p.size() < 4)
        throw bad_input(o->packing, "spheres", std::to_string(p.size()), "must be >= 4");
      pfv::FlowParams params;
      params.viscosity = o->viscosity;
      params.permeability_factor = o->factor;
      pfv::FlowSolver flow(params);
      flow.remesh(p.centers, p.radii, {p.period_x, p.period_z, 0.0});
      const double area = p.period_x * p.period_z;
      const double q = 1e-3;  // superficial velocity [m/s]; linear problem
      flow.set_injection({pfv::Aperture::uniform, 0, 0, 0, q * area});
      flow.solve();
      const double dp = flow.inlet_pressure();
      const double h = flow.top();
      double rsum = 0;
      for (double r : p.radii) rsum += r;
      const double d = 2 * rsum / static_cast<double>(p.size());
      const double k = q * h / dp;
      const double kappa0 = k * o->viscosity / (d * d);
      const double n = flow.porosity();
      const double kkc = d * d * n * n * n / (180.0 * o->viscosity * (1 - n) * (1 - n));
      const auto mb = flow.mass_balance();
      const auto& t = flow.timings();
      if (!o->vtk.empty()) write_network_vtk(o->vtk, flow);
      if (o->json) {
        nlohmann::json j;
        j["K"] = k;
        j["kappa0"] = kappa0;
        j["porosity"] = n;
        j["cells"] = flow.pores();
        j["throats"] = flow.throats();
        j["spheres"] = p.size();
        j["free_cells"] = flow.free_pores();
        j["height_m"] = h;
        j["mean_diameter_m"] = d;
        j["viscosity_Pa_s"] = o->viscosity;
        j["inlet_pressure_Pa"] = dp;
        j["K_kozeny_carman"] = kkc;
        j["mass_balance_residual"] = mb.max_residual / (q * area);
        j["triangulate_s"] = t.triangulate_s;
        j["geometry_s"] = t.geometry_s;
        j["factorize_s"] = t.factorize_s;
        j["solve_ms"] = 1e3 * t.solve_s;
        fmt::print("{}\n", j.dump(2));
      } else {
        fmt::print("spheres {}  pores {}  throats {}  porosity {:.4f}  H {:.4g} m  D {:.4g} m\n",
                   p.size(), flow.pores(), flow.throats(), n, h, d);
        fmt::print("K = {:.5g} m^2/(Pa s)  kappa0 = K mu/D^2 = {:.5g}  (Kozeny-Carman K = {:.5g})\n",
                   k, kappa0, kkc);
        fmt::print("timings: triangulate {:.4f} s  geometry {:.4f} s  factorize {:.4f} s  "
                   "solve {:.3f} ms\n",
                   t.triangulate_s, t.geometry_s, t.factorize_s, 1e3 * t.solve_s);
      }
      return 0;
    };
  });
}

}  // namespace fluidize::app
