// `fluidize permeability PACKING [--viscosity MU] [--json] [--vtk DIR]`: permeability of a frozen
// packing by the PFV model under a uniform upward flux through the whole bottom.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "analytic/band.hpp"
#include "app/cli.hpp"
#include "app/verbs.hpp"
#include "core/error.hpp"
#include "core/version.hpp"
#include "io/atomic_file.hpp"
#include "io/columns.hpp"
#include "io/csv.hpp"
#include "io/packing_file.hpp"
#include "io/vtk.hpp"
#include "measure/band_compare.hpp"
#include "pfv/flow.hpp"

namespace fluidize::app {
namespace {

/// Band-injection check (paper figs. 13-14): the same frozen packing with a band a* at the box
/// centre, compared with the analytic field p = (q/K) p*(x*, y*) using the packing's own K.
/// Bin averages (pore-volume weighted) on an nbx x nby grid of (x*, y*); writes them to `csv`
/// and returns the largest relative error away from the inlet (outside |x*| < 0.15 for
/// y* < 0.25) and below y* = 0.75, plus the inlet pressures.
struct BandCheck {
  double max_rel_error = 0, p_inlet_pfv = 0, p_inlet_analytic = 0;
  int bins = 0;
};
BandCheck band_check(pfv::FlowSolver& flow, const Packing& p, double k, double h_eq, double a_star,
                     const std::string& csv) {
  const double x0 = 0.5 * p.period_x, flux = 1e-5;
  flow.set_injection({pfv::Aperture::band, x0, 0.0, a_star * p.period_x, flux});
  flow.solve();
  const double h = h_eq;  // the homogeneous layer equivalent to the packing (see PermeabilityResult)
  const double scale = flux / p.period_z / k;
  const analytic::Band band = analytic::make_band(a_star, h / p.period_x, 1.0, "option");
  const pfv::PoreNetwork net = flow.network();
  const measure::BandBins bins =
      measure::bin_band_comparison(net.pore_center, net.pore_volume, net.pore_pressure,
                                   net.pore_kind, x0, p.period_x, h, scale, band, 32, 12);
  BandCheck out;
  io::CsvWriter writer(csv, io::columns::permeability_band().names());
  for (int by = 0; by < bins.nby; ++by) {
    for (int bx = 0; bx < bins.nbx; ++bx) {
      const auto b = bins.index(bx, by);
      if (!(bins.volume[b] > 0)) continue;
      const double xc = bins.x_centre(bx), yc = bins.y_centre(by);
      const double num = bins.p_numeric[b], an = bins.p_analytic[b];
      const double err = (num - an) / an;
      const bool away = yc < 0.75 && !(std::abs(xc) < 0.15 && yc < 0.25);
      if (away) {
        out.max_rel_error = std::max(out.max_rel_error, std::abs(err));
        ++out.bins;
      }
      writer.row({xc, yc, num, an, err, away ? 1.0 : 0.0});
    }
  }
  writer.close();
  out.p_inlet_pfv = flow.inlet_pressure();
  out.p_inlet_analytic = scale * analytic::band_inlet_pressure(band);
  return out;
}


/// "" for a periodic box, else the walled axes ("x", "z", "xz"), as in the packing header.
std::string walls_of(const Packing& p) {
  return std::string(p.periodic_x ? "" : "x") + (p.periodic_z ? "" : "z");
}

/// Why K_bulk is missing (PermeabilityResult::bulk_fit false).
constexpr const char* kNoBulkFit =
    "no bulk fit: the pores between 0.2 H and 0.7 H lie at one height (a layer one sphere thick, e.g. "
    "coplanar spheres) or their pressure does not fall upwards; K = q H / dp is still the layer's";

void print_text(const Packing& p, const pfv::PermeabilityResult& r) {
  const std::string walls = walls_of(p);
  fmt::print("spheres {}  pores {}  throats {}  porosity {:.4f}  H {:.4g} m  D {:.4g} m  {}\n", p.size(), r.cells,
             r.throats, r.porosity, r.height, r.diameter, walls.empty() ? "periodic box" : "walls in " + walls);
  fmt::print("K = {:.5g} m^2/(Pa s)  kappa0 = K mu/D^2 = {:.5g}  (Kozeny-Carman K = {:.5g})\n", r.K, r.kappa0,
             r.K_kozeny_carman);
  if (r.bulk_fit)
    fmt::print("K_bulk = {:.5g} m^2/(Pa s)  equivalent height {:.4g} m\n", r.K_bulk, r.height_equivalent);
  else
    fmt::print("K_bulk: none ({})\n", kNoBulkFit);
  const auto& t = r.timings;
  fmt::print("timings: triangulate {:.4f} s  geometry {:.4f} s  factorize {:.4f} s  solve {:.3f} ms\n",
             t.triangulate_s, t.geometry_s, t.factorize_s, 1e3 * t.solve_s);
}

}  // namespace

nlohmann::json permeability_json(const Packing& p, const pfv::PermeabilityResult& r, double viscosity) {
  nlohmann::json j;
  j["fluidize_version"] = kVersion;
  j["K"] = r.K;
  j["kappa0"] = r.kappa0;
  j["porosity_pfv"] = r.porosity;
  j["porosity_note"] =
      "pore model: fluid volume / volume of all pores, from the bottom to the top plane (the free surface "
      "region included, hence above the deposit's slab porosity)";
  j["cells"] = r.cells;
  j["throats"] = r.throats;
  j["spheres"] = p.size();
  j["walls"] = walls_of(p);
  j["free_cells"] = r.free_cells;
  j["height_m"] = r.height;
  j["mean_diameter_m"] = r.diameter;
  j["viscosity_Pa_s"] = viscosity;
  j["inlet_pressure_Pa"] = r.inlet_pressure;
  j["K_kozeny_carman"] = r.K_kozeny_carman;
  // a layer without a bulk (one sphere thick) has no bulk fit: null, and why
  j["K_bulk"] = r.bulk_fit ? nlohmann::json(r.K_bulk) : nlohmann::json(nullptr);
  j["height_equivalent_m"] = r.bulk_fit ? nlohmann::json(r.height_equivalent) : nlohmann::json(nullptr);
  if (!r.bulk_fit) j["K_bulk_note"] = kNoBulkFit;
  j["mass_balance_residual"] = r.mass_residual;
  j["triangulate_s"] = r.timings.triangulate_s;
  j["geometry_s"] = r.timings.geometry_s;
  j["factorize_s"] = r.timings.factorize_s;
  j["solve_ms"] = 1e3 * r.timings.solve_s;
  return j;
}


void register_permeability(CLI::App& parent, Action& action) {
  struct Opts {
    std::string packing;
    pfv::FlowParams params;
    bool json = false;
    std::string vtk;
    bool vtk_ascii = false;
    bool xyzr = false;
    std::string up = "z";
    double period_x = 0.0, period_z = 0.0;
    double band = 0.0;
    std::string band_csv;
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
  add_param_option(cmd, "--viscosity", pfv::fluid_table(), "fluid.viscosity", o->params.viscosity);
  add_param_option(cmd, "--permeability-factor", pfv::fluid_table(), "fluid.permeability_factor",
                   o->params.permeability_factor);
  cmd->add_flag("--json", o->json, "print a JSON summary on stdout");
  cmd->add_option("--vtk", o->vtk,
                  "write the pore network for ParaView: DIR/pore_network.vtp (pores as points, throats as lines) "
                  "and DIR/pores.vtu (pores as tetrahedra, pressure per cell)");
  cmd->add_flag("--vtk-ascii", o->vtk_ascii, "write the VTK arrays as ASCII text (default: raw binary, appended)");
  cmd->add_option("--band-check", o->band_csv,
                  "also inject through a band a* (--band) at the box centre and write the "
                  "bin-averaged PFV vs analytic pressures to this CSV");
  cmd->add_option("--band", o->band, "aperture a* = a / l of --band-check [-]")
      ->check(in_range(0, 1, true, false))->default_val(0.1);
  cmd->add_flag("--xyzr", o->xyzr, "read a whitespace `x y z r` file (YADE export)");
  cmd->add_option("--up", o->up, "vertical axis of the --xyzr file")
      ->check(CLI::IsMember({"x", "y", "z"}))->capture_default_str();
  cmd->add_option("--period-x", o->period_x, "period along x for --xyzr [m] (required with --xyzr)")
      ->check(positive("m"));
  cmd->add_option("--period-z", o->period_z, "period along z for --xyzr [m] (required with --xyzr)")
      ->check(positive("m"));
  cmd->add_option("--threads", o->params.threads, "OpenMP threads [-], in [1, 256]; default 1")
      ->check(CLI::Range(1, 256))->default_val(1);
  cmd->callback([o, &action] {
    action = [o] {
      if (o->xyzr) {
        // the box of an `x y z r` file is not in the file: a guess from the extent of the
        // centres gave K 11x off on a YADE packing, so the periods must be given
        if (!(o->period_x > 0)) throw bad_input("option", "--period-x", "(missing)", "is required with --xyzr (the box width, m)");
        if (!(o->period_z > 0)) throw bad_input("option", "--period-z", "(missing)", "is required with --xyzr (the box depth, m)");
      } else {
        for (const auto& [flag, given] : {std::pair{"--period-x", o->period_x > 0}, std::pair{"--period-z", o->period_z > 0}})
          if (given) throw bad_input("option", flag, "(given)", "applies to --xyzr files only (a v1 packing has its periods in its header)");
        if (o->up != "z") throw bad_input("option", "--up", o->up, "applies to --xyzr files only");
      }
      // output locations are checked before any work, the --vtk folder made once the packing is read
      std::error_code ec;
      if (!o->vtk.empty() && std::filesystem::exists(o->vtk, ec) && !std::filesystem::is_directory(o->vtk, ec))
        throw bad_input("option", "--vtk", o->vtk, "must be a folder (it names a file)");
      if (!o->band_csv.empty()) {
        const auto csv_dir = std::filesystem::path(o->band_csv).parent_path();
        if (!csv_dir.empty() && !std::filesystem::is_directory(csv_dir))
          throw bad_input("option", "--band-check", o->band_csv, "its directory must exist");
      }
      const Packing p = o->xyzr ? io::read_xyzr_text(o->packing, o->up[0], o->period_x, o->period_z)
                                : io::read_packing(o->packing);
      if (p.size() < 4)
        throw bad_input(o->packing, "spheres", std::to_string(p.size()), "must be >= 4");
      if (!o->vtk.empty()) io::ensure_output_dir(o->vtk, "--vtk");
      pfv::FlowSolver flow(o->params);
      // the one triangulation, in the packing's box: periodic, or walled on the axes its header
      // names (walls=); a centred band sees the same problem in both by symmetry
      flow.remesh(p.centers, p.radii, {p.period_x, p.period_z, 0.0, p.periodic_x, p.periodic_z});
      const pfv::PermeabilityResult r = pfv::measure_permeability(flow, p.radii, p.period_x, p.period_z);
      // the band check compares with the analytic field of the layer's bulk K: nothing is
      // written when there is none
      if (!o->band_csv.empty() && !r.bulk_fit)
        throw bad_input(o->packing, "K_bulk", "none",
                        std::string("--band-check compares with the layer's bulk K, and there is none (") +
                            kNoBulkFit + ")");
      if (!o->vtk.empty()) {
        const PoreNetwork net = flow.network();
        const auto format = o->vtk_ascii ? io::VtkFormat::ascii : io::VtkFormat::binary;
        io::write_network_vtp(std::filesystem::path(o->vtk) / "pore_network.vtp", net, {}, format);
        io::write_pores_vtu(std::filesystem::path(o->vtk) / "pores.vtu", net, {}, format);
      }
      BandCheck bc;
      if (!o->band_csv.empty()) bc = band_check(flow, p, r.K_bulk, r.height_equivalent, o->band, o->band_csv);
      if (o->json) {
        nlohmann::json j = permeability_json(p, r, o->params.viscosity);
        if (!o->band_csv.empty()) {
          j["band_a_star"] = o->band;
          j["band_max_rel_error_away"] = bc.max_rel_error;
          j["band_bins_compared"] = bc.bins;
          j["band_inlet_pressure_pfv_Pa"] = bc.p_inlet_pfv;
          j["band_inlet_pressure_analytic_Pa"] = bc.p_inlet_analytic;
        }
        fmt::print("{}\n", j.dump(2));
      } else {
        if (!o->band_csv.empty())
          fmt::print("band a* = {:g}: max relative error away from the inlet {:.3f} over {} bins; "
                     "inlet pressure PFV {:.4g} Pa, analytic {:.4g} Pa\n",
                     o->band, bc.max_rel_error, bc.bins, bc.p_inlet_pfv, bc.p_inlet_analytic);
        print_text(p, r);
      }
      return 0;
    };
  });
}

void register_import(CLI::App& parent, Action& action) {
  struct Opts {
    std::string file, out, up = "z";
    double period_x = 0.0, period_z = 0.0, gap = 0.0;
    bool walls_x = false, walls_z = false;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = parent.add_subcommand(
      "import",
      "Converts a whitespace `x y z r` text file (YADE's export) into a fluidize v1 packing: the "
      "vertical axis becomes y, the lowest sphere bottom goes to y = --bottom-gap, centres are wrapped "
      "into the periods. The packing is validated as every reader does (radii, periods, overlaps).");
  cmd->add_option("file", o->file, "the `x y z r` file")->required();
  cmd->add_option("--out", o->out, "the packing file to write (fluidize packing v1)")->required();
  cmd->add_option("--up", o->up, "vertical axis of the file")->check(CLI::IsMember({"x", "y", "z"}))->capture_default_str();
  cmd->add_option("--period-x", o->period_x, "box width along x [m], > 0")->check(positive("m"))->required();
  cmd->add_option("--period-z", o->period_z, "box depth along z [m], > 0")->check(positive("m"))->required();
  cmd->add_option("--bottom-gap", o->gap, "height of the lowest sphere bottom [m], >= 0; default 0")
      ->check(non_negative("m"));
  cmd->add_flag("--walls-x", o->walls_x, "the box has walls at x = 0 and x = period_x (not periodic)");
  cmd->add_flag("--walls-z", o->walls_z, "the box has walls at z = 0 and z = period_z (not periodic)");
  cmd->callback([o, &action] {
    action = [o] {
      const std::filesystem::path out(o->out);
      const auto dir = out.parent_path();
      if (!dir.empty() && !std::filesystem::is_directory(dir))
        throw bad_input("option", "--out", o->out, "its folder must exist");
      Packing p = io::read_xyzr_text(o->file, o->up[0], o->period_x, o->period_z, o->gap);
      p.periodic_x = !o->walls_x;
      p.periodic_z = !o->walls_z;
      io::validate_packing(p, o->file);
      io::write_packing(out, p);
      fmt::print(stderr, "import: {} spheres, period_x {} m, period_z {} m -> {}\n", p.size(),
                 format_number(p.period_x), format_number(p.period_z), o->out);
      return 0;
    };
  });
}

}  // namespace fluidize::app
