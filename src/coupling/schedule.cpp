#include "coupling/schedule.hpp"

#include <cmath>
#include <stdexcept>

namespace fluidize::coupling {

std::vector<double> ramp_levels(double max, double step, bool down) {
  if (!(step > 0.0) || !(max >= step) || !std::isfinite(max))
    throw std::invalid_argument("ramp_levels: need max >= step > 0");
  const auto n = static_cast<long>(std::floor(max / step * (1.0 + 1e-12)));
  std::vector<double> v;
  for (long k = 1; k <= n; ++k) v.push_back(static_cast<double>(k) * step);
  if (down)
    for (long k = n - 1; k >= 0; --k) v.push_back(static_cast<double>(k) * step);
  return v;
}

void HoldSpec::check() const {
  if (!(window > 0.0)) throw std::invalid_argument("hold: window must be > 0");
  if (mode == Mode::Duration && !(duration >= window))
    throw std::invalid_argument("hold: duration must be >= window");
  if (mode == Mode::Steady) {
    if (!(tolerance > 0.0)) throw std::invalid_argument("hold: tolerance must be > 0");
    if (!(max_duration >= min_duration)) throw std::invalid_argument("hold: max_duration must be >= min_duration");
    if (!(max_duration >= 2.0 * window)) throw std::invalid_argument("hold: max_duration must be >= 2 windows");
  }
}

LevelClock::LevelClock(HoldSpec spec, double scale) : spec_(spec), scale_(scale) {
  spec_.check();
  if (!(scale > 0.0)) throw std::invalid_argument("LevelClock: scale must be > 0");
}

void LevelClock::add(double t, double p) {
  if (done_) return;
  t_last_ = t;
  samples_.emplace_back(t, p);
  while (!samples_.empty() && samples_.front().first < t - 2.0 * spec_.window) samples_.pop_front();
  if (spec_.mode == HoldSpec::Mode::Duration) {
    if (t >= spec_.duration * (1.0 - 1e-12)) {
      done_ = true;
      steady_ = criterion();
    }
    return;
  }
  if (criterion()) {
    if (ok_since_ < 0.0) ok_since_ = t;
  } else {
    ok_since_ = -1.0;
  }
  if (t >= spec_.min_duration && ok_since_ >= 0.0 && t - ok_since_ >= 0.25 * spec_.window) {
    done_ = steady_ = true;
  } else if (t >= spec_.max_duration * (1.0 - 1e-12)) {
    done_ = true;
    steady_ = false;
  }
}

bool LevelClock::criterion() const {
  if (t_last_ < 2.0 * spec_.window) return false;
  const double split = t_last_ - spec_.window;
  double s0 = 0.0, s1 = 0.0;
  std::size_t n0 = 0, n1 = 0;
  for (const auto& [t, p] : samples_) {
    if (t > split) {
      s1 += p;
      ++n1;
    } else {
      s0 += p;
      ++n0;
    }
  }
  if (n0 == 0 || n1 == 0) return false;
  return std::abs(s1 / static_cast<double>(n1) - s0 / static_cast<double>(n0)) <= spec_.tolerance * scale_;
}

WindowStats LevelClock::last_window() const {
  WindowStats w;
  const double split = t_last_ - spec_.window;
  double s = 0.0;
  for (const auto& [t, p] : samples_)
    if (t > split || samples_.size() == 1) {
      s += p;
      ++w.count;
    }
  if (w.count == 0) return w;
  w.mean = s / static_cast<double>(w.count);
  double v = 0.0;
  for (const auto& [t, p] : samples_)
    if (t > split || samples_.size() == 1) v += (p - w.mean) * (p - w.mean);
  w.std = std::sqrt(v / static_cast<double>(w.count));
  return w;
}

double LevelClock::remaining_max() const {
  const double end = spec_.mode == HoldSpec::Mode::Duration ? spec_.duration : spec_.max_duration;
  return done_ ? 0.0 : std::max(0.0, end - t_last_);
}

}  // namespace fluidize::coupling
