// Parameter metadata: the one place where a scenario key's unit, default, range and meaning are
// written. Module parameter structs list their fields as ParamSpec values right beside the struct;
// the same text then serves `--help-scenario`, docs/scenario.md and the validation error message.
// This header has no parsing: io/scenario reads TOML against these specs.
#pragma once

#include <limits>
#include <string>
#include <vector>

namespace fluidize {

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
  // Strings: default and accepted values (empty = any).
  std::string def_str;
  std::vector<std::string> choices;
  bool required = false;  ///< no default: the key must be given

  /// "must be in (0, 1]" / "must be one of band|disc" / "must be true or false".
  [[nodiscard]] std::string rule() const;
  /// Default as text ("0.3", "band", "required").
  [[nodiscard]] std::string default_text() const;
  /// True when `v` is inside [lo, hi] with the open ends respected (and finite).
  [[nodiscard]] bool accepts(double v) const;
};

/// Helpers to write specs compactly.
ParamSpec real_param(std::string key, std::string unit, double def, double lo, double hi,
                     std::string doc, bool lo_open = false, bool hi_open = false);
ParamSpec int_param(std::string key, double def, double lo, double hi, std::string doc);
ParamSpec bool_param(std::string key, bool def, std::string doc);
ParamSpec string_param(std::string key, std::string def, std::vector<std::string> choices,
                       std::string doc);

/// A schema is an ordered list of specs; `section` names the TOML table for the docs.
struct ParamSection {
  std::string name;  ///< e.g. "contact"
  std::string doc;
  std::vector<ParamSpec> params;
};
using Schema = std::vector<ParamSection>;

/// Markdown reference of a schema (one table per section): key, type, unit, default, range, doc.
std::string schema_markdown(const Schema& schema);

}  // namespace fluidize
