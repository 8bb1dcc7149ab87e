// Placeholder until the verb lands; its owner replaces this file.
#include "app/cli.hpp"

namespace fluidize::app {
void register_bench_dem(CLI::App& /*bench*/, Action& /*action*/) {}
}  // namespace fluidize::app
