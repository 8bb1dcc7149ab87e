// Shared pieces of the command line: verb registration, range validators whose messages follow
// the project's rule (option, value, accepted range), and the common flags.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "core/params.hpp"

namespace fluidize::app {

/// A verb's body; returns the process exit status. Set by the subcommand's callback, run by main
/// inside the handler that turns InputError into exit status 2.
using Action = std::function<int()>;

/// Each verb family registers its subcommands on `parent` and, when one is selected, stores its
/// body in `action`.
void register_analytic(CLI::App& parent, Action& action);
void register_deposit(CLI::App& parent, Action& action);
void register_permeability(CLI::App& parent, Action& action);
void register_import(CLI::App& parent, Action& action);
void register_inject(CLI::App& parent, Action& action);
void register_measure(CLI::App& parent, Action& action);
void register_bench_dem(CLI::App& bench, Action& action);
void register_bench_pfv(CLI::App& bench, Action& action);
void register_bench_measure(CLI::App& bench, Action& action);
/// Every verb of `fluidize` on `app` (analytic, deposit, permeability, import, inject, measure,
/// columns, bench ...): the one registration used by the executable (main.cpp) and by the Python
/// module's fluidize.cli(), so both accept the same verbs.
void register_verbs(CLI::App& app, Action& action);
/// `fluidize columns`: prints the dictionary of output columns (io/columns.hpp).
void register_columns(CLI::App& parent, Action& action);

/// Number validators. `open_lo`/`open_hi` exclude the end; the error names the value and the
/// interval, e.g. "value 1.5 must be in (0, 1]"; CLI11 prefixes the option name. NaN and inf are
/// refused.
CLI::Validator in_range(double lo, double hi, bool open_lo = false, bool open_hi = false,
                        const std::string& unit = "");
/// x > 0 (finite).
CLI::Validator positive(const std::string& unit = "");
/// x >= 0 (finite).
CLI::Validator non_negative(const std::string& unit = "");

/// The options of a verb that runs a scenario: the file, `--set section.key=value` (repeatable),
/// `--help-scenario`, `--out`, `--quiet`, `--json`.
struct ScenarioOptions {
  std::string file;
  std::vector<std::string> sets;
  bool help = false;
  std::string out;
  bool quiet = false, json = false;
  int threads = 0;  ///< --threads (0: not given; the scenario's run.threads)
  /// The --set list, then run.threads from --threads when given (the option wins over the files).
  [[nodiscard]] std::vector<std::string> overrides() const;
};
void add_scenario_options(CLI::App* cmd, ScenarioOptions& o);
/// With --help-scenario: prints `title` (if any) and the tables of `schema`, returns true.
/// Otherwise checks that a scenario file and --out are given (InputError) and returns false.
bool print_help_or_check(const ScenarioOptions& o, const Schema& schema, const std::string& title = "");

/// A choice option (an enum of a table, e.g. fluid.solver): accepted names and default from the
/// spec; read it into the struct with OptionValues and the table's read().
CLI::Option* add_choice_option(CLI::App* cmd, const std::string& flag, const ParamSection& table,
                               const std::string& key, std::string& value);

/// Option values under their scenario keys, for a table's read() (errors name "option").
struct OptionValues final : ParamSource {
  ParamValues v;
  [[nodiscard]] const ParamValues& values() const override { return v; }
  [[nodiscard]] InputError error(const std::string& key, const std::string& rule) const override;
};

/// A numeric option whose meaning, unit, default and accepted range are those of a scenario
/// key's spec (the key of `table` named `key`); `value` starts at the spec's default.
CLI::Option* add_param_option(CLI::App* cmd, const std::string& flag, const ParamSection& table,
                              const std::string& key, double& value);

}  // namespace fluidize::app
