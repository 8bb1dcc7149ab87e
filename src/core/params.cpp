#include "core/params.hpp"

#include <fmt/format.h>

#include <cmath>

namespace fluidize {

std::string value_text(const ParamValue& v) {
  if (const auto* d = std::get_if<double>(&v)) return format_number(*d);
  if (const auto* i = std::get_if<long long>(&v)) return fmt::format("{}", *i);
  if (const auto* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  if (const auto* s = std::get_if<std::string>(&v)) return "\"" + *s + "\"";
  const auto& a = std::get<std::vector<double>>(v);
  std::string t = "[";
  for (std::size_t i = 0; i < a.size(); ++i) t += (i ? ", " : "") + format_number(a[i]);
  return t + "]";
}

std::string ParamSpec::rule() const {
  switch (kind) {
    case Kind::Boolean:
      return "must be true or false";
    case Kind::String: {
      if (choices.empty()) return "must be a string";
      std::string s = "must be one of ";
      for (std::size_t i = 0; i < choices.size(); ++i) s += (i ? "|" : "") + choices[i];
      return s;
    }
    default: {
      std::string what = kind == Kind::Integer ? "an integer" : "a finite number";
      if (kind == Kind::RealArray) what = "an array of finite numbers, each";
      return fmt::format("must be {} in {}{}, {}{}", what, lo_open ? "(" : "[", format_number(lo),
                         format_number(hi), hi_open ? ")" : "]");
    }
  }
}

std::string ParamSpec::default_text() const {
  if (required) return "required";
  switch (kind) {
    case Kind::Boolean:
      return def != 0.0 ? "true" : "false";
    case Kind::String:
      return def_str.empty() ? "\"\"" : def_str;
    case Kind::RealArray:
      return value_text(def_array);
    default:
      return format_number(def);
  }
}

bool ParamSpec::accepts(double v) const {
  if (!std::isfinite(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

ParamSpec real_param(std::string key, std::string unit, double def, double lo, double hi,
                     std::string doc, bool lo_open, bool hi_open) {
  ParamSpec s;
  s.key = std::move(key);
  s.kind = ParamSpec::Kind::Real;
  s.unit = std::move(unit);
  s.def = def;
  s.lo = lo;
  s.hi = hi;
  s.lo_open = lo_open;
  s.hi_open = hi_open;
  s.doc = std::move(doc);
  return s;
}

ParamSpec int_param(std::string key, double def, double lo, double hi, std::string doc) {
  ParamSpec s = real_param(std::move(key), "-", def, lo, hi, std::move(doc));
  s.kind = ParamSpec::Kind::Integer;
  return s;
}

ParamSpec bool_param(std::string key, bool def, std::string doc) {
  ParamSpec s = real_param(std::move(key), "-", def ? 1.0 : 0.0, 0.0, 1.0, std::move(doc));
  s.kind = ParamSpec::Kind::Boolean;
  return s;
}

ParamSpec string_param(std::string key, std::string def, std::vector<std::string> choices,
                       std::string doc) {
  ParamSpec s = real_param(std::move(key), "-", 0.0, 0.0, 0.0, std::move(doc));
  s.kind = ParamSpec::Kind::String;
  s.def_str = std::move(def);
  s.choices = std::move(choices);
  return s;
}

std::string schema_markdown(const Schema& schema) {
  // sections sharing a TOML table are listed together, in the order the table first appears
  std::vector<std::string> order;
  std::map<std::string, std::vector<const ParamSection*>> by_name;
  for (const ParamSection* sec : schema) {
    if (!by_name.count(sec->name())) order.push_back(sec->name());
    by_name[sec->name()].push_back(sec);
  }
  std::string out;
  for (const auto& name : order) {
    std::string doc;
    for (const ParamSection* sec : by_name[name])
      if (!sec->doc().empty()) doc += (doc.empty() ? "" : " ") + sec->doc();
    out += fmt::format("### `[{}]`\n\n{}\n\n", name, doc);
    out += "| key | type | unit | default | accepted | meaning |\n";
    out += "| --- | --- | --- | --- | --- | --- |\n";
    for (const ParamSection* sec : by_name[name]) {
      for (const auto& p : sec->params()) {
        const char* type = "real";
        switch (p.kind) {
          case ParamSpec::Kind::Integer: type = "integer"; break;
          case ParamSpec::Kind::Boolean: type = "bool"; break;
          case ParamSpec::Kind::String: type = p.path ? "path" : "string"; break;
          case ParamSpec::Kind::RealArray: type = "array of real"; break;
          default: break;
        }
        std::string rule = p.rule();
        if (rule.rfind("must be ", 0) == 0) rule = rule.substr(8);
        out += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", p.key, type, p.unit,
                           p.default_text(), rule, p.doc);
      }
    }
    out += "\n";
  }
  return out;
}

}  // namespace fluidize
