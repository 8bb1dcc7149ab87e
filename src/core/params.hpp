// Parameter tables: the one place where a scenario key's unit, default, range, meaning and
// destination are written.
//
// Each module owns one ParamTable per TOML section it reads, bound to the fields of its own
// parameter struct (dem::ContactParams, pfv::FlowParams, ...). From that table come
//   * the defaults (read from a default-constructed struct, or from the `defaults` value given to
//     the table when a scenario's default differs on purpose from the library's),
//   * the validation of scenario files (io::Scenario checks every value against the specs),
//   * the reading of a validated scenario into the struct (ParamTable::read),
//   * the validation of a struct filled in code (ParamTable::check, used by constructors),
//   * `--help-scenario` and the tables of docs/scenario.md (schema_markdown).
// A verb's schema lists the tables it composes; two verbs that take the same key compose the same
// table object, so a key has exactly one spec in the program.
//
// Adding a key: add the field (with its default) to the module's struct, then one line to the
// module's table, e.g.
//     .real("viscosity", &FlowParams::viscosity, "Pa s", positive(), "dynamic viscosity mu")
//     .choice("solver", &FlowParams::solver, {{"cholmod", LinearSolver::cholmod},
//                                              {"pcg", LinearSolver::pcg}}, "pressure solver")
//     .real("window", [](auto& p) -> auto& { return p.hold.window; }, "s", positive(), "...")
// (a member pointer, or a generic lambda returning the field for a nested member), then
// regenerate docs/scenario.md from `fluidize <verb> --help-scenario`. A rule between several keys
// goes into the module's reading function and throws ParamSource::error(key, rule).
#pragma once

#include <algorithm>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "core/error.hpp"

namespace fluidize {

/// Accepted interval of a number; the ends are open or closed.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
};
inline Range closed(double lo, double hi) { return {lo, hi, false, false}; }          ///< [lo, hi]
inline Range open(double lo, double hi) { return {lo, hi, true, true}; }              ///< (lo, hi)
inline Range open_closed(double lo, double hi) { return {lo, hi, true, false}; }      ///< (lo, hi]
inline Range closed_open(double lo, double hi) { return {lo, hi, false, true}; }      ///< [lo, hi)
inline Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, true}; }
inline Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false, true}; }

struct ParamSpec {
  enum class Kind { Real, Integer, Boolean, String, RealArray };

  std::string key;   ///< dotted key, e.g. "contact.young"
  Kind kind = Kind::Real;
  std::string unit;  ///< SI unit, "-" for dimensionless
  std::string doc;   ///< one line
  // Numbers (Real, Integer, RealArray elements): default and accepted interval.
  double def = 0.0;
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  std::vector<double> def_array;  ///< RealArray default
  // Strings: default and accepted values (empty = any).
  std::string def_str;
  std::vector<std::string> choices;
  bool path = false;      ///< a file name: resolved against the folder of the file that sets it
  bool required = false;  ///< no default: the key must be given

  /// "must be in (0, 1]" / "must be one of band|disc" / "must be true or false".
  [[nodiscard]] std::string rule() const;
  /// Default as text ("0.3", "band", "required").
  [[nodiscard]] std::string default_text() const;
  /// True when `v` is inside [lo, hi] with the open ends respected (and finite).
  [[nodiscard]] bool accepts(double v) const;
};

/// Helpers to write specs of untyped sections compactly (tests, ad-hoc schemas).
ParamSpec real_param(std::string key, std::string unit, double def, double lo, double hi,
                     std::string doc, bool lo_open = false, bool hi_open = false);
ParamSpec int_param(std::string key, double def, double lo, double hi, std::string doc);
ParamSpec bool_param(std::string key, bool def, std::string doc);
ParamSpec string_param(std::string key, std::string def, std::vector<std::string> choices,
                       std::string doc);

/// One value of a scenario key, after validation.
using ParamValue = std::variant<double, long long, bool, std::string, std::vector<double>>;
/// Every key of a schema with its value (defaults filled in).
using ParamValues = std::map<std::string, ParamValue>;
/// A value as text: shortest numbers, strings in quotes, arrays in brackets.
std::string value_text(const ParamValue& v);

/// A validated scenario as the modules see it (io::Scenario is one): the values, and the error a
/// rule between keys raises, which names the file (or `--set`) that set the key.
class ParamSource {
 public:
  virtual ~ParamSource() = default;
  [[nodiscard]] virtual const ParamValues& values() const = 0;
  [[nodiscard]] virtual InputError error(const std::string& key, const std::string& rule) const = 0;
  /// The file (or `--set`) that set `key`, for an error found after the scenario is read.
  [[nodiscard]] virtual std::string origin(const std::string& /*key*/) const { return "scenario"; }
};

