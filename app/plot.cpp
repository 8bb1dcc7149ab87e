#include "app/plot.hpp"

#include <dlfcn.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>

#ifndef FLUIDIZE_SOURCE_DIR
#define FLUIDIZE_SOURCE_DIR ""
#endif

extern char** environ;

namespace fluidize::app {

namespace fs = std::filesystem;

fs::path find_plot_script(const std::string& name) {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  std::vector<fs::path> dirs;
  if (!ec) dirs.push_back(exe.parent_path() / ".." / "share" / "fluidize" / "tools" / "plot");
  // Loaded as the Python module (P/lib/python3/dist-packages/fluidize*.so): the process is python,
  // so look up from the shared object's own folder for P/share.
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&find_plot_script), &info) != 0 && info.dli_fname) {
    fs::path dir = fs::absolute(info.dli_fname, ec).parent_path();
    for (int up = 0; up < 4 && !dir.empty(); ++up, dir = dir.parent_path())
      dirs.push_back(dir / "share" / "fluidize" / "tools" / "plot");
  }
  if (*FLUIDIZE_SOURCE_DIR) dirs.push_back(fs::path(FLUIDIZE_SOURCE_DIR) / "tools" / "plot");
  for (const auto& d : dirs)
    if (fs::is_regular_file(d / name, ec)) return (d / name).lexically_normal();
  return {};
}

namespace {

/// The last `count` lines of `text`, indented, for a warning.
std::string tail(const std::string& text, std::size_t count) {
  std::vector<std::string> lines;
  std::size_t a = 0;
  while (a < text.size()) {
    const std::size_t b = std::min(text.find('\n', a), text.size());
    lines.push_back(text.substr(a, b - a));
    a = b + 1;
  }
  std::string out;
  for (std::size_t k = lines.size() > count ? lines.size() - count : 0; k < lines.size(); ++k)
    out += "  | " + lines[k] + "\n";
  return out;
}

}  // namespace

bool run_plot(const std::string& name, const std::vector<std::string>& args, bool quiet) {
  const fs::path script = find_plot_script(name);
  const char* py_env = std::getenv("FLUIDIZE_PYTHON");
  const std::string python = py_env && *py_env ? py_env : "/usr/bin/python3";
  if (script.empty()) {
    fmt::print(stderr, "fluidize: warning: tools/plot/{} not found (looked beside the executable and in {}), no figure\n",
               name, FLUIDIZE_SOURCE_DIR);
    return false;
  }
  std::vector<std::string> argv_s{python, script.string()};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);

  int err[2];
  if (pipe(err) != 0) {
    fmt::print(stderr, "fluidize: warning: {}: cannot make a pipe ({}), no figure\n", name, std::strerror(errno));
    return false;
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&fa, err[1], STDERR_FILENO);
  posix_spawn_file_actions_addclose(&fa, err[0]);
  posix_spawn_file_actions_addclose(&fa, err[1]);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, python.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  close(err[1]);
  if (rc != 0) {
    close(err[0]);
    fmt::print(stderr, "fluidize: warning: cannot run {} ({}; set FLUIDIZE_PYTHON), no figure from {}\n", python,
               std::strerror(rc), name);
    return false;
  }
  std::string text;
  char buf[4096];
  for (;;) {  // read until the script closes its stderr, so that it never blocks on a full pipe
    const ssize_t n = read(err[0], buf, sizeof buf);
    if (n > 0) text.append(buf, static_cast<std::size_t>(n));
    else if (n == 0 || errno != EINTR) break;
  }
  close(err[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (ok) {
    if (!quiet && !text.empty()) fmt::print(stderr, "{}", text);
    return true;
  }
  const std::string how = WIFEXITED(status) ? fmt::format("exit status {}", WEXITSTATUS(status))
                                            : fmt::format("signal {}", WTERMSIG(status));
  fmt::print(stderr, "fluidize: warning: figure script {} failed ({}), no figure:\n{}", script.string(), how,
             text.empty() ? std::string("  | (nothing on stderr)\n") : tail(text, 12));
  return false;
}

}  // namespace fluidize::app
