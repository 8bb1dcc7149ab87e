#include "io/scenario.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <toml++/toml.h>

namespace fluidize::io {

namespace fs = std::filesystem;

namespace detail {
/// One source of keys: a file of the extends chain or one --set.
struct ScenarioLayer {
  std::string name;  ///< file as shown in messages, or "--set"
  fs::path dir;      ///< folder against which its relative paths are resolved
  std::shared_ptr<toml::table> table;  ///< owns the nodes below
  std::vector<std::pair<std::string, const toml::node*>> leaves;  ///< dotted key -> value
};
}  // namespace detail

namespace {

using Kind = ParamSpec::Kind;
using detail::ScenarioLayer;

std::string node_text(const toml::node& n) {
  if (auto t = n.as_string()) return "\"" + t->get() + "\"";
  if (auto f = n.as_floating_point()) {
    // shortest round-trip digits, and ".0" kept on a whole number so it reads as written
    std::string s = format_number(f->get());
    if (std::isfinite(f->get()) && s.find_first_of(".e") == std::string::npos) s += ".0";
    return s;
  }
  if (auto i = n.as_integer()) return fmt::format("{}", i->get());
  if (auto b = n.as_boolean()) return b->get() ? "true" : "false";
  if (n.is_table()) return "{table}";
  if (auto a = n.as_array()) {
    std::string s = "[";
    for (std::size_t k = 0; k < a->size(); ++k) s += (k ? ", " : "") + node_text(*a->get(k));
    return s + "]";
  }
  std::ostringstream s;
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

/// TOML outside strings and comments is ASCII (bare keys, numbers, punctuation). Non-ASCII bytes
/// there are refused before toml++ sees them: Debian's toml++ 3.x reaches an unreachable point
/// (undefined behaviour) on some of them, found by bench/fuzz (tests/io/fuzz_cases/scenario).
void check_ascii_outside_strings(const std::string& text, const std::string& name) {
  enum class St { normal, comment, basic, literal, ml_basic, ml_literal } st = St::normal;
  std::size_t i = text.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;  // a byte order mark
  std::size_t line = 1, col0 = 0;
  auto at = [&](std::size_t k, const char* w) { return text.compare(k, std::strlen(w), w) == 0; };
  for (; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      col0 = i + 1;
      if (st == St::comment) st = St::normal;
      continue;
    }
    switch (st) {
      case St::normal:
        if (c == '#') st = St::comment;
        else if (at(i, "\"\"\"")) { st = St::ml_basic; i += 2; }
        else if (c == '"') st = St::basic;
        else if (at(i, "'''")) { st = St::ml_literal; i += 2; }
        else if (c == '\'') st = St::literal;
        else if (static_cast<unsigned char>(c) >= 0x80)
          throw InputError(fmt::format("{}: line {} column {}: TOML syntax error: a character outside the ASCII "
                                       "set is allowed only in strings and comments",
                                       name, line, i - col0 + 1));
        break;
      case St::comment: break;
      case St::basic:
        if (c == '\\') ++i;
        else if (c == '"') st = St::normal;
        break;
      case St::ml_basic:
        if (c == '\\') ++i;
        else if (at(i, "\"\"\"")) { st = St::normal; i += 2; }
        break;
      case St::literal:
        if (c == '\'') st = St::normal;
        break;
      case St::ml_literal:
        if (at(i, "'''")) { st = St::normal; i += 2; }
        break;
    }
  }
}

std::shared_ptr<toml::table> parse(const std::string& text, const std::string& name) {
  check_ascii_outside_strings(text, name);
  try {
    return std::make_shared<toml::table>(toml::parse(text, name));
  } catch (const toml::parse_error& e) {
    const auto& src = e.source();
    throw InputError(fmt::format("{}: line {} column {}: TOML syntax error: {}", name,
                                 src.begin.line, src.begin.column, e.description()));
  }
}

bool read_text(const fs::path& path, std::string& text) {
  std::ifstream in(path);
  if (!in) return false;
  std::stringstream ss;
  ss << in.rdbuf();
  text = ss.str();
  return true;
}

/// Reads the layer `name` (text already loaded) and, first, the files it extends. `chain` holds
/// the canonical paths of the files that extend it (to refuse a cycle), `shown` their names.
void read_layer(const std::string& text, const std::string& name, const fs::path& dir,
                const fs::path& canonical, std::vector<fs::path>& chain,
                std::vector<std::string>& shown, std::vector<ScenarioLayer>& out) {
  ScenarioLayer layer;
  layer.name = name;
  layer.dir = dir;
  layer.table = parse(text, name);
  if (const toml::node* ext = layer.table->get("extends")) {
    const auto* base = ext->as_string();
    if (!base || base->get().empty())
      throw bad_input(name, "extends", node_text(*ext), "must be a string naming a TOML file");
    const fs::path written(base->get());
    const fs::path file = written.is_relative() ? (dir / written).lexically_normal() : written;
    const fs::path key = fs::weakly_canonical(fs::absolute(file));
    chain.push_back(canonical);
    shown.push_back(name);
    if (const auto it = std::find(chain.begin(), chain.end(), key); it != chain.end()) {
      std::string cycle;
      for (auto k = static_cast<std::size_t>(it - chain.begin()); k < shown.size(); ++k)
        cycle += shown[k] + " -> ";
      throw bad_input(name, "extends", node_text(*ext),
                      fmt::format("is a cycle: {}{} (a file cannot extend itself, directly or "
                                  "through others)", cycle, file.string()));
    }
    std::string base_text;
    std::error_code ec;
    if (fs::is_directory(file, ec) || !read_text(file, base_text))
      throw bad_input(name, "extends", node_text(*ext),
                      fmt::format("must name a readable TOML file ({} not found; the path is "
                                  "relative to the folder of {})", file.string(), name));
    read_layer(base_text, file.string(), file.parent_path(), key, chain, shown, out);
    chain.pop_back();
    shown.pop_back();
    layer.table->erase("extends");
  }
  flatten(*layer.table, "", layer.leaves);
  out.push_back(std::move(layer));
}

ScenarioLayer override_layer(const std::string& text) {
  const auto eq = text.find('=');
  auto trim = [](std::string s) {
    const auto b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
    return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
  };
  const std::string key = eq == std::string::npos ? std::string() : trim(text.substr(0, eq));
  if (key.empty() || key.find_first_of(" \t\"'[]") != std::string::npos)
    throw bad_input("--set", "\"" + text + "\"", "\"" + text + "\"", "must be section.key=value");
  const std::string value = trim(text.substr(eq + 1));
  ScenarioLayer layer;
  layer.name = "--set";
  bool ascii = true;  // non-ASCII outside quotes is not a TOML value (and is kept from toml++)
  try {
    check_ascii_outside_strings("v = " + value, "--set");
  } catch (const InputError&) {
    ascii = false;
  }
  try {
    if (!ascii) throw toml::parse_error("non-ASCII", toml::source_region{});
    layer.table = std::make_shared<toml::table>(toml::parse("v = " + value, std::string_view("--set")));
  } catch (const toml::parse_error&) {  // not a TOML value: the text itself, as a string
    layer.table = std::make_shared<toml::table>();
    layer.table->insert("v", value);
  }
  layer.leaves.emplace_back(key, layer.table->get("v"));
  return layer;
}

/// Accepted keys to suggest for an unknown `key`: those with the same last component (a key put
/// in the wrong table), else the nearest keys by edit distance when close enough to be a typo.
std::string suggestion(const std::string& key, const std::map<std::string, ParamSpec>& specs) {
  const auto dot = key.rfind('.');
  const std::string last = key.substr(dot == std::string::npos ? 0 : dot + 1);
  std::string hint;
  for (const auto& [k, _] : specs) {
    const auto kd = k.rfind('.');
    if (k.substr(kd == std::string::npos ? 0 : kd + 1) == last) hint += (hint.empty() ? "" : ", ") + k;
  }
  if (!hint.empty()) return hint;
  std::size_t best = std::string::npos;
  for (const auto& [k, _] : specs) best = std::min(best, key_distance(key, k));
  if (best > std::max<std::size_t>(2, key.size() / 4)) return {};
  for (const auto& [k, _] : specs)
    if (key_distance(key, k) == best) hint += (hint.empty() ? "" : ", ") + k;
  return hint;
}

}  // namespace

std::size_t key_distance(const std::string& a, const std::string& b) {
  // optimal string alignment distance, three rows
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::size_t> prev2(m + 1), prev(m + 1), cur(m + 1);
  for (std::size_t j = 0; j <= m; ++j) prev[j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        cur[j] = std::min(cur[j], prev2[j - 2] + 1);
    }
    prev2.swap(prev);
    prev.swap(cur);
  }
  return prev[m];
}

