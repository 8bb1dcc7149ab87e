// fluidize: command-line front end. Each verb is a short function over the library (see the
// *_verb(s).cpp files beside this one). Exit status: 0 success, 2 bad input (before any work),
// 1 failure during the run.
#include <fmt/format.h>
#include <pthread.h>
#include <unistd.h>

#include <csignal>

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <exception>
#include <string>

#include "app/cli.hpp"
#include "core/error.hpp"
#include "core/version.hpp"

namespace {

/// OpenMP threads that wait at a barrier spin on their core by default (libgomp: some 300 000
/// iterations before sleeping). With the DEM's thousands of barriers per second, one other busy
/// process on the node made two threads 25-60 times slower than one (issue 16). libgomp reads its
/// wait policy from the environment when it is loaded, before main: so, unless the user chose one
/// (OMP_WAIT_POLICY or GOMP_SPINCOUNT), the program starts itself again once with
/// OMP_WAIT_POLICY=passive (threads sleep at once). Cost and effect: docs/benchmarks.md.
/// OpenBLAS (under CHOLMOD) likewise starts its worker threads when loaded; fluidize uses it on one
/// thread, and threads started before main do not inherit the signal mask of the inject verb, so
/// OPENBLAS_NUM_THREADS=1 is set the same way.
void ensure_wait_policy(char** argv) {
  bool again = false;
  if (std::getenv("OMP_WAIT_POLICY") == nullptr && std::getenv("GOMP_SPINCOUNT") == nullptr)
    again = setenv("OMP_WAIT_POLICY", "passive", 1) == 0 || again;
  if (std::getenv("OPENBLAS_NUM_THREADS") == nullptr) again = setenv("OPENBLAS_NUM_THREADS", "1", 1) == 0 || again;
  if (again) execv("/proc/self/exe", argv);  // returns only on failure: then run on as started
}

/// SIGINT and SIGTERM during the start-up: blocked from the first line of main, across the re-exec
/// above (a signal mask survives execv) and the parsing, so that a signal there is not lost and
/// kills nothing half-done. inject keeps them blocked and polls them (a signal before its first
/// step ends it with status 128 + signal and no run file); the other verbs take them back now, so
/// a pending one ends them at once, as before.
/// The threads a library started on loading (OpenBLAS, before OPENBLAS_NUM_THREADS=1 takes effect
/// in the re-executed program) do not block the two signals, and a signal sent to the process may
/// be delivered to one of them: until the re-exec this handler ends the program at once (nothing
/// has been done yet). execv resets it to the default, with the mask kept.
void exit_at_startup(int sig) { _exit(128 + sig); }
void set_startup_handler(void (*handler)(int)) {
  struct sigaction a {};
  a.sa_handler = handler;
  sigemptyset(&a.sa_mask);
  sigaction(SIGINT, &a, nullptr);
  sigaction(SIGTERM, &a, nullptr);
}
void set_startup_signals(int how) {
  sigset_t both;
  sigemptyset(&both);
  sigaddset(&both, SIGINT);
  sigaddset(&both, SIGTERM);
  pthread_sigmask(how, &both, nullptr);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace fluidize;
  set_startup_signals(SIG_BLOCK);
  set_startup_handler(exit_at_startup);
  ensure_wait_policy(argv);
  CLI::App app{
      "fluidize: localized fluidization of granular layers (closed-form Darcy model, coupled "
      "DEM-PFV particle model, measurements).\nUnits are SI throughout."};
  app.require_subcommand(0, 1);
  app.set_version_flag("--version", std::string("fluidize ") + kVersion);

  app::Action action;
  app::register_verbs(app, action);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    fmt::print(stderr, "fluidize: {}\nRun with --help for the accepted options and ranges.\n", e.what());
    return kExitBadInput;
  } catch (const InputError& e) {
    fmt::print(stderr, "fluidize: {}\n", e.what());
    return kExitBadInput;
  }
  if (!app.got_subcommand("inject")) {
    set_startup_handler(SIG_DFL);
    set_startup_signals(SIG_UNBLOCK);
  }
  if (!action) {
    fmt::print(stderr, "fluidize: a verb is required\n{}", app.help());
    return kExitBadInput;
  }
  try {
    return action();
  } catch (const InputError& e) {
    fmt::print(stderr, "fluidize: {}\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    fmt::print(stderr, "fluidize: error: {}\n", e.what());
    return 1;
  }
}
