// The Python module `fluidize` (pybind11): thin bindings over the library, no physics here.
// Every function calls the code the CLI calls (app/verbs.hpp, the analytic, io, measure and
// coupling modules); docs/python.md is the user's reference, and python/tests the checks.
//
// Conventions: arrays are numpy float64; positions and forces are N x 3 (x, y, z; y up). Views
// (no copy) say so in their docstring, with what invalidates them. Bad input raises
// fluidize.InputError (a ValueError) whose message is the CLI's and whose attributes `where`,
// `key`, `value`, `rule` hold its parts. Long calls print their progress on the process's stderr
// (quiet=True silences it) and poll for Ctrl-C: KeyboardInterrupt, files written so far complete.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "analytic/band.hpp"
#include "analytic/disc.hpp"
#include "analytic/regime.hpp"
#include "app/cli.hpp"
#include "app/verbs.hpp"
#include "core/error.hpp"
#include "core/packing.hpp"
#include "core/version.hpp"
#include "coupling/config.hpp"
#include "coupling/records.hpp"
#include "coupling/session.hpp"
#include "dem/deposit.hpp"
#include "io/columns.hpp"
#include "io/packing_file.hpp"
#include "io/scenario.hpp"
#include "io/snapshot.hpp"
#include "measure/level.hpp"
#include "measure/reading.hpp"
#include "pfv/flow.hpp"
#include "pfv/params.hpp"

namespace py = pybind11;
using namespace pybind11::literals;
namespace fs = std::filesystem;
namespace an = fluidize::analytic;

namespace fluidize::python {
namespace {

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles for the numpy views");

PyObject* g_input_error = nullptr;  // the class fluidize.InputError, made once at import

// ---------------------------------------------------------------------------------------------
// conversions

py::object to_python(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());  // doubles round-trip exactly
}

/// numpy view of `n` rows of `cols` doubles at `data`, kept alive by `owner`; read-only unless
/// `writable`.
py::array_t<double> view(const double* data, std::size_t n, std::size_t cols, py::handle owner,
                         bool writable = false) {
  std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(n)};
  std::vector<py::ssize_t> strides{static_cast<py::ssize_t>(cols * sizeof(double))};
  if (cols > 1) {
    shape.push_back(static_cast<py::ssize_t>(cols));
    strides.push_back(sizeof(double));
  }
  py::array_t<double> a(shape, strides, data, owner);
  if (!writable) a.attr("flags").attr("writeable") = false;
  return a;
}

py::array_t<double> copy_vec3(std::span<const Vec3> v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < v.size(); ++i) {
    m(static_cast<py::ssize_t>(i), 0) = v[i].x;
    m(static_cast<py::ssize_t>(i), 1) = v[i].y;
    m(static_cast<py::ssize_t>(i), 2) = v[i].z;
  }
  return a;
}

py::array_t<double> copy_doubles(const std::vector<double>& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

std::vector<Vec3> vec3_from(const py::array_t<double, py::array::c_style | py::array::forcecast>& a,
                            const char* name) {
  if (a.ndim() != 2 || a.shape(1) != 3) {
    std::string shape;
    for (py::ssize_t d = 0; d < a.ndim(); ++d) shape += (d ? " x " : "") + std::to_string(a.shape(d));
    throw bad_input("argument", name, "an array of shape " + (shape.empty() ? std::string("()") : shape),
                    "must be an N x 3 array");
  }
  std::vector<Vec3> out(static_cast<std::size_t>(a.shape(0)));
  auto r = a.unchecked<2>();
  for (py::ssize_t i = 0; i < a.shape(0); ++i) out[static_cast<std::size_t>(i)] = Vec3{r(i, 0), r(i, 1), r(i, 2)};
  return out;
}

/// A TOML value from a Python value (bool, int, float, str, path, list).
std::string toml_value(py::handle v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(v)) return py::str(v).cast<std::string>();
  if (py::isinstance<py::float_>(v)) return py::repr(v).cast<std::string>();
  if (py::isinstance<py::str>(v) || py::hasattr(v, "__fspath__")) {
    const std::string s = py::isinstance<py::str>(v) ? v.cast<std::string>()
                                                      : py::module_::import("os").attr("fspath")(v).cast<std::string>();
    return nlohmann::json(s).dump();  // a TOML basic string
  }
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v) || py::hasattr(v, "tolist")) {
    py::object seq = py::hasattr(v, "tolist") ? v.attr("tolist")() : py::reinterpret_borrow<py::object>(v);
    std::string s = "[";
    bool first = true;
    for (auto item : seq) {
      s += (first ? "" : ", ") + toml_value(item);
      first = false;
    }
    return s + "]";
  }
  if (py::hasattr(v, "__float__")) return py::repr(py::float_(py::reinterpret_borrow<py::object>(v))).cast<std::string>();
  throw bad_input("argument", "scenario", py::repr(v).cast<std::string>(),
                  "values must be bool, int, float, str, path or a list of numbers");
}

/// TOML text of a scenario dict: {"extends": ..., "section": {"key": value}}.
std::string toml_text(const py::dict& d) {
  std::string top, tables;
  for (auto [k, v] : d) {
    const std::string key = py::str(k).cast<std::string>();
    if (py::isinstance<py::dict>(v)) {
      tables += "\n[" + key + "]\n";
      for (auto [k2, v2] : v.cast<py::dict>()) {
        if (py::isinstance<py::dict>(v2))
          throw bad_input("argument", key + "." + py::str(k2).cast<std::string>(), "(a table)",
                          "a scenario has one level of tables: {\"section\": {\"key\": value}}");
        tables += py::str(k2).cast<std::string>() + " = " + toml_value(v2) + "\n";
      }
    } else {
      top += key + " = " + toml_value(v) + "\n";
    }
  }
  return top + tables;
}

