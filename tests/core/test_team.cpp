// The thread team of core/team.hpp: every thread runs each job once, a barrier holds every
// thread until all have reached it, jobs follow each other on the same helpers, and a nested run
// is refused with a message instead of a deadlock.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

#include "core/team.hpp"

using fluidize::ThreadTeam;

TEST(ThreadTeam, EveryThreadRunsEveryJobOnceAndTheBarrierHoldsThemAll) {
  for (const int T : {1, 2, 3}) {
    ThreadTeam team(T);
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
  std::atomic<int> ran{0};
  team.run([&](int) { ran.fetch_add(1); });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  team.run([&](int) { ran.fetch_add(1); });
  EXPECT_EQ(ran.load(), 4);
  EXPECT_GE(team.helper_sleeps(), 1) << "a 20 ms gap is longer than the " << ThreadTeam::kMaxSpinUs << " us spin";
}