Scenario::Scenario(const fs::path& path, const Schema& schema, const std::vector<std::string>& overrides) {
  std::string text;
  std::error_code ec;
  if (fs::is_directory(path, ec))
    throw bad_input(path.string(), "scenario", path.string(), "must be a readable TOML file (it is a folder)");
  if (!read_text(path, text))
    throw bad_input(path.string(), "scenario", path.string(), "must be a readable TOML file");
  std::vector<ScenarioLayer> layers;
  std::vector<fs::path> chain;
  std::vector<std::string> shown;
  read_layer(text, path.string(), path.parent_path(), fs::weakly_canonical(fs::absolute(path)), chain,
             shown, layers);
  for (const auto& o : overrides) layers.push_back(override_layer(o));
  overrides_ = overrides;
  load(layers, schema);
}

Scenario Scenario::from_string(const std::string& text, const std::string& name, const Schema& schema,
                               const std::vector<std::string>& overrides, const fs::path& dir) {
  Scenario s;
  std::vector<ScenarioLayer> layers;
  std::vector<fs::path> chain;
  std::vector<std::string> shown;
  read_layer(text, name, dir, fs::weakly_canonical(fs::absolute(dir / name)), chain, shown, layers);
  for (const auto& o : overrides) layers.push_back(override_layer(o));
  s.overrides_ = overrides;
  s.load(layers, schema);
  return s;
}

