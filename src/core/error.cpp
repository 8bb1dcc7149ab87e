#include "core/error.hpp"

#include <fmt/format.h>

namespace fluidize {

InputError bad_input(const std::string& where, const std::string& key, const std::string& value,
                     const std::string& rule) {
  return InputError(fmt::format("{}: {} = {}: {}", where, key, value, rule));
}

}  // namespace fluidize
