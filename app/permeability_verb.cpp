// Placeholder until the verb lands; its owner replaces this file.
#include "app/cli.hpp"

namespace fluidize::app {
void register_permeability(CLI::App& /*parent*/, Action& /*action*/) {}
}  // namespace fluidize::app
