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
