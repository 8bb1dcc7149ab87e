// `fluidize inject SCENARIO.toml --out DIR [--set section.key=value]... [--quiet] [--json]`: the
// coupled DEM-PFV localized injection run (the paper's figures 12, 13, 16, 17). The scenario keys
// are in `fluidize inject --help-scenario` and docs/scenario.md; the outputs in docs/coupling.md.
#include <fmt/format.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "app/cli.hpp"
#include "app/plot.hpp"
#include "core/error.hpp"
#include "coupling/config.hpp"
#include "coupling/inject_run.hpp"
#include "io/scenario.hpp"

namespace fluidize::app {

void register_inject(CLI::App& parent, Action& action) {
  struct Opts {
    ScenarioOptions scenario;
    std::string out;
    bool quiet = false, json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = parent.add_subcommand(
      "inject",
      "Coupled DEM-PFV run: a deposited layer fed through a bottom aperture at stepwise imposed "
      "fluxes; writes levels.csv (p*, q*, q*_k per level), series.csv, VTK series and figures");
  add_scenario_options(cmd, o->scenario);
  cmd->add_option("--out", o->out, "output folder (created)");
  cmd->add_flag("--quiet", o->quiet, "no progress line on stderr");
  cmd->add_flag("--json", o->json, "print a JSON summary on stdout");
  cmd->callback([o, &action] {
    action = [o] {
      if (o->scenario.help) {
        fmt::print("{}", schema_markdown(coupling::inject_schema()));
        return 0;
      }
      if (o->scenario.file.empty()) throw bad_input("option", "scenario", "(missing)", "a scenario TOML file is required");
      if (o->out.empty()) throw bad_input("option", "--out", "(missing)", "an output folder is required");
      const io::Scenario sc(o->scenario.file, coupling::inject_schema(), o->scenario.sets);
      const auto config = coupling::read_inject_config(sc);
      coupling::InjectOptions opt;
      opt.out = o->out;
      opt.quiet = o->quiet;
      opt.scenario = sc.record();
      const auto res = coupling::run_inject(config, opt);
      if (config.output.plots) (void)run_plot("inject_levels.py", {opt.out.string()}, o->quiet);
      if (o->json) fmt::print("{}\n", res.json.dump(2));
      return 0;
    };
  });
}

}  // namespace fluidize::app