/// --set strings from a list of "section.key=value" or a dict {"section.key": value}.
std::vector<std::string> overrides_of(const py::object& set) {
  std::vector<std::string> out;
  if (set.is_none()) return out;
  if (py::isinstance<py::dict>(set)) {
    for (auto [k, v] : set.cast<py::dict>()) out.push_back(py::str(k).cast<std::string>() + "=" + toml_value(v));
    return out;
  }
  for (auto item : set) out.push_back(py::str(item).cast<std::string>());
  return out;
}

/// The scenario of a run: a file (str or path-like), or a dict (named "<dict>" in messages; its
/// relative paths and `extends` against base_dir, default the working folder), plus overrides.
io::Scenario scenario_of(const py::object& scenario, const Schema& schema, const py::object& set,
                         const py::object& base_dir) {
  const std::vector<std::string> sets = overrides_of(set);
  if (py::isinstance<py::dict>(scenario)) {
    const fs::path dir = base_dir.is_none() ? fs::current_path() : fs::path(py::str(base_dir).cast<std::string>());
    return io::Scenario::from_string(toml_text(scenario.cast<py::dict>()), "<dict>", schema, sets, dir);
  }
  const std::string path = py::module_::import("os").attr("fspath")(scenario).cast<std::string>();
  return io::Scenario(path, schema, sets);
}

/// Ctrl-C: Python's handler has only set a flag while C++ runs; this runs it and stops the call.
void poll_signals() {
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
}

/// Around a long call: Python's buffered stderr first, the C stderr after, so lines keep order.
struct StderrOrder {
  StderrOrder() {
    auto sys = py::module_::import("sys");
    if (!sys.attr("stderr").is_none()) sys.attr("stderr").attr("flush")();
  }
  ~StderrOrder() { std::fflush(stderr); }
};

// ---------------------------------------------------------------------------------------------
// closed form

double kappa0_of(const py::object& kappa0, double porosity) {
  return kappa0.is_none() ? an::kozeny_carman_kappa0(porosity) : kappa0.cast<double>();
}

py::dict band_thresholds(double aperture, double aspect, const py::object& kappa0, double porosity) {
  const an::Band b = an::make_band(aperture, aspect, 0.0, "argument");
  const double k0 = kappa0_of(kappa0, porosity);
  const an::BandThresholds t = an::band_thresholds(b.aperture, b.aspect);
  return py::dict("aperture"_a = b.aperture, "aspect"_a = b.aspect, "kappa0"_a = k0, "cavity_qk_star"_a = t.cavity_qk,
                  "chimney_qk_star"_a = t.chimney_qk, "cavity_y_star"_a = t.cavity_y,
                  "cavity_q_star"_a = k0 * t.cavity_qk, "chimney_q_star"_a = k0 * t.chimney_qk);
}

py::dict band_field(double aperture, double aspect, const py::object& qk, const py::object& qstar,
                    const py::object& kappa0, double porosity, int nx, int ny, const std::string& method) {
  if (qk.is_none() == qstar.is_none())
    throw bad_input("argument", "qk", "(missing)", "give exactly one of qk or qstar, a finite number >= 0");
  if (nx < 2 || ny < 2 || nx > 4001 || ny > 4001)
    throw bad_input("argument", nx < 2 || nx > 4001 ? "nx" : "ny", std::to_string(nx < 2 || nx > 4001 ? nx : ny),
                    "must be in [2, 4001]");
  if (method != "fourier" && method != "images")
    throw bad_input("argument", "method", method, "must be one of fourier|images");
  const double k0 = kappa0_of(kappa0, porosity);
  const double q_k = qk.is_none() ? qstar.cast<double>() / k0 : qk.cast<double>();
  const an::Band b = an::make_band(aperture, aspect, q_k, "argument");
  std::vector<double> xs(static_cast<std::size_t>(nx)), ys(static_cast<std::size_t>(ny));
  for (int i = 0; i < nx; ++i) xs[static_cast<std::size_t>(i)] = -0.5 + static_cast<double>(i) / (nx - 1);
  for (int j = 0; j < ny; ++j) ys[static_cast<std::size_t>(j)] = static_cast<double>(j) / (ny - 1);
  const std::vector<double> p =
      an::band_pressure_grid(b, xs, ys, method == "images" ? an::Method::images : an::Method::fourier);
  py::array_t<double> P({ny, nx}), S({ny, nx});
  auto pm = P.mutable_unchecked<2>();
  auto sm = S.mutable_unchecked<2>();
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double pv = p[static_cast<std::size_t>(j) * xs.size() + static_cast<std::size_t>(i)];
      pm(j, i) = pv;
      sm(j, i) = (ys[static_cast<std::size_t>(j)] - 1.0) + pv;
    }
  const an::BandThresholds t = an::band_thresholds(b.aperture, b.aspect);
  return py::dict("x_star"_a = copy_doubles(xs), "y_star"_a = copy_doubles(ys), "p_star"_a = P, "sigma_star"_a = S,
                  "aperture"_a = b.aperture, "aspect"_a = b.aspect, "qk_star"_a = b.qk, "q_star"_a = b.qk * k0,
                  "kappa0"_a = k0, "inlet_p_star"_a = an::band_inlet_pressure(b),
                  "centre_p_star"_a = an::band_centre_pressure(b), "cavity_ratio"_a = an::band_cavity_height(b),
                  "cavity_qk_star"_a = t.cavity_qk, "chimney_qk_star"_a = t.chimney_qk);
}

