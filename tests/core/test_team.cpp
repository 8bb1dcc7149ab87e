// The thread team of core/team.hpp: every thread runs each job once, a barrier holds every
// thread until all have reached it, jobs follow each other on the same helpers, and a nested run
// is refused with a message instead of a deadlock.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

#include "core/team.hpp"

using fluidize::ThreadTeam;

TEST(ThreadTeam, EveryThreadRunsEveryJobOnceAndTheBarrierHoldsThemAll) {
  for (const int T : {1, 2, 3}) {
    ThreadTeam team(T);
    team.allow_alone(false);  // every job on all threads, even if the machine is busy (ctest -j)
    ASSERT_EQ(team.size(), T);
    std::vector<int> ran(static_cast<std::size_t>(T), 0);
    std::vector<std::thread::id> ids(static_cast<std::size_t>(T));
    std::atomic<int> before{0};
    std::vector<int> seen_before(static_cast<std::size_t>(T), -1);
    constexpr int kJobs = 2000;
    for (int job = 0; job < kJobs; ++job) {
      before.store(0);
      team.run([&](int t) {
        ++ran[static_cast<std::size_t>(t)];
        ids[static_cast<std::size_t>(t)] = std::this_thread::get_id();
        before.fetch_add(1);
        team.barrier(t);
        // after the barrier every thread has counted itself
        seen_before[static_cast<std::size_t>(t)] = before.load();
        team.barrier(t);
      });
      for (int t = 0; t < T; ++t)
        ASSERT_EQ(seen_before[static_cast<std::size_t>(t)], T) << "barrier: all " << T << " threads arrived before any left, job " << job;
    }
    for (int t = 0; t < T; ++t) EXPECT_EQ(ran[static_cast<std::size_t>(t)], kJobs) << "thread " << t << " of " << T;
    EXPECT_EQ(ids[0], std::this_thread::get_id()) << "thread 0 is the caller of run()";
    for (int a = 0; a < T; ++a)
      for (int b = a + 1; b < T; ++b) EXPECT_NE(ids[static_cast<std::size_t>(a)], ids[static_cast<std::size_t>(b)]);
    EXPECT_EQ(team.jobs(), kJobs);
    if (T == 1) {
      EXPECT_EQ(team.helper_sleeps(), 0) << "no helpers";
    }
  }
}

TEST(ThreadTeam, ANestedRunIsRefusedAndTheTeamStaysUsable) {
  ThreadTeam team(2);
  team.allow_alone(false);
  bool refused = false;
  team.run([&](int t) {
    if (t != 0) return;
    try {
      team.run([](int) {});
    } catch (const std::logic_error&) {
      refused = true;
    }
  });
  EXPECT_TRUE(refused) << "run() inside a job throws std::logic_error (it would deadlock)";
  int sum = 0;
  std::atomic<int> s{0};
  team.run([&](int t) { s.fetch_add(t + 1); });
  sum = s.load();
  EXPECT_EQ(sum, 3) << "after the refused run, both threads run the next job";
  EXPECT_THROW(ThreadTeam{0}, std::invalid_argument) << "threads >= 1";
}

TEST(ThreadTeam, AHelperLeftIdleSleepsAndWakesForTheNextJob) {
  // a job that comes long after the last outlasts the helper's spin (at most kMaxSpinUs): the
  // helper sleeps on a futex and the next run() wakes it
  ThreadTeam team(2);
  team.allow_alone(false);
  std::atomic<int> ran{0};
  team.run([&](int) { ran.fetch_add(1); });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  team.run([&](int) { ran.fetch_add(1); });
  EXPECT_EQ(ran.load(), 4);
  EXPECT_GE(team.helper_sleeps(), 1) << "a 20 ms gap is longer than the " << ThreadTeam::kMaxSpinUs << " us spin";
}

TEST(ThreadTeam, LongWaitsInsideJobsMakeTheTeamRunAloneForAWhile) {
  // a partner that loses its core makes the others wait at the meetings: here the helper sleeps
  // 3 ms (> kLongWaitUs) before the barrier of each job. After kBusyJobs such jobs the team runs
  // its jobs on the caller alone, as job(kAlone), for kAloneJobs jobs.
  ThreadTeam team(2);
  int ran_alone = 0;
  int job = 0;
  for (; job < ThreadTeam::kBusyJobs && !team.alone(); ++job) {
    team.run([&](int t) {
      ASSERT_NE(t, ThreadTeam::kAlone) << "job " << job << " is still run by the team";
      if (t == 1) std::this_thread::sleep_for(std::chrono::milliseconds(3));
      team.barrier(t);
    });
  }
  EXPECT_EQ(job, ThreadTeam::kBusyJobs) << "the team goes alone after " << ThreadTeam::kBusyJobs << " jobs with a long wait";
  EXPECT_TRUE(team.alone());
  std::atomic<int> calls{0};
  team.run([&](int t) {
    calls.fetch_add(1);
    if (t == ThreadTeam::kAlone) ++ran_alone;
  });
  EXPECT_EQ(calls.load(), 1) << "a job run alone is called once";
  EXPECT_EQ(ran_alone, 1) << "with t = kAlone";
  EXPECT_EQ(team.jobs_alone(), 1);
  // a job run alone that meets is refused, not a hang
  EXPECT_THROW(team.run([&](int t) { team.barrier(t); }), std::logic_error);
  // a team not allowed to go alone keeps its threads; a test can make it run alone
  ThreadTeam idle(2);
  idle.allow_alone(false);
  for (int k = 0; k < ThreadTeam::kBusyJobs; ++k)
    idle.run([&](int t) {
      if (t == 1) std::this_thread::sleep_for(std::chrono::milliseconds(3));
      idle.barrier(t);
    });
  EXPECT_FALSE(idle.alone()) << "allow_alone(false)";
  idle.run_alone_for(2);
  int alone_calls = 0;
  for (int k = 0; k < 3; ++k) idle.run([&](int t) { alone_calls += t == ThreadTeam::kAlone ? 1 : 0; });
  EXPECT_EQ(alone_calls, 2);
  EXPECT_FALSE(idle.alone());
}

TEST(ThreadTeam, TheRoundTripProbeEndsAndGivesAPositiveTime) {
  // ThreadTeam::round_trip_ns: a cache line served by thread 0 and returned by thread 1 (its
  // value is the machine's; here only that it ends, within its 50 ms bound, and is a time)
  ThreadTeam two(2);
  const double ns = two.round_trip_ns(2000);
  EXPECT_GT(ns, 0.0);
  EXPECT_LT(ns, 5e7) << "at most the probe's 50 ms bound per round trip";
  EXPECT_EQ(two.jobs(), 1) << "one job";
  EXPECT_EQ(ThreadTeam(1).round_trip_ns(), 0.0) << "one thread: nothing to measure";
  two.run_alone_for(5);
  EXPECT_GT(two.round_trip_ns(100), 0.0) << "the probe uses both threads even while the team runs alone";
  EXPECT_TRUE(two.alone()) << "and leaves the alone period as it was";
}