/// A field of a struct outside its spec (ParamTable::check).
struct ParamViolation {
  std::string key, value, rule;
};

/// The specs of one TOML section, without their destination: what validation and docs see.
class ParamSection {
 public:
  ParamSection(std::string name, std::string doc, std::vector<ParamSpec> params = {})
      : name_(std::move(name)), doc_(std::move(doc)), params_(std::move(params)) {}
  virtual ~ParamSection() = default;
  ParamSection(const ParamSection&) = default;
  ParamSection& operator=(const ParamSection&) = default;
  ParamSection(ParamSection&&) = default;
  ParamSection& operator=(ParamSection&&) = default;

  [[nodiscard]] const std::string& name() const { return name_; }  ///< TOML table, e.g. "contact"
  [[nodiscard]] const std::string& doc() const { return doc_; }
  [[nodiscard]] const std::vector<ParamSpec>& params() const { return params_; }

 protected:
  std::string name_, doc_;
  std::vector<ParamSpec> params_;
};

/// The sections a verb reads, in the order of its docs. Several sections may share a TOML table
/// (e.g. dem's grain density and the deposit's cloud keys under [particles]).
using Schema = std::vector<const ParamSection*>;

/// Markdown reference of a schema: one table per TOML section (sections with the same name are
/// listed together), columns key, type, unit, default, accepted, meaning.
std::string schema_markdown(const Schema& schema);

/// A section bound to the fields of the struct P of a module (see the top of this file).
template <class P>
class ParamTable final : public ParamSection {
  template <class F>
  using field_t = std::remove_cvref_t<std::invoke_result_t<F, P&>>;

 public:
  /// `defaults` gives each key's default (normally P{}).
  explicit ParamTable(std::string name, std::string doc, P defaults = P{})
      : ParamSection(std::move(name), std::move(doc)), defaults_(std::move(defaults)) {}

  template <class F>
  ParamTable& real(const std::string& name, F field, std::string unit, Range r, std::string doc) {
    static_assert(std::is_same_v<field_t<F>, double>, "real(): the field must be a double");
    ParamSpec s = spec(name, ParamSpec::Kind::Real, std::move(unit), r, std::move(doc));
    s.def = std::invoke(field, defaults_);
    return add(std::move(s), field);
  }
  template <class F>
  ParamTable& integer(const std::string& name, F field, Range r, std::string doc) {
    static_assert(std::is_integral_v<field_t<F>>, "integer(): the field must be an integer");
    ParamSpec s = spec(name, ParamSpec::Kind::Integer, "-", r, std::move(doc));
    s.def = static_cast<double>(std::invoke(field, defaults_));
    return add(std::move(s), field);
  }
  template <class F>
  ParamTable& flag(const std::string& name, F field, std::string doc) {
    static_assert(std::is_same_v<field_t<F>, bool>, "flag(): the field must be a bool");
    ParamSpec s = spec(name, ParamSpec::Kind::Boolean, "-", {}, std::move(doc));
    s.def = std::invoke(field, defaults_) ? 1.0 : 0.0;
    return add(std::move(s), field);
  }
  template <class F>
  ParamTable& text(const std::string& name, F field, std::string doc) {
    static_assert(std::is_same_v<field_t<F>, std::string>, "text(): the field must be a string");
    ParamSpec s = spec(name, ParamSpec::Kind::String, "-", {}, std::move(doc));
    s.def_str = std::invoke(field, defaults_);
    return add(std::move(s), field);
  }
  /// A file name, resolved against the folder of the scenario file that writes it.
  template <class F>
  ParamTable& path(const std::string& name, F field, std::string doc) {
    static_assert(std::is_same_v<field_t<F>, std::filesystem::path>, "path(): the field must be a path");
    ParamSpec s = spec(name, ParamSpec::Kind::String, "-", {}, std::move(doc));
    s.def_str = std::invoke(field, defaults_).string();
    s.path = true;
    return add(std::move(s), field);
  }
  /// An enum written as one of `names` in the scenario.
  template <class F>
  ParamTable& choice(const std::string& name, F field,
                     std::initializer_list<std::pair<const char*, field_t<F>>> names, std::string doc) {
    using E = field_t<F>;
    ParamSpec s = spec(name, ParamSpec::Kind::String, "-", {}, std::move(doc));
    std::vector<std::pair<std::string, E>> map;
    for (const auto& [text, value] : names) {
      s.choices.emplace_back(text);
      map.emplace_back(text, value);
      if (value == std::invoke(field, defaults_)) s.def_str = text;
    }
    Entry e;
    e.set = [field, map](const ParamValue& v, P& p) {
      for (const auto& [text, value] : map)
        if (text == std::get<std::string>(v)) std::invoke(field, p) = value;
    };
    e.get = [field, map](const P& p) -> ParamValue {
      for (const auto& [text, value] : map)
        if (value == std::invoke(field, p)) return text;
      return std::string("(invalid)");
    };
    params_.push_back(std::move(s));
    entries_.push_back(std::move(e));
    return *this;
  }
  /// A list of numbers, each in `r`.
  template <class F>
  ParamTable& reals(const std::string& name, F field, std::string unit, Range r, std::string doc) {
    static_assert(std::is_same_v<field_t<F>, std::vector<double>>, "reals(): the field must be a vector<double>");
    ParamSpec s = spec(name, ParamSpec::Kind::RealArray, std::move(unit), r, std::move(doc));
    s.def_array = std::invoke(field, defaults_);
    return add(std::move(s), field);
  }