py::array_t<double> band_cavity_height(double aperture, double aspect,
                                       const py::array_t<double, py::array::c_style | py::array::forcecast>& qk) {
  const an::Band b0 = an::make_band(aperture, aspect, 0.0, "argument");
  py::array_t<double> out(qk.request().shape);
  const double* in = qk.data();
  double* o = out.mutable_data();
  for (py::ssize_t i = 0; i < qk.size(); ++i) {
    if (!(in[i] >= 0.0) || !std::isfinite(in[i]))
      throw bad_input("argument", "qk", format_number(in[i]), "must be a finite number >= 0");
    o[i] = an::band_cavity_height(an::Band{b0.aperture, b0.aspect, in[i]});
  }
  return out;
}

py::dict regime_diagram(int count, double amin, double aspect, const py::object& kappa0, double porosity) {
  if (count < 2 || count > 1000) throw bad_input("argument", "count", std::to_string(count), "must be in [2, 1000]");
  if (!(amin > 0.0 && amin < 1.0)) throw bad_input("argument", "amin", format_number(amin), "must be in (0, 1)");
  an::make_band(1.0, aspect, 0.0, "argument");
  const double k0 = kappa0_of(kappa0, porosity);
  const auto apertures = an::diagram_apertures(count, amin);
  std::vector<double> cq, hq, cy;
  for (double a : apertures) {  // as `fluidize analytic diagram`
    const an::BandThresholds t = an::band_thresholds(a, aspect);
    cq.push_back(t.cavity_qk);
    hq.push_back(t.chimney_qk);
    cy.push_back(t.cavity_y);
  }
  std::vector<double> cqs(cq), hqs(hq);
  for (auto& v : cqs) v *= k0;
  for (auto& v : hqs) v *= k0;
  return py::dict("a_star"_a = copy_doubles(apertures), "cavity_qk_star"_a = copy_doubles(cq),
                  "chimney_qk_star"_a = copy_doubles(hq), "cavity_q_star"_a = copy_doubles(cqs),
                  "chimney_q_star"_a = copy_doubles(hqs), "cavity_y_star"_a = copy_doubles(cy), "kappa0"_a = k0,
                  "aspect"_a = aspect);
}

// ---------------------------------------------------------------------------------------------
// measures

py::dict level_measures_dict(const measure::LevelMeasures& m) {
  py::dict fields;
  for (const auto& f : m.fields) {
    py::array_t<double> a({m.grid.ny, m.grid.nx});
    std::copy(f.values.begin(), f.values.end(), a.mutable_data());
    fields[py::str(f.name + io::unit_suffix(f.unit))] = a;  // the fields_NNNN.csv column names
  }
  std::vector<double> xc, yc;
  for (int i = 0; i < m.grid.nx; ++i) xc.push_back(m.grid.x_centre(i));
  for (int j = 0; j < m.grid.ny; ++j) yc.push_back(m.grid.y_centre(j));
  py::dict d("level"_a = m.level, "q_star"_a = m.q_star, "p_star"_a = m.p_star, "height_m"_a = m.height,
             "porosity_laguerre"_a = m.porosity_laguerre, "porosity_laguerre_bulk"_a = m.porosity_bulk,
             "x_m"_a = copy_doubles(xc), "y_m"_a = copy_doubles(yc), "fields"_a = fields,
             "particle_porosity"_a = copy_doubles(m.particles.porosity),
             "particle_cell_volume"_a = copy_doubles(m.particles.cell_volume));
  if (m.has_reference) {
    d["regime"] = measure::regime_name(m.zone.regime);
    d["cavity_ratio"] = m.zone.cavity_ratio;
    d["cavity_height_m"] = m.zone.cavity_height;
    d["fluidized_fraction"] = m.zone.fluidized_fraction;
  }
  return d;
}

measure::MeasureParams measure_params(const py::dict& options) {
  measure::MeasureParams p;
  if (!options.empty()) {
    py::dict section;
    section["measure"] = options;
    const Schema schema{&measure::measure_table()};
    const io::Scenario sc = io::Scenario::from_string(toml_text(section), "<options>", schema);
    measure::measure_table().read(sc, p);
  }
  measure::validate(p, "argument");
  return p;
}

// ---------------------------------------------------------------------------------------------
// the driveable run

py::dict level_dict(const coupling::LevelRecord& r) {
  py::dict d;
  const auto& names = coupling::level_columns();
  const auto values = coupling::level_values(r);
  for (std::size_t i = 0; i < names.size(); ++i) d[py::str(names[i])] = values[i];
  return d;
}

/// Runs a verb of the command line in this process (the CLI's own registration and parsing).
int run_cli(const std::vector<std::string>& args) {
  CLI::App app{"fluidize"};
  app.require_subcommand(1, 1);
  app::Action action;
  app::register_verbs(app, action);
  std::vector<std::string> argv(args.rbegin(), args.rend());  // CLI11 takes them reversed
  try {
    app.parse(argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help: printed, status 0
    throw InputError(std::string("option: ") + e.what());
  }
  StderrOrder order;
  const int rc = action ? action() : 0;
  std::fflush(stdout);
  return rc;
}

/// The verbs fluidize.cli() accepts, "bench dem" for a nested one (the CLI's registration).
std::vector<std::string> cli_verbs() {
  CLI::App app{"fluidize"};
  app::Action action;
  app::register_verbs(app, action);
  std::vector<std::string> out;
  const std::function<bool(const CLI::App*)> every = [](const CLI::App*) { return true; };
  const CLI::App& root = app;
  for (const CLI::App* sub : root.get_subcommands(every)) {
    out.push_back(sub->get_name());
    for (const CLI::App* leaf : sub->get_subcommands(every))
      out.push_back(sub->get_name() + " " + leaf->get_name());
  }
  return out;
}

struct Injection {
  std::unique_ptr<coupling::InjectSession> s;
  py::object on_level = py::none();
  bool quiet = false;
};

}  // namespace
}  // namespace fluidize::python

