// `fluidize inject SCENARIO.toml --out DIR [--set section.key=value]... [--quiet] [--json]`: the
// coupled DEM-PFV localized injection run (the paper's figures 12, 13, 16, 17). The scenario keys
// are in `fluidize inject --help-scenario` and docs/scenario.md; the outputs in docs/coupling.md.
#include <fmt/format.h>
#include <pthread.h>

#include <csignal>
#include <cstring>
#include <ctime>

#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "app/cli.hpp"
#include "app/plot.hpp"
#include "app/verbs.hpp"
#include "core/error.hpp"
#include "coupling/config.hpp"
#include "coupling/inject_run.hpp"
#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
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

/// What `--resume` does with the folder (docs/running.md, "Checkpoints and --resume").
enum class ResumeAction { fresh, restart, resume, complete };

/// Keys that may differ between the run and its resumption (they change no result: every result
/// is the same for any thread count, bit for bit).
const std::vector<std::string>& resume_ignored_keys() {
  static const std::vector<std::string> k = {"output.checkpoint_interval", "run.threads"};
  return k;
}

void refuse_other_scenario(const io::Scenario& sc, const nlohmann::json& recorded, const std::string& where) {
  if (const auto d = io::first_difference(recorded, sc.record(), resume_ignored_keys()))
    throw bad_input(sc.origin(d->key), d->key, d->given,
                    fmt::format("differs from the run in {} ({} = {} there): --resume continues that run with its "
                                "own scenario; give it, or start over with --force",
                                where, d->key, d->recorded));
}

/// Decides what `--resume` does with `dir`; for a resume, fills `state` from its checkpoint
/// (read and verified: checksum, versions, the same scenario). Refusals are InputErrors (exit 2).
ResumeAction plan_resume(const std::filesystem::path& dir, const io::Scenario& sc, std::string& state, bool quiet) {
  std::error_code ec;
  if (!std::filesystem::exists(dir, ec) || (std::filesystem::is_directory(dir, ec) && std::filesystem::is_empty(dir, ec)))
    return ResumeAction::fresh;
  if (!std::filesystem::is_directory(dir, ec))
    throw bad_input("option", "--out", dir.string(), "must be a folder (it names a file)");
  const auto ck = dir / io::kCheckpointName;
  if (std::filesystem::exists(ck, ec)) {
    io::Checkpoint c = io::read_checkpoint(ck);
    refuse_other_scenario(sc, c.scenario, ck.string());
    state = std::move(c.state);
    return ResumeAction::resume;
  }
  const auto summary = dir / "summary.json";
  if (std::filesystem::exists(summary, ec)) {
    nlohmann::json j;
    try {
      std::ifstream in(summary);
      j = nlohmann::json::parse(in);
    } catch (const std::exception&) {
      j = nullptr;
    }
    if (j.is_object() && j.value("complete", false)) {
      if (j.contains("scenario")) refuse_other_scenario(sc, j["scenario"], summary.string());
      return ResumeAction::complete;
    }
  }
  // no checkpoint: the run stopped before its first level ended (one is written at every level
  // end). Its files are then worth nothing and it starts over; a folder with other files is
  // not a run's and is left alone.
  std::vector<std::string> foreign;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (!io::is_run_output(e.path().filename().string())) foreign.push_back(e.path().filename().string());
  if (!foreign.empty()) {
    std::sort(foreign.begin(), foreign.end());
    std::string held;
    for (std::size_t k = 0; k < foreign.size() && k < 4; ++k) held += (k ? ", " : "") + foreign[k];
    throw bad_input("option", "--out", dir.string(),
                    fmt::format("holds no {} to resume from, and files no run writes ({}): give the folder of an "
                                "interrupted run, a new folder, or --force",
                                io::kCheckpointName, held));
  }
  if (!quiet)
    fmt::print(stderr, "inject: {} holds no {} (the run stopped before its first level ended): starting over\n",
               dir.string(), io::kCheckpointName);
  return ResumeAction::restart;
}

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
  auto resume = std::make_shared<bool>(false);
  cmd->add_flag("--force", *force, "replace the run in a non-empty --out folder (its run files are removed first)");
  cmd->add_flag("--resume", *resume,
                "continue the run in --out from its checkpoint.bin (same scenario, refused otherwise); an empty or "
                "absent folder starts a new run, a complete one is left as it is");
  cmd->callback([o, force, resume, &action] {
    action = [o, force, resume] {
      if (print_help_or_check(*o, coupling::inject_schema())) return 0;
      if (*force && *resume)
        throw bad_input("option", "--resume", "with --force",
                        "give one: --resume continues the run in --out, --force replaces it");
      const io::Scenario sc(o->file, coupling::inject_schema(), o->overrides());
      const auto config = coupling::read_inject_config(sc);
      coupling::InjectOptions opt;
      opt.out = o->out;
      opt.quiet = o->quiet;
      opt.scenario = sc.record();
      opt.source = &sc;
      opt.force = *force;
      if (*resume) {
        switch (plan_resume(opt.out, sc, opt.resume_state, o->quiet)) {
          case ResumeAction::fresh: break;
          case ResumeAction::restart: opt.force = true; break;
          case ResumeAction::resume: break;
          case ResumeAction::complete:
            if (!o->quiet)
              fmt::print(stderr, "inject: {} holds a complete run of this scenario (summary.json complete = true): "
                                 "nothing to resume\n", opt.out.string());
            return 0;
        }
      }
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
          fmt::print(stderr, "fluidize inject: interrupted by signal {} ({}) after {} levels: the levels done so far "
                             "are in {}, summary.json has complete = false; continue with: fluidize inject {} --out {} "
                             "--resume\n", e.signal, strsignal(e.signal), e.levels_done, opt.out.string(), o->file,
                     opt.out.string());
        return 128 + e.signal;
      }
      if (config.output.plots) (void)run_plot("inject_levels.py", {opt.out.string()}, o->quiet);
      if (o->json) fmt::print("{}\n", res.json.dump(2));
      return 0;
    };
  });
}

}  // namespace fluidize::app
