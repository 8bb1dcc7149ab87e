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
#include "app/verbs.hpp"
#include "core/error.hpp"
#include "coupling/config.hpp"
#include "coupling/inject_run.hpp"
#include "io/scenario.hpp"

namespace fluidize::app {

nlohmann::json inject_run(const io::Scenario& sc, const std::filesystem::path& out, bool quiet, const Poll& poll) {
  const auto config = coupling::read_inject_config(sc);
  coupling::InjectOptions opt;
  opt.out = out;
  opt.quiet = quiet;
  opt.scenario = sc.record();
  opt.poll = poll;
  opt.source = &sc;  // the run's size is checked against the packing before any work
  auto res = coupling::run_inject(config, opt);
  if (config.output.plots) (void)run_plot("inject_levels.py", {opt.out.string()}, quiet);
  return std::move(res.json);
}

void register_inject(CLI::App& parent, Action& action) {
  auto o = std::make_shared<ScenarioOptions>();
  auto* cmd = parent.add_subcommand(
      "inject",
      "Coupled DEM-PFV run: a deposited layer fed through a bottom aperture at stepwise imposed "
      "fluxes; writes levels.csv (p*, q*, q*_k per level), series.csv, VTK series and figures");
  add_scenario_options(cmd, *o);
  cmd->callback([o, &action] {
    action = [o] {
      if (print_help_or_check(*o, coupling::inject_schema())) return 0;
      const io::Scenario sc(o->file, coupling::inject_schema(), o->overrides());
      const nlohmann::json j = inject_run(sc, o->out, o->quiet);
      if (o->json) fmt::print("{}\n", j.dump(2));
      return 0;
    };
  });
}

}  // namespace fluidize::app
