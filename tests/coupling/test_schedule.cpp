#include <gtest/gtest.h>

#include <cmath>

#include "coupling/schedule.hpp"

using namespace fluidize::coupling;

TEST(Schedule, PaperRampUpAndDown) {
  const auto v = ramp_levels(2.3e-3, 5.7e-5, true);
  // floor(2.3e-3 / 5.7e-5) = 40 levels up, 39 back down and a final 0: 80 levels.
  ASSERT_EQ(v.size(), 80u) << "N = floor(max/step) up, N-1 down and 0";
  EXPECT_DOUBLE_EQ(v.front(), 5.7e-5);
  EXPECT_DOUBLE_EQ(v[39], 40 * 5.7e-5) << "top = N step";
  EXPECT_DOUBLE_EQ(v[40], 39 * 5.7e-5);
  EXPECT_EQ(v.back(), 0.0);
  for (std::size_t i = 1; i < 40; ++i) EXPECT_NEAR(v[i] - v[i - 1], 5.7e-5, 1e-18) << "step Dq*";
  EXPECT_EQ(ramp_levels(3.0, 1.0, false).size(), 3u) << "exact multiple included";
  EXPECT_THROW(ramp_levels(1.0, 2.0, true), std::invalid_argument);
}

TEST(Schedule, DurationModeEndsAtDuration) {
  HoldSpec h;
  h.mode = HoldSpec::Mode::Duration;
  h.duration = 0.1;
  h.window = 0.02;
  LevelClock c(h, 100.0);
  const double dt = 1e-3;
  int n = 0;
  while (!c.done()) c.add(++n * dt, 5.0);
  EXPECT_NEAR(c.time(), 0.1, dt) << "ends after the duration";
  EXPECT_TRUE(c.steady()) << "a constant signal is steady";
  EXPECT_NEAR(c.last_window().mean, 5.0, 1e-12);
  EXPECT_EQ(c.last_window().std, 0.0);
  EXPECT_EQ(c.last_window().count, 20u) << "window / dt samples";
}

TEST(Schedule, SteadyModeConstantEndsAtTwoWindowsOrMinDuration) {
  HoldSpec h;
  h.window = 0.05;
  h.min_duration = 0.02;
  h.max_duration = 1.0;
  h.tolerance = 1e-3;
  LevelClock c(h, 1000.0);
  const double dt = 1e-3;
  int n = 0;
  while (!c.done()) c.add(++n * dt, 42.0);
  EXPECT_NEAR(c.time(), 0.1 + 0.25 * 0.05, 1.5 * dt) << "steady a quarter window after two windows exist";
  EXPECT_TRUE(c.steady());
}

TEST(Schedule, SteadyModeRelaxationEndsWhenWindowMeansAgree) {
  // p(t) = P (1 - exp(-t / tau)); mean over [t-W, t] minus mean over [t-2W, t-W] is
  // P tau / W e^{-t/tau} (e^{W/tau} - 1)^2 for a continuous signal: steady when that <= tol.
  const double P = 1000.0, tau = 0.02, W = 0.02, tol = 0.001, scale = 1000.0;
  HoldSpec h;
  h.window = W;
  h.min_duration = 0.0;
  h.max_duration = 2.0;
  h.tolerance = tol;
  LevelClock c(h, scale);
  const double dt = 1e-5;
  int n = 0;
  while (!c.done()) {
    const double t = ++n * dt;
    c.add(t, P * (1 - std::exp(-t / tau)));
  }
  const double e = std::exp(W / tau) - 1.0;
  const double t_expected = tau * std::log(P * tau / W * e * e / (tol * scale)) + 0.25 * W;
  EXPECT_NEAR(c.time(), t_expected, 2e-3 * t_expected)
      << "t = tau ln(P tau (e^{W/tau}-1)^2 / (W tol sigma0)) + W/4 (persistence)";
  EXPECT_TRUE(c.steady());
  EXPECT_NEAR(c.last_window().mean, P, 0.01 * P);
}