  /// Writes the value of every key of this table found in `source` into `out`.
  void read(const ParamSource& source, P& out) const {
    const ParamValues& v = source.values();
    for (std::size_t i = 0; i < params_.size(); ++i)
      if (auto it = v.find(params_[i].key); it != v.end()) entries_[i].set(it->second, out);
  }
  /// The struct's values as key -> value (for summaries).
  [[nodiscard]] ParamValues values(const P& p) const {
    ParamValues out;
    for (std::size_t i = 0; i < params_.size(); ++i) out[params_[i].key] = entries_[i].get(p);
    return out;
  }
  /// The first field of `p` outside its spec, if any.
  [[nodiscard]] std::optional<ParamViolation> check(const P& p) const {
    for (std::size_t i = 0; i < params_.size(); ++i) {
      const ParamSpec& s = params_[i];
      const ParamValue v = entries_[i].get(p);
      bool ok = true;
      if (const auto* d = std::get_if<double>(&v)) ok = s.accepts(*d);
      else if (const auto* n = std::get_if<long long>(&v)) ok = s.accepts(static_cast<double>(*n));
      else if (const auto* a = std::get_if<std::vector<double>>(&v))
        for (double x : *a) ok = ok && s.accepts(x);
      else if (const auto* t = std::get_if<std::string>(&v); t && !s.choices.empty())
        ok = std::find(s.choices.begin(), s.choices.end(), *t) != s.choices.end();
      if (!ok) return ParamViolation{s.key, value_text(v), s.rule()};
    }
    return std::nullopt;
  }

 private:
  struct Entry {
    std::function<void(const ParamValue&, P&)> set;
    std::function<ParamValue(const P&)> get;
  };

  ParamSpec spec(const std::string& name, ParamSpec::Kind kind, std::string unit, Range r,
                 std::string doc) const {
    ParamSpec s;
    s.key = name_ + "." + name;
    s.kind = kind;
    s.unit = std::move(unit);
    s.doc = std::move(doc);
    s.lo = r.lo;
    s.hi = r.hi;
    s.lo_open = r.lo_open;
    s.hi_open = r.hi_open;
    return s;
  }

  template <class F>
  ParamTable& add(ParamSpec s, F field) {
    using T = field_t<F>;
    Entry e;
    e.set = [field](const ParamValue& v, P& p) {
      if constexpr (std::is_same_v<T, double> || std::is_same_v<T, bool> ||
                    std::is_same_v<T, std::string> || std::is_same_v<T, std::vector<double>>)
        std::invoke(field, p) = std::get<T>(v);
      else if constexpr (std::is_same_v<T, std::filesystem::path>)
        std::invoke(field, p) = std::get<std::string>(v);
      else
        std::invoke(field, p) = static_cast<T>(std::get<long long>(v));
    };
    e.get = [field](const P& p) -> ParamValue {
      const T& x = std::invoke(field, p);
      if constexpr (std::is_same_v<T, double> || std::is_same_v<T, bool> ||
                    std::is_same_v<T, std::string> || std::is_same_v<T, std::vector<double>>)
        return x;
      else if constexpr (std::is_same_v<T, std::filesystem::path>)
        return x.string();
      else
        return static_cast<long long>(x);
    };
    params_.push_back(std::move(s));
    entries_.push_back(std::move(e));
    return *this;
  }

  P defaults_;
  std::vector<Entry> entries_;
};

}  // namespace fluidize
