#include "core/error.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

namespace fluidize {

std::string cut_text(const std::string& text, std::size_t max_chars) {
  if (text.size() <= max_chars) return text;
  return fmt::format("{}... ({} characters)", text.substr(0, max_chars), text.size());
}

// A value (a line of a file, a --set text) is quoted at most 120 characters long in the message:
// a 200 MB line must not be echoed whole on stderr. The parts keep the full texts.
InputError::InputError(const std::string& where, const std::string& key, const std::string& value,
                       const std::string& rule)
    : std::runtime_error(fmt::format("{}: {} = {}: {}", where, cut_text(key, 120), cut_text(value, 120), rule)),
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