TEST(Schedule, SteadyModeOscillationIsCapped) {
  HoldSpec h;
  h.window = 0.25;  // 2.5 periods: consecutive window means differ by 4A cos(wt)/(wW)
  h.min_duration = 0.0;
  h.max_duration = 1.0;
  h.tolerance = 1e-4;
  LevelClock c(h, 100.0);
  const double dt = 1e-4;
  int n = 0;
  while (!c.done()) {
    const double t = ++n * dt;
    c.add(t, 50.0 + 20.0 * std::sin(2 * 3.14159265358979 * t / 0.1));
  }
  EXPECT_NEAR(c.time(), 1.0, dt) << "capped at max_duration";
  EXPECT_FALSE(c.steady()) << "capped level flagged not steady";
  EXPECT_NEAR(c.last_window().std, 20.0 / std::sqrt(2.0), 1.5)
      << "std over 2.5 periods ~ amplitude / sqrt 2";
}

TEST(Schedule, InconsistentHoldRejected) {
  HoldSpec h;
  h.window = 0.6;
  h.max_duration = 1.0;
  EXPECT_THROW(LevelClock(h, 1.0), std::invalid_argument) << "max_duration < 2 windows";
}

// --- oscillating levels: batch means over whole periods (schedule.sem_bound) ----------------------

namespace {
/// Deterministic noise in [-1, 1] (a fixed LCG, so the test is exact run to run).
struct Lcg {
  unsigned long long s = 12345;
  double next() {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(s >> 11) / 9007199254740992.0 * 2.0 - 1.0;
  }
};
}  // namespace

TEST(Schedule, BatchStatsFindsThePeriodAndTheMean) {
  // p = 1 + 0.1 sin(2 pi t / T) + small noise, T = 0.5 s, sampled every 1 ms over 3 s
  const double T = 0.5;
  Lcg r;
  std::vector<std::pair<double, double>> s;
  for (int k = 0; k <= 3000; ++k) {
    const double t = k * 1e-3;
    s.emplace_back(t, 1.0 + 0.1 * std::sin(2 * M_PI * t / T) + 0.005 * r.next());
  }
  const WindowStats w = batch_stats(s, 0.0, 0.05);
  EXPECT_NEAR(w.period, T, 0.02 * T) << "period from the hysteresis crossings of the mean";
  EXPECT_EQ(w.batches, 6) << "3 s in batches of one period";
  EXPECT_NEAR(w.mean, 1.0, 1e-3) << "mean over whole periods of 1 + 0.1 sin";
  // whole periods of a sine have the same mean: the standard error is that of the noise only
  EXPECT_LT(w.sem, 2e-3) << "batch-means standard error over whole periods";
  EXPECT_NEAR(w.std, 0.1 / std::sqrt(2.0), 5e-3) << "population std of A sin: A / sqrt(2)";
}

TEST(Schedule, BatchStatsOfNoiseMatchesTheStandardError) {
  // uniform white noise of half-width 1: std 1/sqrt(3); the mean of N samples has sem std/sqrt(N)
  Lcg r;
  std::vector<std::pair<double, double>> s;
  for (int k = 1; k <= 40000; ++k) s.emplace_back(k * 1e-4, r.next());
  const WindowStats w = batch_stats(s, 0.0, 0.2);  // 20 batches of 2000 samples
  EXPECT_EQ(w.period, 0.0) << "white noise crosses its mean every few samples: no oscillation";
  const double expect = 1.0 / std::sqrt(3.0) / std::sqrt(40000.0);
  EXPECT_NEAR(w.sem, expect, 0.5 * expect) << "batch-means sem of white noise ~ sigma / sqrt(N)";
  EXPECT_NEAR(w.std, 1.0 / std::sqrt(3.0), 0.01) << "std of U(-1, 1)";
}

