#include "core/progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace fluidize {

namespace {
std::string format_duration(double s) {
  if (s < 0 || s != s) return "?";
  auto total = static_cast<long>(s + 0.5);
  if (total < 60) return fmt::format("{}s", total);
  if (total < 3600) return fmt::format("{}m{:02}s", total / 60, total % 60);
  return fmt::format("{}h{:02}m", total / 3600, (total % 3600) / 60);
}
}  // namespace

std::string progress_text(const std::string& label, const std::string& unit, double done, double total,
                          double elapsed_s) {
  const double rate = elapsed_s > 0 ? done / elapsed_s : 0.0;
  std::string eta = "?";
  if (total > 0 && rate > 0) eta = format_duration((total - done) / rate);
  // whole units finished only: 2.6 levels done is "2/24 levels" while the third runs
  const double whole = std::floor(std::max(0.0, done));
  std::string line = total > 0 ? fmt::format("{}: {:.0f}/{:.0f} {} ({:.1f}%)", label, whole, total, unit,
                                             100.0 * done / total)
                               : fmt::format("{}: {:.0f} {}", label, whole, unit);
  line += fmt::format("  {:.3g} {}/s  ETA {}", rate, unit, eta);
  return line;
}

Progress::Progress(std::string label, std::string unit, bool quiet, double interval_s)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      quiet_(quiet),
      tty_(isatty(fileno(stderr)) != 0),
      interval_s_(interval_s),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

Progress::~Progress() {
  if (printed_ && !finished_ && tty_) std::fputc('\n', stderr);
}

void Progress::update(double done, double total, const std::string& text) {
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  const double since_last = std::chrono::duration<double>(now - last_).count();
  const double min_gap = tty_ ? 0.2 : interval_s_;
  if (printed_ && since_last < min_gap) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  std::string line = progress_text(label_, unit_, done, total, elapsed);
  if (!text.empty()) line += "  " + text;
  if (tty_) {
    fmt::print(stderr, "\r\033[K{}", line);
  } else {
    fmt::print(stderr, "{}\n", line);
  }
  std::fflush(stderr);
  printed_ = true;
}

void Progress::finish(const std::string& text) {
  if (quiet_ || finished_) return;
  finished_ = true;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::string line = fmt::format("{}: done in {}", label_, format_duration(elapsed));
  if (!text.empty()) line += "  " + text;
  if (tty_ && printed_) {
    fmt::print(stderr, "\r\033[K{}\n", line);
  } else {
    fmt::print(stderr, "{}\n", line);
  }
}

}  // namespace fluidize
