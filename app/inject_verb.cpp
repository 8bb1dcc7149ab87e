// `fluidize inject SCENARIO.toml --out DIR [--quiet] [--json]`: the coupled DEM-PFV localized
// injection run (the paper's figures 12, 13, 16, 17). The scenario keys are in
// `fluidize inject --help-scenario` and docs/scenario.md; the outputs in docs/coupling.md.
#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "app/cli.hpp"
#include "core/error.hpp"
#include "coupling/config.hpp"
#include "coupling/inject_run.hpp"

#ifndef FLUIDIZE_SOURCE_DIR
#define FLUIDIZE_SOURCE_DIR ""
#endif

namespace fluidize::app {
namespace {

/// PNG figures by tools/plot/inject_levels.py; a missing python or script is a warning only.
void make_plots(const std::filesystem::path& out, bool quiet) {
  const char* py_env = std::getenv("FLUIDIZE_PYTHON");
  const std::string py = py_env && *py_env ? py_env : "/usr/bin/python3";
  const std::filesystem::path script = std::filesystem::path(FLUIDIZE_SOURCE_DIR) / "tools/plot/inject_levels.py";
  if (!std::filesystem::exists(script) || !std::filesystem::exists(py)) {
    if (!quiet) fmt::print(stderr, "inject: no figures ({} or {} not found)\n", py, script.string());
    return;
  }
  const std::string cmd = fmt::format("'{}' '{}' '{}' > /dev/null 2>&1", py, script.string(), out.string());
  if (std::system(cmd.c_str()) != 0 && !quiet)
    fmt::print(stderr, "inject: figure script failed: {}\n", cmd);
}

}  // namespace

void register_inject(CLI::App& parent, Action& action) {
  struct Opts {
    std::string scenario, out;
    bool quiet = false, json = false, help_scenario = false;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = parent.add_subcommand(
      "inject",
      "Coupled DEM-PFV run: a deposited layer fed through a bottom aperture at stepwise imposed "
      "fluxes; writes levels.csv (p*, q*, q*_k per level), series.csv, VTK series and figures");
  cmd->add_option("scenario", o->scenario, "scenario TOML (keys: --help-scenario)");
  cmd->add_option("--out", o->out, "output folder (created)");
  cmd->add_flag("--quiet", o->quiet, "no progress line on stderr");
  cmd->add_flag("--json", o->json, "print a JSON summary on stdout");
  cmd->add_flag("--help-scenario", o->help_scenario, "print the scenario keys (unit, default, range) and exit");
  cmd->callback([o, &action] {
    action = [o] {
      if (o->help_scenario) {
        fmt::print("{}", schema_markdown(coupling::inject_schema()));
        return 0;
      }
      if (o->scenario.empty()) throw bad_input("option", "scenario", "(missing)", "a scenario TOML file is required");
      if (o->out.empty()) throw bad_input("option", "--out", "(missing)", "an output folder is required");
      const auto config = coupling::load_inject_config(o->scenario);
      coupling::InjectOptions opt;
      opt.out = o->out;
      opt.quiet = o->quiet;
      const auto res = coupling::run_inject(config, opt);
      if (config.plots) make_plots(opt.out, o->quiet);
      if (o->json) fmt::print("{}\n", res.json.dump(2));
      return 0;
    };
  });
}

}  // namespace fluidize::app
