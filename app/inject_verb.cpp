// `fluidize inject SCENARIO.toml --out DIR [--set section.key=value]... [--quiet] [--json]`: the
// coupled DEM-PFV localized injection run (the paper's figures 12, 13, 16, 17). The scenario keys
// are in `fluidize inject --help-scenario` and docs/scenario.md; the outputs in docs/coupling.md.
#include <fmt/format.h>
#include <pthread.h>

#include <csignal>
#include <cstring>
#include <ctime>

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

namespace {
/// The signal a thread outside the blocked mask received (the one global of the program: a signal
/// handler can only reach static storage).
volatile std::sig_atomic_t g_signal = 0;
}  // namespace

void register_inject(CLI::App& parent, Action& action) {
  auto o = std::make_shared<ScenarioOptions>();
  auto* cmd = parent.add_subcommand(
      "inject",
      "Coupled DEM-PFV run: a deposited layer fed through a bottom aperture at stepwise imposed "
      "fluxes; writes levels.csv (p*, q*, q*_k per level), series.csv, VTK series and figures");
  add_scenario_options(cmd, *o);
  auto force = std::make_shared<bool>(false);
  cmd->add_flag("--force", *force, "replace the run in a non-empty --out folder (its run files are removed first)");
  cmd->callback([o, force, &action] {
    action = [o, force] {
      if (print_help_or_check(*o, coupling::inject_schema())) return 0;
      const io::Scenario sc(o->file, coupling::inject_schema(), o->overrides());
      const auto config = coupling::read_inject_config(sc);
      coupling::InjectOptions opt;
      opt.out = o->out;
      opt.quiet = o->quiet;
      opt.scenario = sc.record();
      opt.source = &sc;
      opt.force = *force;
      // SIGINT and SIGTERM are blocked in every thread (the OpenMP threads, created later,
      // inherit the mask) and polled between steps: the run ends after its current step with its
      // files and summary.json ("complete": false), and no handler can run inside a library call
      // (GKlib's, installed by METIS, jumped out of malloc and deadlocked).
      // A thread started before (none is expected: main sets OPENBLAS_NUM_THREADS=1) may still
      // take the signal: its handler only records it.
      sigset_t stop;
      sigemptyset(&stop);
      sigaddset(&stop, SIGINT);
      sigaddset(&stop, SIGTERM);
      struct sigaction record {};
      record.sa_handler = [](int sig) { g_signal = sig; };
      sigemptyset(&record.sa_mask);
      sigaction(SIGINT, &record, nullptr);
      sigaction(SIGTERM, &record, nullptr);
      pthread_sigmask(SIG_BLOCK, &stop, nullptr);
      opt.poll_signal = [stop] {
        const timespec zero{0, 0};
        const int sig = sigtimedwait(&stop, nullptr, &zero);
        return sig > 0 ? sig : static_cast<int>(g_signal);
      };
      coupling::InjectResult res;
      try {
        res = coupling::run_inject(config, opt);
      } catch (const coupling::InjectInterrupted& e) {
        if (e.startup)
          fmt::print(stderr, "fluidize inject: interrupted by signal {} ({}) during the start-up, before the first "
                             "step: nothing was run, no run file written in {}\n", e.signal, strsignal(e.signal),
                     opt.out.string());
        else
          fmt::print(stderr, "fluidize inject: interrupted by signal {} ({}): the levels done so far are in {}, "
                             "summary.json has complete = false\n", e.signal, strsignal(e.signal), opt.out.string());
        return 128 + e.signal;
      }
      if (config.output.plots) (void)run_plot("inject_levels.py", {opt.out.string()}, o->quiet);
      if (o->json) fmt::print("{}\n", res.json.dump(2));
      return 0;
    };
  });
}

}  // namespace fluidize::app
