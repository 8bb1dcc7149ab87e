#include "coupling/schedule.hpp"

#include "core/binary.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace fluidize::coupling {

std::vector<double> ramp_levels(double max, double step, bool down) {
  if (!(step > 0.0) || !(max >= step) || !std::isfinite(max))
    throw std::invalid_argument("ramp_levels: need max >= step > 0");
  const double count = std::floor(max / step * (1.0 + 1e-12));
  if (!(count <= kMaxLevels))
    throw std::invalid_argument("ramp_levels: more than 100000 levels (max / step too large)");
  const auto n = static_cast<long>(count);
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
    if (!(sem_bound >= 0.0)) throw std::invalid_argument("hold: sem_bound must be >= 0");
    if (sem_bound > 0.0 && !(sem_max_duration >= max_duration))
      throw std::invalid_argument("hold: sem_max_duration must be >= max_duration");
    if (sem_min_batches < 2) throw std::invalid_argument("hold: sem_min_batches must be >= 2");
    if (!(oscillation_std >= 0.0)) throw std::invalid_argument("hold: oscillation_std must be >= 0");
    if (!(sem_batch >= 0.0)) throw std::invalid_argument("hold: sem_batch must be >= 0");
  }
}

WindowStats batch_stats(const std::vector<std::pair<double, double>>& samples, double t0, double min_batch) {
  WindowStats w;
  w.sem = std::numeric_limits<double>::infinity();
  auto first = std::lower_bound(samples.begin(), samples.end(), t0,
                                [](const std::pair<double, double>& a, double t) { return a.first < t; });
  const std::size_t n = static_cast<std::size_t>(samples.end() - first);
  if (n < 2) return w;
  const double t_end = samples.back().first;
  // mean and spread of the stationary part, then the period from hysteresis crossings
  double s = 0.0;
  for (auto it = first; it != samples.end(); ++it) s += it->second;
  const double m = s / static_cast<double>(n);
  double v = 0.0;
  for (auto it = first; it != samples.end(); ++it) v += (it->second - m) * (it->second - m);
  const double sd = std::sqrt(v / static_cast<double>(n));
  int side = 0, crossings = 0;
  double t_first = 0.0, t_last = 0.0;
  for (auto it = first; it != samples.end(); ++it) {
    const int now = it->second > m + 0.5 * sd ? 1 : (it->second < m - 0.5 * sd ? -1 : 0);
    if (now == 0 || now == side) continue;
    if (side != 0) {
      if (crossings == 0) t_first = it->first;
      t_last = it->first;
      ++crossings;
    }
    side = now;
  }
  // between the first and the last of k crossings lie (k - 1) half periods; a half period of
  // fewer than ten samples is noise, not an oscillation
  if (crossings >= 3 && n >= 10 * static_cast<std::size_t>(crossings)) w.period = 2.0 * (t_last - t_first) / static_cast<double>(crossings - 1);
  const double b = std::max(min_batch, w.period);
  const auto nb = static_cast<int>(std::floor((t_end - first->first) / b * (1.0 + 1e-9)));
  if (nb < 2) return w;
  const double start = t_end - nb * b;
  std::vector<double> sum(static_cast<std::size_t>(nb), 0.0);
  std::vector<std::size_t> cnt(static_cast<std::size_t>(nb), 0);
  double all = 0.0;
  std::size_t used = 0;
  for (auto it = first; it != samples.end(); ++it) {
    if (it->first <= start) continue;
    auto k = static_cast<int>(std::floor((it->first - start) / b));
    k = std::clamp(k, 0, nb - 1);
    sum[static_cast<std::size_t>(k)] += it->second;
    ++cnt[static_cast<std::size_t>(k)];
    all += it->second;
    ++used;
  }
  double bm = 0.0;
  int full = 0;
  std::vector<double> means;
  for (int k = 0; k < nb; ++k) {
    if (cnt[static_cast<std::size_t>(k)] == 0) continue;
    means.push_back(sum[static_cast<std::size_t>(k)] / static_cast<double>(cnt[static_cast<std::size_t>(k)]));
    bm += means.back();
    ++full;
  }
  if (full < 2) return w;
  bm /= full;
  double bv = 0.0;
  for (double x : means) bv += (x - bm) * (x - bm);
  w.batches = full;
  w.sem = std::sqrt(bv / static_cast<double>(full - 1) / static_cast<double>(full));
  w.mean = all / static_cast<double>(used);
  w.count = used;
  double vv = 0.0;
  for (auto it = first; it != samples.end(); ++it)
    if (it->first > start) vv += (it->second - w.mean) * (it->second - w.mean);
  w.std = std::sqrt(vv / static_cast<double>(used));
  return w;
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
  const bool extend = spec_.sem_bound > 0.0;
  if (extend && t >= spec_.min_duration) history_.emplace_back(t, p);
  if (!extending_) {
    bool end = false;
    if (t >= spec_.min_duration && ok_since_ >= 0.0 && t - ok_since_ >= 0.25 * spec_.window) {
      end = steady_ = true;
    } else if (t >= spec_.max_duration * (1.0 - 1e-12)) {
      end = true;
      steady_ = false;
    }
    if (!end) return;
    // Held on in whole batches: a level still unsteady at its cap, and a steady-looking one whose
    // samples over the last two windows spread by more than oscillation_std (window means of an
    // oscillation can agree by chance). Any other level ends here.
    if (!extend || (steady_ && window_std() <= spec_.oscillation_std * scale_)) {
      done_ = true;
      return;
    }
    extending_ = true;
    steady_ = false;
    next_check_ = t;
  }
  // Checked every quarter window: enough whole batches and a small enough standard error, or
  // sem_max_duration.
  if (t < next_check_ && t < spec_.sem_max_duration * (1.0 - 1e-12)) return;
  next_check_ = t + 0.25 * spec_.window;
  WindowStats w = batch_stats(history_, spec_.min_duration, std::max(spec_.window, spec_.sem_batch));
  w.extended = true;
  const bool known = w.batches >= spec_.sem_min_batches && w.sem <= spec_.sem_bound * scale_;
  if (known || t >= spec_.sem_max_duration * (1.0 - 1e-12)) {
    extended_ = w;
    done_ = true;
  }
}