TEST(Schedule, OscillatingLevelIsHeldInWholePeriodsUntilItsMeanIsKnown) {
  HoldSpec h;
  h.window = 0.04;
  h.tolerance = 0.005;
  h.min_duration = 0.08;
  h.max_duration = 0.3;
  h.sem_bound = 0.01;
  h.sem_max_duration = 5.0;
  h.sem_min_batches = 4;
  const double sigma0 = 100.0, T = 0.5, dt = 1e-3;
  Lcg r;
  LevelClock c(h, sigma0);
  int n = 0;
  while (!c.done()) {
    const double t = ++n * dt;
    c.add(t, sigma0 * (1.0 + 0.2 * std::sin(2 * M_PI * t / T) + 0.02 * r.next()));
  }
  const WindowStats w = c.level_stats();
  EXPECT_TRUE(w.extended) << "unsteady at the 0.3 s cap: held on";
  EXPECT_FALSE(c.steady()) << "an oscillating level is not flagged steady";
  EXPECT_GE(w.batches, 4) << "at least sem_min_batches whole periods";
  EXPECT_NEAR(w.period, T, 0.05 * T) << "the bubbling period";
  EXPECT_LE(w.sem, h.sem_bound * sigma0) << "held until sem <= sem_bound sigma'0";
  EXPECT_NEAR(c.time(), h.min_duration + 4 * T, 0.1) << "ends once 4 periods after min_duration are in";
  EXPECT_NEAR(w.mean / sigma0, 1.0, 3 * h.sem_bound) << "mean over whole periods, not a window sample";
  // without the bound the same signal ends at the cap with a window's mean
  h.sem_bound = 0.0;
  LevelClock d(h, sigma0);
  n = 0;
  while (!d.done()) {
    const double t = ++n * dt;
    d.add(t, sigma0 * (1.0 + 0.2 * std::sin(2 * M_PI * t / T)));
  }
  EXPECT_NEAR(d.time(), 0.3, dt) << "capped at max_duration when sem_bound = 0";
  EXPECT_FALSE(d.level_stats().extended);
}

TEST(Schedule, ShortestBatchGuardsAgainstASlowOscillationNotSeenYet) {
  // a noisy 1 s oscillation: over its first 0.5 s no period shows; 0.04 s batches would declare
  // the mean known at once, batches of sem_batch = 1 s wait for whole periods
  HoldSpec h;
  h.window = 0.04;
  h.min_duration = 0.08;
  h.max_duration = 0.3;
  h.sem_bound = 0.02;
  h.sem_max_duration = 10.0;
  h.sem_min_batches = 3;
  h.sem_batch = 1.0;
  Lcg r;
  LevelClock c(h, 1.0);
  int n = 0;
  while (!c.done()) {
    const double t = ++n * 1e-3;
    c.add(t, 1.0 + 0.2 * std::sin(2 * M_PI * t / 1.0) + 0.1 * r.next());
  }
  EXPECT_GE(c.time(), h.min_duration + 3 * 1.0 - 1e-3) << "three batches of sem_batch at least";
  EXPECT_NEAR(c.level_stats().mean, 1.0, 0.02) << "mean over whole periods";
  h.sem_batch = 0.0;
  LevelClock d(h, 1.0);
  Lcg r2;
  n = 0;
  while (!d.done()) {
    const double t = ++n * 1e-3;
    d.add(t, 1.0 + 0.2 * std::sin(2 * M_PI * t / 1.0) + 0.1 * r2.next());
  }
  EXPECT_LT(d.time(), 1.0) << "without sem_batch the short batches end it before one period";
}

TEST(Schedule, ExtendedLevelStopsAtItsOwnCap) {
  HoldSpec h;
  h.window = 0.04;
  h.min_duration = 0.08;
  h.max_duration = 0.3;
  h.sem_bound = 1e-9;  // unreachable
  h.sem_max_duration = 1.2;
  LevelClock c(h, 1.0);
  int n = 0;
  while (!c.done()) {
    const double t = ++n * 1e-3;
    c.add(t, std::sin(2 * M_PI * t / 0.25) + 0.3 * std::sin(2 * M_PI * t / 0.37));
  }
  EXPECT_NEAR(c.time(), 1.2, 2e-3) << "sem_max_duration caps the extension";
  EXPECT_TRUE(c.level_stats().extended);
  EXPECT_TRUE(std::isfinite(c.level_stats().mean));
}

TEST(Schedule, SettledLevelIsNotHeldForItsStandardError) {
  HoldSpec h;
  h.window = 0.04;
  h.min_duration = 0.08;
  h.max_duration = 0.3;
  h.sem_bound = 1e-6;  // would hold any level it applied to
  h.oscillation_std = 0.02;
  Lcg r;
  LevelClock c(h, 100.0);
  int n = 0;
  while (!c.done()) c.add(++n * 1e-3, 100.0 * (0.5 + 0.002 * r.next()));  // spread 0.0012 sigma'0
  EXPECT_TRUE(c.steady()) << "a settled level ends on the steady criterion";
  EXPECT_FALSE(c.level_stats().extended) << "spread below oscillation_std: not oscillating";
  EXPECT_LT(c.time(), 0.3) << "ended before the cap";
}