void Scenario::load(const std::vector<ScenarioLayer>& layers, const Schema& schema) {
  // layers: the deepest base first, then the files that extend it, the scenario file, the --set's
  for (auto it = layers.rbegin(); it != layers.rend(); ++it)
    if (it->name != "--set") files_.push_back(it->name);
  file_ = files_.empty() ? std::string() : files_.front();
  for (const ParamSection* sec : schema)
    for (const auto& p : sec->params()) specs_[p.key] = p;

  // merge: a later layer replaces a key of an earlier one
  std::map<std::string, std::pair<const toml::node*, const ScenarioLayer*>> merged;
  for (const auto& layer : layers)
    for (const auto& [key, node] : layer.leaves) merged[key] = {node, &layer};

  for (const auto& [key, source] : merged) {
    const auto& [node, layer] = source;
    const std::string& name = layer->name;
    auto it = specs_.find(key);
    if (it == specs_.end()) {
      const std::string hint = suggestion(key, specs_);
      throw bad_input(name, key, node_text(*node),
                      hint.empty() ? "unknown key (see --help-scenario for the accepted keys)"
                                   : "unknown key (did you mean " + hint + "?)");
    }
    const ParamSpec& p = it->second;
    const std::string vt = node_text(*node);
    const std::string unit = p.unit != "-" && !p.unit.empty() ? " " + p.unit : "";
    switch (p.kind) {
      case Kind::Real: {
        double v;
        if (auto f = node->as_floating_point()) v = f->get();
        else if (auto i = node->as_integer()) v = static_cast<double>(i->get());
        else throw bad_input(name, key, vt, p.rule() + unit);
        if (!p.accepts(v)) throw bad_input(name, key, vt, p.rule() + unit);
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
        std::string v = s->get();
        if (p.path && !v.empty() && fs::path(v).is_relative() && !layer->dir.empty())
          v = (layer->dir / v).lexically_normal().string();
        values_[key] = v;
        break;
      }
      case Kind::RealArray: {
        auto a = node->as_array();
        if (!a) throw bad_input(name, key, vt, p.rule() + unit);
        std::vector<double> v;
        for (const auto& e : *a) {
          double x;
          if (auto f = e.as_floating_point()) x = f->get();
          else if (auto i = e.as_integer()) x = static_cast<double>(i->get());
          else throw bad_input(name, key, vt, p.rule() + unit);
          if (!p.accepts(x)) throw bad_input(name, key, vt, p.rule() + unit);
          v.push_back(x);
        }
        values_[key] = v;
        break;
      }
    }
    origin_[key] = name;
  }
  for (const auto& [key, p] : specs_) {
    if (values_.count(key)) continue;
    if (p.required) throw bad_input(file_, key, "(missing)", "is required; " + p.rule());
    switch (p.kind) {
      case Kind::Real: values_[key] = p.def; break;
      case Kind::Integer: values_[key] = static_cast<long long>(p.def); break;
      case Kind::Boolean: values_[key] = p.def != 0.0; break;
      case Kind::String: values_[key] = p.def_str; break;
      case Kind::RealArray: values_[key] = p.def_array; break;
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

std::string Scenario::origin(const std::string& key) const {
  const auto it = origin_.find(key);
  return it != origin_.end() ? it->second : file_;
}

InputError Scenario::error(const std::string& key, const std::string& rule) const {
  (void)spec(key);
  return bad_input(origin(key), key, value_text(values_.at(key)), rule);
}

nlohmann::json Scenario::record() const {
  nlohmann::json values = nlohmann::json::object();
  for (const auto& entry : values_) {
    const std::string& key = entry.first;  // a named variable: clang 14 cannot capture a binding
    std::visit([&values, &key](const auto& x) { values[key] = x; }, entry.second);
  }
  return {{"files", files_}, {"set", overrides_}, {"values", values}};
}

}  // namespace fluidize::io
