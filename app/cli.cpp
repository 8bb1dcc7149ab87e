#include "app/cli.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

namespace fluidize::app {

CLI::Validator in_range(double lo, double hi, bool open_lo, bool open_hi, const std::string& unit) {
  auto fmtnum = [](double v) {
    return std::isinf(v) ? std::string(v > 0 ? "inf" : "-inf") : fmt::format("{:g}", v);
  };
  const std::string range = fmt::format("{}{}, {}{}{}", open_lo ? "(" : "[", fmtnum(lo), fmtnum(hi),
                                        open_hi ? ")" : "]", unit.empty() ? "" : " " + unit);
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        double v = 0.0;
        std::size_t used = 0;
        try {
          v = std::stod(s, &used);
        } catch (...) {
          used = 0;
        }
        if (used != s.size() || !std::isfinite(v) || (open_lo ? !(v > lo) : !(v >= lo)) ||
            (open_hi ? !(v < hi) : !(v <= hi)))
          return fmt::format("value {} must be a finite number in {}", s, range);
        return {};
      },
      range);
}

CLI::Validator positive(const std::string& unit) {
  return in_range(0.0, std::numeric_limits<double>::infinity(), true, true, unit);
}

CLI::Validator non_negative(const std::string& unit) {
  return in_range(0.0, std::numeric_limits<double>::infinity(), false, true, unit);
}

}  // namespace fluidize::app
