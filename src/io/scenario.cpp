#include "io/scenario.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <toml++/toml.h>

namespace fluidize::io {

namespace {

using Kind = ParamSpec::Kind;

std::string node_text(const toml::node& n) {
  std::ostringstream s;
  if (auto t = n.as_string()) return "\"" + t->get() + "\"";
  if (n.is_table()) return "{table}";
  n.visit([&s](const auto& v) { s << v; });
  return s.str();
}

void flatten(const toml::table& t, const std::string& prefix,
             std::vector<std::pair<std::string, const toml::node*>>& out) {
  for (const auto& [k, v] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* sub = v.as_table()) {
      flatten(*sub, key, out);
    } else {
      out.emplace_back(key, &v);
    }
  }
}

}  // namespace

Scenario::Scenario(const std::filesystem::path& path, const Schema& schema) {
  std::ifstream in(path);
  if (!in) throw bad_input(path.string(), "scenario", path.string(), "must be a readable TOML file");
  std::stringstream ss;
  ss << in.rdbuf();
  dir_ = path.parent_path();
  load(ss.str(), path.string(), schema);
}

Scenario Scenario::from_string(const std::string& text, const std::string& name, const Schema& schema) {
  Scenario s;
  s.load(text, name, schema);
  return s;
}

void Scenario::load(const std::string& text, const std::string& name, const Schema& schema) {
  file_ = name;
  for (const auto& sec : schema)
    for (const auto& p : sec.params) specs_[p.key] = p;

  toml::table root;
  try {
    root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    const auto& src = e.source();
    throw InputError(fmt::format("{}: line {} column {}: TOML syntax error: {}", name,
                                 src.begin.line, src.begin.column, e.description()));
  }
  std::vector<std::pair<std::string, const toml::node*>> leaves;
  flatten(root, "", leaves);
  for (const auto& [key, node] : leaves) {
    auto it = specs_.find(key);
    if (it == specs_.end()) {
      // Suggest keys that share the last component, to help with a key put in the wrong table.
      const auto last = key.substr(key.rfind('.') == std::string::npos ? 0 : key.rfind('.') + 1);
      std::string hint;
      for (const auto& [k, _] : specs_)
        if (k == last || (k.size() > last.size() && k.compare(k.size() - last.size() - 1, std::string::npos, "." + last) == 0))
          hint += (hint.empty() ? "" : ", ") + k;
      throw bad_input(name, key, node_text(*node),
                      hint.empty() ? "unknown key (see --help-scenario for the accepted keys)"
                                   : "unknown key (did you mean " + hint + "?)");
    }
    const ParamSpec& p = it->second;
    const std::string vt = node_text(*node);
    switch (p.kind) {
      case Kind::Real: {
        double v;
        if (auto f = node->as_floating_point()) v = f->get();
        else if (auto i = node->as_integer()) v = static_cast<double>(i->get());
        else throw bad_input(name, key, vt, p.rule() + (p.unit != "-" ? " " + p.unit : ""));
        if (!p.accepts(v)) throw bad_input(name, key, vt, p.rule() + (p.unit != "-" ? " " + p.unit : ""));
        values_[key] = v;
        break;
      }
      case Kind::Integer: {
        auto i = node->as_integer();
        if (!i || !p.accepts(static_cast<double>(i->get()))) throw bad_input(name, key, vt, p.rule());
        values_[key] = static_cast<long long>(i->get());
        break;
      }
      case Kind::Boolean: {
        auto b = node->as_boolean();
        if (!b) throw bad_input(name, key, vt, p.rule());
        values_[key] = b->get();
        break;
      }
      case Kind::String: {
        auto s = node->as_string();
        if (!s) throw bad_input(name, key, vt, p.rule());
        if (!p.choices.empty() &&
            std::find(p.choices.begin(), p.choices.end(), s->get()) == p.choices.end())
          throw bad_input(name, key, vt, p.rule());
        values_[key] = s->get();
        break;
      }
      case Kind::RealArray: {
        auto a = node->as_array();
        if (!a) throw bad_input(name, key, vt, p.rule());
        std::vector<double> v;
        for (const auto& e : *a) {
          double x;
          if (auto f = e.as_floating_point()) x = f->get();
          else if (auto i = e.as_integer()) x = static_cast<double>(i->get());
          else throw bad_input(name, key, vt, p.rule());
          if (!p.accepts(x)) throw bad_input(name, key, vt, p.rule());
          v.push_back(x);
        }
        values_[key] = v;
        break;
      }
    }
    given_[key] = true;
  }
  for (const auto& [key, p] : specs_) {
    if (values_.count(key)) continue;
    if (p.required) throw bad_input(name, key, "(missing)", "is required; " + p.rule());
    switch (p.kind) {
      case Kind::Real: values_[key] = p.def; break;
      case Kind::Integer: values_[key] = static_cast<long long>(p.def); break;
      case Kind::Boolean: values_[key] = p.def != 0.0; break;
      case Kind::String: values_[key] = p.def_str; break;
      case Kind::RealArray: values_[key] = std::vector<double>{}; break;
    }
  }
}

const ParamSpec& Scenario::spec(const std::string& key) const {
  auto it = specs_.find(key);
  if (it == specs_.end()) throw std::logic_error("scenario key not in schema: " + key);
  return it->second;
}

double Scenario::real(const std::string& key) const {
  (void)spec(key);
  return std::get<double>(values_.at(key));
}
long long Scenario::integer(const std::string& key) const {
  (void)spec(key);
  return std::get<long long>(values_.at(key));
}
bool Scenario::flag(const std::string& key) const {
  (void)spec(key);
  return std::get<bool>(values_.at(key));
}
std::string Scenario::str(const std::string& key) const {
  (void)spec(key);
  return std::get<std::string>(values_.at(key));
}
std::vector<double> Scenario::reals(const std::string& key) const {
  (void)spec(key);
  return std::get<std::vector<double>>(values_.at(key));
}
bool Scenario::given(const std::string& key) const { return given_.count(key) != 0; }

std::string Scenario::value_text(const std::string& key) const {
  const auto& v = values_.at(key);
  if (auto d = std::get_if<double>(&v)) return fmt::format("{:g}", *d);
  if (auto i = std::get_if<long long>(&v)) return fmt::format("{}", *i);
  if (auto b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  if (auto s = std::get_if<std::string>(&v)) return "\"" + *s + "\"";
  const auto& a = std::get<std::vector<double>>(v);
  std::string t = "[";
  for (std::size_t i = 0; i < a.size(); ++i) t += fmt::format("{}{:g}", i ? ", " : "", a[i]);
  return t + "]";
}

InputError Scenario::error(const std::string& key, const std::string& rule) const {
  return bad_input(file_, key, value_text(key), rule);
}

}  // namespace fluidize::io
