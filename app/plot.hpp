// The figures of the verbs: one helper that finds a tools/plot script and runs it with python,
// without a shell (fork/exec with an argument vector: a folder name is never parsed as a command).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace fluidize::app {

/// tools/plot/<name>: first <executable's folder>/../share/fluidize/tools/plot (an installed
/// fluidize), then share/fluidize/tools/plot in the folders above the shared object that holds
/// this code (the installed Python module), then the source tree this binary was built from.
/// Empty when none has it.
std::filesystem::path find_plot_script(const std::string& name);

/// Runs `python script args...` (python: $FLUIDIZE_PYTHON, else /usr/bin/python3). Its standard
/// output is discarded; its standard error is kept and shown when `quiet` is false. On failure
/// (script or python missing, non-zero exit status, signal) prints one warning on stderr, even
/// when quiet, with the exit status and the script's last stderr lines, and returns false.
bool run_plot(const std::string& name, const std::vector<std::string>& args, bool quiet);

}  // namespace fluidize::app
