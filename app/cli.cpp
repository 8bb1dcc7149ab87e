#include "app/cli.hpp"

#include "core/error.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace fluidize::app {

void register_verbs(CLI::App& app, Action& action) {
  register_analytic(app, action);
  register_deposit(app, action);
  register_permeability(app, action);
  register_import(app, action);
  register_inject(app, action);
  register_measure(app, action);
  register_columns(app, action);
  auto* bench = app.add_subcommand("bench", "Benchmarks (timings; not tests)");
  bench->require_subcommand(0, 1);  // main reports a missing verb; CLI11 then names unknown options
  register_bench_dem(*bench, action);
  register_bench_pfv(*bench, action);
  register_bench_measure(*bench, action);
}

CLI::Validator in_range(double lo, double hi, bool open_lo, bool open_hi, const std::string& unit) {
  auto fmtnum = [](double v) {
    return std::isinf(v) ? std::string(v > 0 ? "inf" : "-inf") : format_number(v);
  };
  const std::string range = fmt::format("{}{}, {}{}{}", open_lo ? "(" : "[", fmtnum(lo), fmtnum(hi),
                                        open_hi ? ")" : "]", unit.empty() ? "" : " " + unit);
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        double v = 0.0;
        std::size_t used = 0;
        try {
          v = std::stod(s, &used);
        } catch (...) {
          used = 0;
        }
        if (used != s.size() || !std::isfinite(v) || (open_lo ? !(v > lo) : !(v >= lo)) ||
            (open_hi ? !(v < hi) : !(v <= hi)))
          return fmt::format("value {} must be a finite number in {}", s, range);
        return {};
      },
      range);
}

CLI::Validator positive(const std::string& unit) {
  return in_range(0.0, std::numeric_limits<double>::infinity(), true, true, unit);
}

CLI::Validator non_negative(const std::string& unit) {
  return in_range(0.0, std::numeric_limits<double>::infinity(), false, true, unit);
}

void add_scenario_options(CLI::App* cmd, ScenarioOptions& o) {
  cmd->add_option("scenario", o.file, "scenario TOML file (keys: --help-scenario; may `extends` another)");
  cmd->add_option("--set", o.sets,
                  "override a scenario key, section.key=value (a TOML value; text that is not one is a "
                  "string); repeatable, applied after the files")
      ->allow_extra_args(false);
  cmd->add_flag("--help-scenario", o.help, "print the scenario keys (unit, default, range) and exit");
  cmd->add_option("--out", o.out, "output folder (created)");
  cmd->add_flag("--quiet", o.quiet, "no progress line on stderr");
  cmd->add_flag("--json", o.json, "print summary.json on stdout");
  cmd->add_option("--threads", o.threads,
                  "OpenMP threads [-], in [1, 256] (sets run.threads)")
      ->check(CLI::Range(1, 256));
}

std::vector<std::string> ScenarioOptions::overrides() const {
  std::vector<std::string> v = sets;
  if (threads > 0) v.push_back(fmt::format("run.threads={}", threads));
  return v;
}

bool print_help_or_check(const ScenarioOptions& o, const Schema& schema, const std::string& title) {
  if (o.help) {
    fmt::print("{}{}", title.empty() ? "" : title + "\n\n", schema_markdown(schema));
    return true;
  }
  if (o.file.empty())
    throw bad_input("option", "scenario", "(missing)", "a scenario TOML file is required (see --help-scenario)");
  if (o.out.empty()) throw bad_input("option", "--out", "(missing)", "an output folder is required");
  return false;
}

namespace {
const ParamSpec& spec_of(const ParamSection& table, const std::string& key) {
  const auto& ps = table.params();
  const auto it = std::find_if(ps.begin(), ps.end(), [&](const ParamSpec& p) { return p.key == key; });
  if (it == ps.end()) throw std::logic_error("no scenario key " + key + " in [" + table.name() + "]");
  return *it;
}
}  // namespace

CLI::Option* add_choice_option(CLI::App* cmd, const std::string& flag, const ParamSection& table,
                               const std::string& key, std::string& value) {
  const ParamSpec& s = spec_of(table, key);
  value = s.def_str;
  return cmd->add_option(flag, value, fmt::format("{} (parameter {})", s.doc, key))
      ->check(CLI::IsMember(s.choices))
      ->capture_default_str();
}

InputError OptionValues::error(const std::string& key, const std::string& rule) const {
  return bad_input("option", key, value_text(v.at(key)), rule);
}

CLI::Option* add_param_option(CLI::App* cmd, const std::string& flag, const ParamSection& table,
                              const std::string& key, double& value) {
  const ParamSpec* it = &spec_of(table, key);
  value = it->def;
  const std::string unit = it->unit == "-" ? std::string() : it->unit;
  return cmd
      ->add_option(flag, value,
                   fmt::format("{}{} (parameter {})", it->doc, unit.empty() ? "" : " [" + unit + "]", key))
      ->check(in_range(it->lo, it->hi, it->lo_open, it->hi_open, unit))
      ->capture_default_str();
}

}  // namespace fluidize::app