double LevelClock::window_std() const {
  if (samples_.size() < 2) return 0.0;
  double s = 0.0;
  for (const auto& [t, p] : samples_) s += p;
  const double m = s / static_cast<double>(samples_.size());
  double v = 0.0;
  for (const auto& [t, p] : samples_) v += (p - m) * (p - m);
  return std::sqrt(v / static_cast<double>(samples_.size()));
}

WindowStats LevelClock::level_stats() const {
  if (extended_.extended && extended_.batches >= 2) return extended_;
  WindowStats w = last_window();
  if (extended_.extended) {  // held to sem_max_duration without two whole batches: say so
    w.extended = true;
    w.period = extended_.period;
  }
  return w;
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
  // standard error of the window's mean from four equal batches of it
  double bs[4] = {0, 0, 0, 0};
  std::size_t bc[4] = {0, 0, 0, 0};
  for (const auto& [t, p] : samples_)
    if (t > split || samples_.size() == 1) {
      const int k = std::clamp(static_cast<int>(std::floor((t - split) / spec_.window * 4.0)), 0, 3);
      bs[k] += p;
      ++bc[k];
    }
  double bm = 0.0, bv = 0.0;
  int nb = 0;
  for (int k = 0; k < 4; ++k)
    if (bc[k]) {
      bs[k] /= static_cast<double>(bc[k]);
      bm += bs[k];
      ++nb;
    }
  if (nb >= 2) {
    bm /= nb;
    for (int k = 0; k < 4; ++k)
      if (bc[k]) bv += (bs[k] - bm) * (bs[k] - bm);
    w.sem = std::sqrt(bv / (nb - 1) / nb);
    w.batches = nb;
  }
  return w;
}

double LevelClock::remaining_max() const {
  const double end = spec_.mode == HoldSpec::Mode::Duration
                         ? spec_.duration
                         : (spec_.sem_bound > 0.0 ? spec_.sem_max_duration : spec_.max_duration);
  return done_ ? 0.0 : std::max(0.0, end - t_last_);
}

void LevelClock::save(ByteWriter& w) const {
  w.put_pairs(samples_);
  w.put<std::uint64_t>(history_.size());
  for (const auto& [t, p] : history_) {
    w.put(t);
    w.put(p);
  }
  w.put(next_check_);
  w.put(extended_);
  w.put<std::uint8_t>(extending_ ? 1 : 0);
  w.put(t_last_);
  w.put(ok_since_);
  w.put<std::uint8_t>(done_ ? 1 : 0);
  w.put<std::uint8_t>(steady_ ? 1 : 0);
}

void LevelClock::load(ByteReader& r) {
  r.get_pairs(samples_);
  const auto n = r.get<std::uint64_t>();
  if (n > r.left() / (2 * sizeof(double))) throw std::runtime_error("checkpoint: level history longer than the data left");
  history_.clear();
  history_.reserve(static_cast<std::size_t>(n));
  for (std::uint64_t k = 0; k < n; ++k) {
    const double t = r.get<double>();
    const double p = r.get<double>();
    history_.emplace_back(t, p);
  }
  r.get(next_check_);
  r.get(extended_);
  extending_ = r.get<std::uint8_t>() != 0;
  r.get(t_last_);
  r.get(ok_since_);
  done_ = r.get<std::uint8_t>() != 0;
  steady_ = r.get<std::uint8_t>() != 0;
}

}  // namespace fluidize::coupling