PYBIND11_MODULE(fluidize, m) {
  using namespace fluidize;
  using namespace fluidize::python;
  m.doc() = "fluidize: localized fluidization of granular layers (closed-form Darcy model, coupled DEM-PFV "
            "particle model, measurements). SI units throughout. See docs/python.md.";
  m.attr("__version__") = kVersion;

  g_input_error = PyErr_NewExceptionWithDoc(
      "fluidize.InputError",
      "Bad input (a key, value, file or argument), with the CLI's message \"<where>: <key> = <value>: <rule>\". "
      "Attributes: where, key, value, rule (empty strings when the message has no such part).",
      PyExc_ValueError, nullptr);
  m.attr("InputError") = py::handle(g_input_error);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      py::object cls = py::reinterpret_borrow<py::object>(g_input_error);
      py::object exc = cls(e.what());
      exc.attr("where") = e.where();
      exc.attr("key") = e.key();
      exc.attr("value") = e.value();
      exc.attr("rule") = e.rule();
      PyErr_SetObject(g_input_error, exc.ptr());
    }
  });

  // --- closed form ----------------------------------------------------------------------------
  m.def("kozeny_carman_kappa0", &an::kozeny_carman_kappa0, "porosity"_a,
        "Kozeny-Carman kappa0 = n^3 / (180 (1 - n)^2) of porosity n in (0, 1).");
  m.def("band_thresholds", &band_thresholds, "aperture"_a, "aspect"_a = 0.6, "kappa0"_a = py::none(),
        "porosity"_a = 0.365,
        "Cavity onset and chimney fluxes of a band aperture a* (H/l = aspect): the keys of "
        "`fluidize analytic thresholds --json`. kappa0 None: Kozeny-Carman of porosity.");
  m.def("band_field", &band_field, "aperture"_a, "aspect"_a = 0.6, "qk"_a = py::none(), "qstar"_a = py::none(),
        "kappa0"_a = py::none(), "porosity"_a = 0.365, "nx"_a = 201, "ny"_a = 121, "method"_a = "fourier",
        "p* and sigma'* on the grid of `fluidize analytic field` (x* in [-1/2, 1/2], y* in [0, 1]): dict with "
        "x_star (nx), y_star (ny), p_star and sigma_star (ny x nx arrays) and the scalars of field.json.");
  m.def("band_inlet_pressure",
        [](double aperture, double aspect, double qk) {
          return an::band_inlet_pressure(an::make_band(aperture, aspect, qk, "argument"));
        },
        "aperture"_a, "aspect"_a, "qk"_a, "Inlet p* (mean over the aperture) at q*_k.");
  m.def("band_cavity_height", &band_cavity_height, "aperture"_a, "aspect"_a, "qk"_a,
        "Cavity height Hc/H at each q*_k of the array qk (0 below onset, 1 at the chimney).");
  m.def("regime_diagram", &regime_diagram, "count"_a = 50, "amin"_a = 0.02, "aspect"_a = 0.6,
        "kappa0"_a = py::none(), "porosity"_a = 0.365,
        "Regime boundaries in the a*-q plane, the columns of diagram.csv as arrays.");

  py::class_<an::DiscModel>(m, "DiscModel",
                            "Closed form of the walled box L x S x H with a disc orifice of diameter d (the "
                            "experiment); SI units.")
      .def(py::init([](double L, double S, double H, double d, double D, double porosity, double rho_s, double rho_f,
                       double mu, const py::object& kappa0) {
             an::DiscSetup s;
             s.L = L;
             s.S = S;
             s.H = H;
             s.d = d;
             s.D = D;
             s.porosity = porosity;
             s.rho_s = rho_s;
             s.rho_f = rho_f;
             s.mu = mu;
             s.kappa0 = kappa0.is_none() ? -1.0 : kappa0.cast<double>();
             return an::DiscModel(s);
           }),
           "L"_a = 0.20, "S"_a = 0.08, "H"_a = 0.12, "d"_a = 0.014, "D"_a = 0.005, "porosity"_a = 0.365,
           "rho_s"_a = an::DiscSetup{}.rho_s, "rho_f"_a = an::DiscSetup{}.rho_f, "mu"_a = an::DiscSetup{}.mu,
           "kappa0"_a = py::none())
      .def_property_readonly("setup",
                             [](const an::DiscModel& d) {
                               const auto& s = d.setup();
                               return py::dict("L"_a = s.L, "S"_a = s.S, "H"_a = s.H, "d"_a = s.d, "D"_a = s.D,
                                               "porosity"_a = s.porosity, "kappa0"_a = s.kappa0, "K"_a = s.K,
                                               "rho_s"_a = s.rho_s, "rho_f"_a = s.rho_f, "mu"_a = s.mu,
                                               "sigma0_Pa"_a = s.sigma0);
                             })
      .def("thresholds",
           [](const an::DiscModel& d) {
             const auto t = d.thresholds();
             return py::dict("cavity_Q"_a = t.cavity_Q, "chimney_Q"_a = t.chimney_Q, "cavity_y_m"_a = t.cavity_y,
                             "inlet_Pa_per_m3s"_a = t.inlet_unit);
           },
           "Cavity onset and chimney flow rates [m^3/s] (the keys of cavity.json).")
      .def("cavity_height", py::vectorize([](an::DiscModel& d, double Q) { return d.cavity_height(Q); }),
           "Q"_a, "Cavity height Hc [m] at flow rate Q [m^3/s] (array or number).")
      .def("axis_pressure", py::vectorize([](an::DiscModel& d, double Q, double y) { return Q * d.axis_unit(y); }),
           "Q"_a, "y"_a, "Excess pressure [Pa] on the axis at height y [m] for flow rate Q.")
      .def("pressure", py::vectorize([](an::DiscModel& d, double Q, double x, double y, double z) { return d.pressure(Q, x, y, z); }), "Q"_a, "x"_a, "y"_a, "z"_a,
           "Excess pressure [Pa] at (x, y, z) [m] for flow rate Q [m^3/s] (y > 0 off the axis).");

  // --- packings -------------------------------------------------------------------------------
  py::class_<Packing>(m, "Packing",
                      "Spheres in the box: centers (N x 3, m; y up), radii (N, m), period_x = l, period_z = s "
                      "(m), periodic_x/periodic_z (False: walls at 0 and the period). `centers` and `radii` "
                      "are writable views of the packing's storage, valid while the Packing lives and its "
                      "size is unchanged; assigning an array copies it in.")
      .def(py::init([](const py::array_t<double, py::array::c_style | py::array::forcecast>& centers,
                       const py::array_t<double, py::array::c_style | py::array::forcecast>& radii, double period_x,
                       double period_z, bool periodic_x, bool periodic_z) {
             Packing p;
             p.centers = vec3_from(centers, "centers");
             p.radii.assign(radii.data(), radii.data() + radii.size());
             if (p.radii.size() != p.centers.size())
               throw bad_input("argument", "radii", std::to_string(p.radii.size()) + " values",
                               "must have one radius per centre (" + std::to_string(p.centers.size()) + ")");
             p.period_x = period_x;
             p.period_z = period_z;
             p.periodic_x = periodic_x;
             p.periodic_z = periodic_z;
             return p;
           }),
           "centers"_a, "radii"_a, "period_x"_a, "period_z"_a, "periodic_x"_a = true, "periodic_z"_a = true)
      .def("__len__", &Packing::size)
      .def_property(
          "centers",
          [](py::object self) {
            auto& p = self.cast<Packing&>();
            return view(reinterpret_cast<const double*>(p.centers.data()), p.centers.size(), 3, self, true);
          },
          [](Packing& p, const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
            p.centers = vec3_from(a, "centers");
          })
      .def_property(
          "radii",
          [](py::object self) {
            auto& p = self.cast<Packing&>();
            return view(p.radii.data(), p.radii.size(), 1, self, true);
          },
          [](Packing& p, const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
            p.radii.assign(a.data(), a.data() + a.size());
          })
      .def_readwrite("period_x", &Packing::period_x)
      .def_readwrite("period_z", &Packing::period_z)
      .def_readwrite("periodic_x", &Packing::periodic_x)
      .def_readwrite("periodic_z", &Packing::periodic_z)
      .def("__repr__", [](const Packing& p) {
        return "<fluidize.Packing " + std::to_string(p.size()) + " spheres, box " + format_number(p.period_x) +
               " x " + format_number(p.period_z) + " m>";
      });
  m.def("read_packing", [](const fs::path& path) { return io::read_packing(path); }, "path"_a,
        "Reads a fluidize v1 packing file (docs/packing.md); InputError naming file, line and value.");
  m.def("write_packing", [](const fs::path& path, const Packing& p) { io::write_packing(path, p); }, "path"_a,
        "packing"_a, "Writes a fluidize v1 packing (temp + rename, 17 significant digits).");
  m.def("read_xyzr",
        [](const fs::path& path, const std::string& up, double period_x, double period_z) {
          if (up.size() != 1 || up.find_first_not_of("xyz") != std::string::npos)
            throw bad_input("argument", "up", up, "must be one of x|y|z");
          return io::read_xyzr_text(path, up[0], period_x, period_z);
        },
        "path"_a, "up"_a = "z", "period_x"_a = 0.0, "period_z"_a = 0.0,
        "Imports a whitespace `x y z r` file (YADE's export); `up` is the file's vertical axis; periods 0: the "
        "horizontal extent of the centres plus one mean diameter (as `fluidize permeability --xyzr`).");
  m.def("write_xyzr", [](const fs::path& path, const Packing& p) { io::write_xyzr_text(path, p); }, "path"_a,
        "packing"_a,
        "Writes `x y z r` lines (z up, as YADE: file x = x, file y = z, file z = y), temp + rename; "
        "read_xyzr(path, up='z', ...) reads it back.");

  // --- runs from a scenario -------------------------------------------------------------------
  const char* scenario_doc =
      " `scenario`: a TOML file (str or path), or a dict {section: {key: value}} named \"<dict>\" in messages "
      "(relative paths and `extends` against base_dir, default the working folder). `set`: overrides as "
      "[\"section.key=value\", ...] or {\"section.key\": value}, applied after the files (the CLI's --set). "
      "Validated as the CLI does, before any work (InputError).";
  m.def("deposit",
        [](const py::object& scenario, const fs::path& out, const py::object& set, bool quiet, const py::object& base_dir) {
          const io::Scenario sc = scenario_of(scenario, dem::deposit_schema(), set, base_dir);
          StderrOrder order;
          return to_python(app::deposit_run(sc, out, quiet, poll_signals));
        },
        "scenario"_a, "out"_a, "set"_a = py::none(), "quiet"_a = false, "base_dir"_a = py::none(),
        (std::string("`fluidize deposit`: writes out/packing.csv, summary.json, series.csv (vtk/); returns "
                     "summary.json as a dict.") + scenario_doc).c_str());
  m.def("inject",
        [](const py::object& scenario, const fs::path& out, const py::object& set, bool quiet, const py::object& base_dir) {
          const io::Scenario sc = scenario_of(scenario, coupling::inject_schema(), set, base_dir);
          StderrOrder order;
          return to_python(app::inject_run(sc, out, quiet, poll_signals));
        },
        "scenario"_a, "out"_a, "set"_a = py::none(), "quiet"_a = false, "base_dir"_a = py::none(),
        (std::string("`fluidize inject`: the whole run into out (levels.csv, series.csv, VTK, figures); returns "
                     "summary.json as a dict.") + scenario_doc).c_str());
  m.def("scenario_record",
        [](const py::object& scenario, const std::string& verb, const py::object& set, const py::object& base_dir) {
          if (verb != "deposit" && verb != "inject") throw bad_input("argument", "verb", verb, "must be deposit|inject");
          const Schema schema = verb == "deposit" ? dem::deposit_schema() : coupling::inject_schema();
          return to_python(scenario_of(scenario, schema, set, base_dir).record());
        },
        "scenario"_a, "verb"_a = "inject", "set"_a = py::none(), "base_dir"_a = py::none(),
        "The merged, validated scenario as summary.json records it ({files, set, values}), without running.");
  m.def("permeability",
        [](const py::object& packing, const py::object& fluid) {
          const Packing p = py::isinstance<Packing>(packing)
                                ? packing.cast<Packing>()
                                : io::read_packing(py::module_::import("os").attr("fspath")(packing).cast<std::string>());
          if (p.size() < 4) throw bad_input("argument", "spheres", std::to_string(p.size()), "must be >= 4");
          pfv::FlowParams params;
          if (!fluid.is_none()) {
            py::dict section;
            section["fluid"] = fluid;
            const Schema schema{&pfv::fluid_table()};
            const io::Scenario sc = io::Scenario::from_string(toml_text(section), "<fluid>", schema);
            pfv::fluid_table().read(sc, params);
          }
          pfv::FlowSolver flow(params);
          flow.remesh(p.centers, p.radii, {p.period_x, p.period_z, 0.0, p.periodic_x, p.periodic_z});
          const pfv::PermeabilityResult r = pfv::measure_permeability(flow, p.radii, p.period_x, p.period_z);
          return to_python(app::permeability_json(p, r, params.viscosity));
        },
        "packing"_a, "fluid"_a = py::none(),
        "`fluidize permeability --json` of a Packing or a packing file: uniform upward flux through the whole "
        "bottom. `fluid`: keys of the scenario's [fluid] table, e.g. {\"viscosity\": 0.0183}.");

  // --- the CLI in process, and the measures ---------------------------------------------------
  m.def("cli", &run_cli,
        "args"_a,
        "Runs a verb of the command line in this process, e.g. cli([\"measure\", run, \"--quiet\"]): any verb "
        "of `fluidize` (cli_verbs()). Returns the exit status; bad input raises InputError.");
  m.def("cli_verbs", &cli_verbs,
        "The verbs cli() accepts, as `fluidize --help` lists them (nested ones as \"bench dem\").");
  m.def("columns", [] {
          py::list out;
          for (const io::ColumnTable* t : io::columns::all()) {
            py::list cols;
            for (const auto& c : t->columns)
              cols.append(py::dict("name"_a = std::string(c.name), "unit"_a = std::string(c.unit),
                                   "definition"_a = std::string(c.definition)));
            out.append(py::dict("file"_a = std::string(t->file), "verb"_a = std::string(t->verb), "columns"_a = cols));
          }
          return out;
        },
        "The dictionary of output columns (`fluidize columns --json`): a list of {file, verb, columns}.");
  m.def("measure",
        [](const py::object& run, const py::object& out, const py::object& levels, const py::object& q_star,
           bool quiet, bool plots) {
          const std::string dir = py::module_::import("os").attr("fspath")(run).cast<std::string>();
          std::vector<std::string> args{"measure", dir};
          auto list = [](const py::object& v) {
            std::string s;
            for (auto x : v) s += (s.empty() ? "" : ",") + py::str(x).cast<std::string>();
            return s;
          };
          if (!out.is_none()) args.insert(args.end(), {"--out", py::module_::import("os").attr("fspath")(out).cast<std::string>()});
          if (!levels.is_none()) args.insert(args.end(), {"--levels", list(levels)});
          if (!q_star.is_none()) args.insert(args.end(), {"--q-star", list(q_star)});
          if (quiet) args.emplace_back("--quiet");
          if (!plots) args.emplace_back("--no-plots");
          run_cli(args);
          const fs::path json = (out.is_none() ? fs::path(dir) / "measure" : fs::path(args[3])) / "measure.json";
          return py::module_::import("json").attr("loads")(
              py::module_::import("pathlib").attr("Path")(json.string()).attr("read_text")());
        },
        "run"_a, "out"_a = py::none(), "levels"_a = py::none(), "q_star"_a = py::none(), "quiet"_a = false,
        "plots"_a = false,
        "`fluidize measure` on an inject run directory (its snapshots/): writes out (default run/measure) and "
        "returns measure.json as a dict. levels / q_star: lists as the CLI's --levels / --q-star.");
  m.def("measure_snapshot",
        [](const fs::path& snapshot, const py::object& reference, const py::dict& options) {
          const measure::MeasureParams p = measure_params(options);
          const io::Snapshot s = io::read_snapshot(snapshot);
          if (reference.is_none()) return level_measures_dict(measure::measure_level(s, nullptr, p));
          const io::Snapshot s0 = io::read_snapshot(py::module_::import("os").attr("fspath")(reference).cast<std::string>());
          const measure::Reference ref = measure::reference_of(measure::measure_level(s0, nullptr, p));
          return level_measures_dict(measure::measure_level(s, &ref, p));
        },
        "snapshot"_a, "reference"_a = py::none(), "options"_a = py::dict(),
        "The measures of one level-end snapshot (run/snapshots/level_NNNN.snap): Laguerre porosities, the "
        "coarse-grained maps (fields: name -> ny x nx array on x_m, y_m), per-particle porosity; with the run's "
        "start snapshot as `reference` also the fluidized zone: regime, cavity_ratio (Hc/H), cavity_height_m. `options`: keys of "
        "the scenario's [measure] table.");

  // --- the driveable coupled run --------------------------------------------------------------
  py::class_<Injection>(m, "Injection",
                        "A coupled DEM-PFV run driven from Python: the models of `fluidize inject` on the same "
                        "scenario, stepped, held level by level, with the state as numpy arrays. Holding the "
                        "scenario's levels in order (run_schedule) gives the records of `fluidize inject` "
                        "(levels.csv without its level-end measures). Writes no files (out: only where "
                        "packing.deposit writes its packing).")
      .def(py::init([](const py::object& scenario, const py::object& set, const py::object& out, bool quiet,
                       const py::object& base_dir) {
             const io::Scenario sc = scenario_of(scenario, coupling::inject_schema(), set, base_dir);
             const auto config = coupling::read_inject_config(sc);
             coupling::InjectOptions opt;
             if (!out.is_none()) opt.out = py::module_::import("os").attr("fspath")(out).cast<std::string>();
             opt.quiet = quiet;
             auto inj = std::make_unique<Injection>();
             inj->quiet = quiet;
             StderrOrder order;
             inj->s = std::make_unique<coupling::InjectSession>(config, opt);
             inj->s->poll = poll_signals;
             return inj;
           }),
           "scenario"_a, "set"_a = py::none(), "out"_a = py::none(), "quiet"_a = false, "base_dir"_a = py::none())
      .def("begin", [](Injection& i) { i.s->begin(); },
           "First remesh and the zero-flux settle (schedule.settle); done by the first step or level otherwise.")
      .def("step", [](Injection& i, long n) {
             if (n < 0) throw bad_input("argument", "n", std::to_string(n), "must be >= 0");
             i.s->step(n);
           }, "n"_a = 1, "n coupled steps at the current flux.")
      .def_property("flux", [](const Injection& i) { return i.s->flux(); },
                    [](Injection& i, double Q) { i.s->set_flux(Q); },
                    "Imposed total flux Q [m^3/s] of the next steps.")
      .def_property("q_star", [](const Injection& i) { return i.s->scales().q_star(i.s->flux()); },
                    [](Injection& i, double q) { i.s->set_flux(i.s->scales().flux(q)); },
                    "Imposed flux as q* = q mu / (D^2 sigma'0).")
      .def("hold_level",
           [](Injection& i, const py::object& q_star, const py::object& Q) {
             if (q_star.is_none() == Q.is_none())
               throw bad_input("argument", "q_star", "(missing)", "give exactly one of q_star or Q");
             const double flux = Q.is_none() ? i.s->scales().flux(q_star.cast<double>()) : Q.cast<double>();
             i.s->on_level = [&i](const coupling::LevelRecord& r) {
               if (!i.on_level.is_none()) i.on_level(level_dict(r));
             };
             const auto r = i.s->hold_level(flux);
             i.s->on_level = nullptr;
             return level_dict(r);
           },
           "q_star"_a = py::none(), "Q"_a = py::none(),
           "A level at q* (or Q [m^3/s]) ended by the scenario's hold rule ([schedule]); returns its record "
           "(the columns of levels.csv) after calling on_level with it.")
      .def("run_schedule",
           [](Injection& i) {
             py::list out;
             for (double Q : i.s->settings().levels_Q) {
               i.s->on_level = [&i](const coupling::LevelRecord& r) {
                 if (!i.on_level.is_none()) i.on_level(level_dict(r));
               };
               out.append(level_dict(i.s->hold_level(Q)));
               i.s->on_level = nullptr;
             }
             return out;
           },
           "Holds every level of the scenario's schedule in order; returns their records.")
      .def_readwrite("on_level", &Injection::on_level,
                     "Called with each level's record (a dict) at the end of the level; None: nothing.")
      .def_property_readonly("levels", [](const Injection& i) {
             py::list out;
             for (const auto& r : i.s->levels()) out.append(level_dict(r));
             return out;
           }, "Records of the levels held so far (copies).")
      .def_property_readonly("series", [](const Injection& i) {
             py::dict d;
             const auto& names = coupling::series_columns();
             const auto& rows = i.s->series();
             for (std::size_t c = 0; c < names.size(); ++c) {
               py::array_t<double> a(static_cast<py::ssize_t>(rows.size()));
               for (std::size_t r = 0; r < rows.size(); ++r) a.mutable_data()[r] = coupling::series_values(rows[r])[c];
               d[py::str(names[c])] = a;
             }
             return d;
           }, "The series rows so far (every output.series_interval steps), column -> array (copies).")
      .def_property_readonly("positions", [](py::object self) {
             auto& i = self.cast<Injection&>();
             const auto v = i.s->positions();
             return view(reinterpret_cast<const double*>(v.data()), v.size(), 3, self);
           }, "Sphere centres [m], N x 3, read-only VIEW: follows every step; valid for the run's lifetime.")
      .def_property_readonly("velocities", [](py::object self) {
             auto& i = self.cast<Injection&>();
             const auto v = i.s->velocities();
             return view(reinterpret_cast<const double*>(v.data()), v.size(), 3, self);
           }, "Sphere velocities [m/s], N x 3, read-only VIEW (as positions).")
      .def_property_readonly("radii", [](py::object self) {
             auto& i = self.cast<Injection&>();
             const auto v = i.s->radii();
             return view(v.data(), v.size(), 1, self);
           }, "Sphere radii [m], read-only VIEW.")
      .def_property_readonly("fluid_forces", [](py::object self) {
             auto& i = self.cast<Injection&>();
             const auto v = i.s->fluid_force();
             return view(reinterpret_cast<const double*>(v.data()), v.size(), 3, self);
           }, "Fluid force on each sphere [N] from the last pressure solve, N x 3, read-only VIEW (updated at each "
              "solve, i.e. every remesh.fluid_interval steps).")
      .def_property_readonly("pore_pressures", [](py::object self) {
             auto& i = self.cast<Injection&>();
             const auto v = i.s->pore_pressure();
             return view(v.data(), v.size(), 1, self);
           }, "Excess pressure of each pore [Pa] after the last solve, read-only VIEW. INVALID after the next "
              "remesh (the pore set changes; compare `remeshes`): take a copy (np.array(...)) to keep it.")
      .def_property_readonly("pore_centers", [](const Injection& i) {
             return copy_vec3(i.s->network().pore_center);
           }, "Weighted circumcentre of each pore [m], pores x 3 (a COPY of the current mesh's, in the order of "
              "pore_pressures).")
      .def("network",
           [](const Injection& i) {
             const PoreNetwork n = i.s->network();
             std::vector<double> kind(n.pore_kind.begin(), n.pore_kind.end());
             py::array_t<std::int64_t> throats({static_cast<py::ssize_t>(n.throat_pores.size()), py::ssize_t{2}});
             auto t = throats.mutable_unchecked<2>();
             for (std::size_t k = 0; k < n.throat_pores.size(); ++k) {
               t(static_cast<py::ssize_t>(k), 0) = n.throat_pores[k][0];
               t(static_cast<py::ssize_t>(k), 1) = n.throat_pores[k][1];
             }
             return py::dict("pore_center"_a = copy_vec3(n.pore_center), "pore_pressure"_a = copy_doubles(n.pore_pressure),
                             "pore_volume"_a = copy_doubles(n.pore_volume),
                             "pore_fluid_volume"_a = copy_doubles(n.pore_fluid_volume), "pore_kind"_a = copy_doubles(kind),
                             "throat_pores"_a = throats, "throat_conductance"_a = copy_doubles(n.throat_conductance),
                             "throat_flux"_a = copy_doubles(n.throat_flux), "top"_a = n.top);
           },
           "The current pore network as COPIES (what network_NNNN.vtp holds): pore centres, pressures [Pa], "
           "volumes [m^3], kinds (0 interior, 1 bottom, 2 top: p = 0), throats (pore pairs), conductances "
           "[m^3/(Pa s)], fluxes [m^3/s], top plane [m].")
      .def_property_readonly("inlet_pressure", [](const Injection& i) { return i.s->inlet_pressure(); },
                             "Inlet pressure of the last solve [Pa].")
      .def_property_readonly("p_star", [](const Injection& i) { return i.s->scales().p_star(i.s->inlet_pressure()); },
                             "Inlet p* of the last solve.")
      .def_property_readonly("time", [](const Injection& i) { return i.s->time(); }, "Simulated time [s].")
      .def_property_readonly("steps", [](const Injection& i) { return i.s->steps(); })
      .def_property_readonly("remeshes", [](const Injection& i) { return i.s->remeshes(); },
                             "Remeshes so far (each one invalidates pore_pressures views).")
      .def_property_readonly("scales", [](const Injection& i) {
             const auto& s = i.s->scales();
             return py::dict("sigma0_Pa"_a = s.sigma0, "diameter_m"_a = s.diameter, "viscosity_Pa_s"_a = s.viscosity,
                             "depth_m"_a = s.depth, "kc_factor"_a = s.kc_factor);
           }, "sigma'0, D, mu, s and the PFV/Kozeny-Carman factor behind p*, q*, q*_k.")
      .def_property_readonly("schedule_q_star", [](const Injection& i) {
             std::vector<double> q;
             for (double Q : i.s->settings().levels_Q) q.push_back(i.s->scales().q_star(Q));
             return copy_doubles(q);
           }, "q* of the scenario's levels.")
      .def_property_readonly("period_x", [](const Injection& i) { return i.s->period_x(); }, "l [m]")
      .def_property_readonly("period_z", [](const Injection& i) { return i.s->period_z(); }, "s [m]")
      .def_property_readonly("dt", [](const Injection& i) { return i.s->setup_figures().dt; }, "DEM time step [s].")
      .def_property_readonly("kappa0_pfv", [](const Injection& i) { return i.s->setup_figures().kappa0_pfv; });
}
