// `fluidize analytic field|thresholds|diagram|cavity`: the closed-form Darcy/effective-stress
// model (src/analytic). Every option is validated by CLI11 before the verb runs, so a bad value
// stops with exit status 2 before anything is written.
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "analytic/band.hpp"
#include "analytic/disc.hpp"
#include "analytic/regime.hpp"
#include "app/cli.hpp"
#include "app/plot.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "core/version.hpp"
#include "io/atomic_file.hpp"
#include "io/columns.hpp"
#include "io/csv.hpp"

namespace fluidize::app {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
namespace an = fluidize::analytic;

// Draws `png` in `dir` with tools/plot/analytic_plot.py; returns its path, or "" when the figure
// could not be made (run_plot has said why on stderr).
std::string plot(const std::string& kind, const fs::path& dir, const std::string& png, bool quiet) {
  const fs::path out = dir / png;
  if (!run_plot("analytic_plot.py", {kind, "--dir", dir.string(), "--out", out.string()}, quiet)) return {};
  return out.string();
}

// Writes DIR/<stem>.json; for a verb with a figure (`plot_kind` not empty) then draws the PNG from
// the CSV and that JSON (unless `no_plot`), records its path (or null) under "png" and rewrites the
// JSON. Prints the JSON with --json.
void write_summary(json& j, const fs::path& dir, const std::string& stem,
                   const std::string& plot_kind, bool no_plot, bool quiet, bool as_json) {
  j["fluidize_version"] = kVersion;
  io::write_json_atomic(dir / (stem + ".json"), j);
  if (!plot_kind.empty()) {
    const std::string png = no_plot ? std::string() : plot(plot_kind, dir, stem + ".png", quiet);
    j["png"] = png.empty() ? json(nullptr) : json(png);
    io::write_json_atomic(dir / (stem + ".json"), j);
  }
  if (as_json) std::cout << j.dump(2) << "\n";
}

// Options shared by the verbs that convert q*_k <-> q* = kappa0 q*_k.
struct Kappa {
  double porosity = 0.365;
  double kappa0 = -1.0;  // < 0: Kozeny-Carman of porosity
  void add(CLI::App* c) {
    c->add_option("--porosity", porosity,
                  "porosity n [-] for Kozeny-Carman kappa0 = n^3/(180 (1-n)^2); default 0.365")
        ->check(in_range(0.0, 1.0, true, true));
    c->add_option("--kappa0", kappa0, "dimensionless permeability kappa0 = K mu / D^2 [-] (overrides --porosity)")
        ->check(positive());
  }
  [[nodiscard]] double value() const { return kappa0 > 0.0 ? kappa0 : an::kozeny_carman_kappa0(porosity); }
};

struct BandOpts {
  double aperture = 0.1, aspect = 0.6;
  CLI::Option* aperture_opt = nullptr;
  CLI::Option* aspect_opt = nullptr;
  void add(CLI::App* c, bool need_aperture = true) {
    aperture_opt = c->add_option("--aperture", aperture,
                                 need_aperture ? "normalised aperture a* = a/l [-], in (0, 1]; required"
                                               : "normalised aperture a* = a/l [-], in (0, 1]")
                       ->check(in_range(0.0, 1.0, true, false));
    aspect_opt = c->add_option("--aspect", aspect, "aspect ratio H/l [-], in [0.02, 50]; default 0.6")
                     ->check(in_range(0.02, 50.0));
  }
  /// The required --aperture, checked in the verb's body (after CLI11 has named unknown options,
  /// so that a misspelt --apperture is reported as such).
  void require_aperture(const std::string& why = "") const {
    if (aperture_opt->count() == 0)
      throw bad_input("option", "--aperture", "(missing)",
                      "is required" + why + ": the normalised aperture a* = a/l, in (0, 1]");
  }
};

void register_field(CLI::App& parent, Action& action) {
  auto* c = parent.add_subcommand(
      "field",
      "Excess pressure p* and effective stress sigma'* on an (x*, y*) grid above a band aperture.\n"
      "Writes DIR/field.csv (x_star,y_star,p_star,sigma_star) and DIR/field.json. x* in [-1/2, 1/2]\n"
      "with the band centred at x* = 0; y* in [0, 1], 0 = bottom. All quantities dimensionless.");
  auto band = std::make_shared<BandOpts>();
  auto kap = std::make_shared<Kappa>();
  auto qk = std::make_shared<double>(-1.0);
  auto qstar = std::make_shared<double>(-1.0);
  auto method = std::make_shared<std::string>("fourier");
  auto nx = std::make_shared<int>(201), ny = std::make_shared<int>(121);
  auto out = std::make_shared<std::string>();
  auto as_json = std::make_shared<bool>(false);
  band->add(c);
  auto* oqk = c->add_option("--qk", *qk, "normalised flux q*_k = q/(K sigma'_0) [-], >= 0")->check(non_negative());
  auto* oqs = c->add_option("--qstar", *qstar, "normalised flux q* = q mu/(D^2 sigma'_0) [-], >= 0 (q*_k = q*/kappa0)")
                  ->check(non_negative());
  oqk->excludes(oqs);
  kap->add(c);
  c->add_option("--method", *method, "fourier (cosine eigen-series) or images (image sources); default fourier")
      ->check(CLI::IsMember({"fourier", "images"}));
  c->add_option("--nx", *nx, "grid nodes along x* [-], in [2, 4001]; default 201")->check(CLI::Range(2, 4001));
  c->add_option("--ny", *ny, "grid nodes along y* [-], in [2, 4001]; default 121")->check(CLI::Range(2, 4001));
  c->add_option("--out", *out, "output folder (created)")->required();
  c->add_flag("--json", *as_json, "print the JSON summary on stdout");
  c->callback([=, &action] {
    action = [=] {
      band->require_aperture();
      if (*qk < 0.0 && *qstar < 0.0)
        throw bad_input("option", "--qk", "(missing)", "give --qk or --qstar, a finite number >= 0");
      const double kappa0 = kap->value();
      const double q_k = *qk >= 0.0 ? *qk : *qstar / kappa0;
      const an::Band b = an::make_band(band->aperture, band->aspect, q_k, "option");
      const an::Method m = *method == "images" ? an::Method::images : an::Method::fourier;
      io::ensure_output_dir(*out);
      std::vector<double> xs(*nx), ys(*ny);
      for (int i = 0; i < *nx; ++i) xs[i] = -0.5 + static_cast<double>(i) / (*nx - 1);
      for (int j = 0; j < *ny; ++j) ys[j] = static_cast<double>(j) / (*ny - 1);
      const auto t0 = std::chrono::steady_clock::now();
      const std::vector<double> p = an::band_pressure_grid(b, xs, ys, m);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      io::CsvWriter csv(fs::path(*out) / "field.csv", io::columns::analytic_field().names());
      double smax = -1e300;
      for (int j = 0; j < *ny; ++j)
        for (int i = 0; i < *nx; ++i) {
          const double pv = p[static_cast<std::size_t>(j) * xs.size() + i];
          const double sv = (ys[j] - 1.0) + pv;
          smax = std::max(smax, sv);
          csv.row({xs[i], ys[j], pv, sv});
        }
      csv.close();
      const an::BandThresholds t = an::band_thresholds(b.aperture, b.aspect);
      json j = {{"verb", "analytic field"},
                      {"aperture", b.aperture},
                      {"aspect", b.aspect},
                      {"qk_star", b.qk},
                      {"q_star", b.qk * kappa0},
                      {"kappa0", kappa0},
                      {"porosity", kap->kappa0 > 0.0 ? json(nullptr) : json(kap->porosity)},
                      {"method", *method},
                      {"nx", *nx},
                      {"ny", *ny},
                      {"inlet_p_star", an::band_inlet_pressure(b)},
                      {"centre_p_star", an::band_centre_pressure(b)},
                      {"max_sigma_star", smax},
                      {"cavity_ratio", an::band_cavity_height(b)},
                      {"cavity_qk_star", t.cavity_qk},
                      {"chimney_qk_star", t.chimney_qk},
                      {"field_ms", ms},
                      {"csv", (fs::path(*out) / "field.csv").string()}};
      write_summary(j, *out, "field", "", true, true, *as_json);
      return 0;
    };
  });
}

void register_thresholds(CLI::App& parent, Action& action) {
  auto* c = parent.add_subcommand(
      "thresholds",
      "Flux at cavity onset (sigma'* first reaches 0) and at the chimney (fluidized zone joins the\n"
      "inlet to the surface) for a band aperture; exact ratios of the linear-in-q field.\n"
      "Prints cavity_qk_star and chimney_qk_star (q*_k = q/(K sigma'_0)) and q* = kappa0 q*_k.");
  auto band = std::make_shared<BandOpts>();
  auto kap = std::make_shared<Kappa>();
  auto as_json = std::make_shared<bool>(false);
  band->add(c);
  kap->add(c);
  c->add_flag("--json", *as_json, "print a JSON object instead of text");
  c->callback([=, &action] {
    action = [=] {
      band->require_aperture();
      const an::Band b = an::make_band(band->aperture, band->aspect, 0.0, "option");
      const double kappa0 = kap->value();
      const an::BandThresholds t = an::band_thresholds(b.aperture, b.aspect);
      const json j = {{"aperture", b.aperture},  {"aspect", b.aspect},
                      {"kappa0", kappa0},        {"cavity_qk_star", t.cavity_qk},
                      {"chimney_qk_star", t.chimney_qk}, {"cavity_y_star", t.cavity_y},
                      {"cavity_q_star", kappa0 * t.cavity_qk}, {"chimney_q_star", kappa0 * t.chimney_qk}};
      if (*as_json)
        std::cout << j.dump(2) << "\n";
      else
        fmt::print("cavity_qk_star {:.10g}\nchimney_qk_star {:.10g}\ncavity_q_star {:.6g}\nchimney_q_star {:.6g}\nkappa0 {:.6g}\n",
                   t.cavity_qk, t.chimney_qk, kappa0 * t.cavity_qk, kappa0 * t.chimney_qk, kappa0);
      return 0;
    };
  });
}

void register_diagram(CLI::App& parent, Action& action) {
  auto* c = parent.add_subcommand(
      "diagram",
      "Regime diagram in the a*-q plane (static/expansion below cavity onset, cavity, chimney above)\n"
      "for a band aperture. Writes DIR/diagram.csv (a_star,cavity_qk,chimney_qk,cavity_qstar,\n"
      "chimney_qstar,cavity_y_star), DIR/diagram.json and DIR/diagram.png. q* = kappa0 q*_k.");
  auto band = std::make_shared<BandOpts>();
  auto kap = std::make_shared<Kappa>();
  auto count = std::make_shared<int>(50);
  auto amin = std::make_shared<double>(0.02);
  auto out = std::make_shared<std::string>();
  auto as_json = std::make_shared<bool>(false), quiet = std::make_shared<bool>(false),
       no_plot = std::make_shared<bool>(false);
  band->add(c, false);
  kap->add(c);
  c->add_option("--count", *count, "number of apertures [-], in [2, 1000]; default 50")->check(CLI::Range(2, 1000));
  c->add_option("--amin", *amin, "smallest aperture a* [-], in (0, 1); default 0.02")->check(in_range(0.0, 1.0, true, true));
  c->add_option("--out", *out, "output folder (created)")->required();
  c->add_flag("--json", *as_json, "print the JSON summary on stdout");
  c->add_flag("--quiet", *quiet, "no progress on stderr");
  c->add_flag("--no-plot", *no_plot, "write the CSV only");
  c->callback([=, &action] {
    action = [=] {
      if (band->aperture_opt->count() > 0)
        throw bad_input("option", "--aperture", format_number(band->aperture),
                        "is not an option of the diagram (it spans the apertures from --amin to 1)");
      const double kappa0 = kap->value();
      an::make_band(1.0, band->aspect, 0.0, "option");
      io::ensure_output_dir(*out);
      const auto apertures = an::diagram_apertures(*count, *amin);
      io::CsvWriter csv(fs::path(*out) / "diagram.csv", io::columns::analytic_diagram().names());
      Progress prog("analytic diagram", "apertures", *quiet);
      const auto t0 = std::chrono::steady_clock::now();
      for (std::size_t i = 0; i < apertures.size(); ++i) {
        const an::BandThresholds t = an::band_thresholds(apertures[i], band->aspect);
        csv.row({apertures[i], t.cavity_qk, t.chimney_qk, kappa0 * t.cavity_qk, kappa0 * t.chimney_qk, t.cavity_y});
        prog.update(static_cast<double>(i + 1), static_cast<double>(apertures.size()),
                    fmt::format("a*={:.3f}", apertures[i]));
      }
      prog.finish();
      csv.close();
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      json j = {{"verb", "analytic diagram"}, {"aspect", band->aspect}, {"kappa0", kappa0},
                {"porosity", kap->kappa0 > 0.0 ? json(nullptr) : json(kap->porosity)},
                {"count", *count}, {"diagram_s", s}, {"csv", (fs::path(*out) / "diagram.csv").string()}};
      write_summary(j, *out, "diagram", "diagram", *no_plot, *quiet, *as_json);
      return 0;
    };
  });
}

void register_cavity(CLI::App& parent, Action& action) {
  auto* c = parent.add_subcommand(
      "cavity",
      "Cavity height versus flux. --geometry band: 2D band aperture (dimensionless, Hc/H vs q*_k and\n"
      "q*); --geometry disc: 3D walled box L x S x H with a disc orifice of diameter d at the bottom\n"
      "centre (SI units, Hc [m] vs Q [m^3/s]). Writes DIR/cavity.csv, DIR/cavity.json, DIR/cavity.png.");
  auto geometry = std::make_shared<std::string>("band");
  auto band = std::make_shared<BandOpts>();
  auto kap = std::make_shared<Kappa>();
  auto disc = std::make_shared<an::DiscSetup>();
  auto points = std::make_shared<int>(60);
  auto span = std::make_shared<double>(1.3);
  auto out = std::make_shared<std::string>();
  auto as_json = std::make_shared<bool>(false), quiet = std::make_shared<bool>(false),
       no_plot = std::make_shared<bool>(false);
  c->add_option("--geometry", *geometry, "band (2D) or disc (3D box); default band")
      ->check(CLI::IsMember({"band", "disc"}));
  band->add(c, false);
  kap->add(c);
  std::vector<CLI::Option*> disc_opts = {
      c->add_option("--width", disc->L, "disc: box width [m], > 0; default 0.20")->check(positive("m")),
      c->add_option("--depth", disc->S, "disc: box depth [m], > 0; default 0.08")->check(positive("m")),
      c->add_option("--height", disc->H, "disc: layer height [m], > 0; default 0.12")->check(positive("m")),
      c->add_option("--orifice", disc->d, "disc: orifice diameter [m], in (0, min(--width, --depth)); default 0.014")
          ->check(positive("m")),
      c->add_option("--bead", disc->D, "disc: bead diameter [m], > 0; default 0.005")->check(positive("m")),
      c->add_option("--rho-s", disc->rho_s, "disc: solid density [kg/m^3], > --rho-f")->check(positive("kg/m^3"))
          ->capture_default_str(),
      c->add_option("--rho-f", disc->rho_f, "disc: fluid density [kg/m^3], > 0, < --rho-s")->check(positive("kg/m^3"))
          ->capture_default_str(),
      c->add_option("--mu", disc->mu, "disc: viscosity [Pa s], > 0")->check(positive("Pa s"))->capture_default_str()};
  c->add_option("--points", *points, "flux values [-], in [2, 10000]; default 60")->check(CLI::Range(2, 10000));
  c->add_option("--span", *span, "largest flux / chimney flux [-], in (0, 100]; default 1.3")->check(in_range(0.0, 100.0, true));
  c->add_option("--out", *out, "output folder (created)")->required();
  c->add_flag("--json", *as_json, "print the JSON summary on stdout");
  c->add_flag("--quiet", *quiet, "no progress on stderr");
  c->add_flag("--no-plot", *no_plot, "write the CSV only");
  c->callback([=, &action] {
    action = [=] {
      // an option of the other geometry would be silently ignored: refuse it
      if (*geometry == "band") {
        for (const CLI::Option* o : disc_opts)
          if (o->count() > 0)
            throw bad_input("option", o->get_name(), o->as<std::string>(),
                            "applies to --geometry disc only (this run is --geometry band)");
        band->require_aperture(" with --geometry band");
      } else {
        for (const CLI::Option* o : {band->aperture_opt, band->aspect_opt})
          if (o->count() > 0)
            throw bad_input("option", o->get_name(), o->as<std::string>(),
                            "applies to --geometry band only (a disc box is set by --width, --depth, --height)");
        // the rules between options, named by their options (DiscModel names its own symbols)
        const an::DiscSetup& d = *disc;
        if (!(d.d < std::min(d.L, d.S)))
          throw bad_input("option", "--orifice", format_number(d.d),
                          fmt::format("must be in (0, {}) m, below the smaller of --width = {} m and --depth = {} m",
                                      format_number(std::min(d.L, d.S)), format_number(d.L), format_number(d.S)));
        if (!(d.rho_f < d.rho_s))
          throw bad_input("option", "--rho-f", format_number(d.rho_f),
                          fmt::format("must be below --rho-s = {} kg/m^3 (grains must sink)", format_number(d.rho_s)));
      }
      const double kappa0 = kap->value();
      json j;
      if (*geometry == "band") {
        const an::Band b0 = an::make_band(band->aperture, band->aspect, 0.0, "option");
        io::ensure_output_dir(*out);
        const an::BandThresholds t = an::band_thresholds(b0.aperture, b0.aspect);
        io::CsvWriter csv(fs::path(*out) / "cavity.csv", io::columns::analytic_cavity_band().names());
        Progress prog("analytic cavity", "fluxes", *quiet);
        for (int i = 0; i < *points; ++i) {
          const double q = *span * t.chimney_qk * i / (*points - 1);
          csv.row({q, kappa0 * q, an::band_cavity_height(an::Band{b0.aperture, b0.aspect, q})});
          prog.update(i + 1, *points);
        }
        prog.finish();
        csv.close();
        j = {{"verb", "analytic cavity"}, {"geometry", "band"}, {"aperture", b0.aperture},
             {"aspect", b0.aspect}, {"kappa0", kappa0},
             {"porosity", kap->kappa0 > 0.0 ? json(nullptr) : json(kap->porosity)}, {"cavity_qk_star", t.cavity_qk},
             {"chimney_qk_star", t.chimney_qk}, {"cavity_q_star", kappa0 * t.cavity_qk},
             {"chimney_q_star", kappa0 * t.chimney_qk}};
      } else {
        an::DiscSetup in = *disc;
        in.porosity = kap->porosity;
        in.kappa0 = kap->kappa0;
        const an::DiscModel m(in);  // validates before anything is written
        io::ensure_output_dir(*out);
        const an::DiscThresholds t = m.thresholds();
        const auto& s = m.setup();
        io::CsvWriter csv(fs::path(*out) / "cavity.csv", io::columns::analytic_cavity_disc().names());
        Progress prog("analytic cavity", "fluxes", *quiet);
        for (int i = 0; i < *points; ++i) {
          const double q = *span * t.chimney_Q * i / (*points - 1);
          const double hc = m.cavity_height(q);
          csv.row({q, q * 3.6e6, hc, hc / s.H});
          prog.update(i + 1, *points);
        }
        prog.finish();
        csv.close();
        j = {{"verb", "analytic cavity"}, {"geometry", "disc"}, {"L", s.L}, {"S", s.S}, {"H", s.H},
             {"d", s.d}, {"D", s.D}, {"porosity", s.porosity}, {"kappa0", s.kappa0}, {"K", s.K},
             {"rho_s", s.rho_s}, {"rho_f", s.rho_f}, {"mu", s.mu}, {"sigma0_Pa", s.sigma0},
             {"cavity_Q", t.cavity_Q}, {"chimney_Q", t.chimney_Q}, {"cavity_y_m", t.cavity_y},
             {"inlet_Pa_per_m3s", t.inlet_unit}};
      }
      j["csv"] = (fs::path(*out) / "cavity.csv").string();
      write_summary(j, *out, "cavity", "cavity", *no_plot, *quiet, *as_json);
      return 0;
    };
  });
}

}  // namespace

void register_analytic(CLI::App& parent, Action& action) {
  auto* a = parent.add_subcommand("analytic", "Closed-form Darcy + effective-stress model (paper section 2.3, appendix)");
  a->require_subcommand(0, 1);  // main reports a missing verb; CLI11 then names unknown options
  register_field(*a, action);
  register_thresholds(*a, action);
  register_diagram(*a, action);
  register_cavity(*a, action);
}

}  // namespace fluidize::app
