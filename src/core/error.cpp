#include "core/error.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

namespace fluidize {

InputError::InputError(const std::string& where, const std::string& key, const std::string& value,
                       const std::string& rule)
    : std::runtime_error(fmt::format("{}: {} = {}: {}", where, key, value, rule)),
      where_(where),
      key_(key),
      value_(value),
      rule_(rule) {}

InputError bad_input(const std::string& where, const std::string& key, const std::string& value,
                     const std::string& rule) {
  return InputError(where, key, value, rule);
}

std::string format_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
  return std::string(buf, r.ptr);
}

}  // namespace fluidize
