#include "core/team.hpp"

#include <pthread.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <csignal>
#include <exception>
#include <stdexcept>

namespace fluidize {

ThreadTeam::ThreadTeam(int threads) : T_(threads), budget_(static_cast<std::size_t>(threads > 0 ? threads : 1)) {
  if (threads < 1) throw std::invalid_argument("ThreadTeam: threads must be >= 1");
  sigset_t all, old;
  sigfillset(&all);
  pthread_sigmask(SIG_SETMASK, &all, &old);
  try {
    for (int t = 1; t < T_; ++t) helpers_.emplace_back([this, t] { helper(t); });
  } catch (...) {
    pthread_sigmask(SIG_SETMASK, &old, nullptr);
    stop_all();
    throw;
  }
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
}

ThreadTeam::~ThreadTeam() { stop_all(); }

long ThreadTeam::helper_sleeps() const {
  long s = 0;
  for (const Budget& b : budget_) s += b.sleeps.load(std::memory_order_relaxed);
  return s;
}

void ThreadTeam::run_function(const std::function<void(int)>& f) {
  if (busy_.exchange(true, std::memory_order_acq_rel))
    throw std::logic_error("ThreadTeam::run: the team is already running a job (a nested or concurrent run)");
  ++jobs_;
  if (T_ == 1) {
    f(0);
    busy_.store(false, std::memory_order_release);
    return;
  }
  if (alone_left_ > 0) {
    --alone_left_;
    ++jobs_alone_;
    try {
      f(kAlone);
    } catch (...) {
      busy_.store(false, std::memory_order_release);
      throw;
    }
    busy_.store(false, std::memory_order_release);
    return;
  }
  longest_wait_us_.store(0.0, std::memory_order_relaxed);
  const auto start = std::chrono::steady_clock::now();
  job_ = &f;
  done_.store(0, std::memory_order_relaxed);
  go_.fetch_add(1, std::memory_order_release);
  go_.notify_all();
  try {
    f(0);
  } catch (...) {  // the helpers still use f
    std::terminate();
  }
  const auto want = static_cast<unsigned>(T_ - 1);
  note_wait(adaptive_wait(done_, budget_[0].meet, kMaxSpinUs, [&] { return done_.load(std::memory_order_acquire) == want; }));
  // the busy-machine rule (see the class comment), over the last kWindow jobs run on the team
  const double job_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  const double longest = longest_wait_us_.load(std::memory_order_relaxed);
  const bool busy = longest > kLongWaitUs && longest > kBusyShare * job_us;
  recent_ = (recent_ << 1) | (busy ? 1U : 0U);
  if constexpr (kWindow < 64) recent_ &= (std::uint64_t{1} << kWindow) - 1;
  ++team_jobs_since_alone_;
  if (allow_alone_ && std::popcount(recent_) >= kBusyJobs) {
    alone_period_ = team_jobs_since_alone_ <= 2 * kWindow ? std::min(kMaxAloneJobs, 2 * alone_period_) : kMinAloneJobs;
    alone_left_ = alone_period_;
    team_jobs_since_alone_ = 0;
    recent_ = 0;
  }
  busy_.store(false, std::memory_order_release);
}

double ThreadTeam::round_trip_ns(int rounds) {
  if (T_ < 2 || rounds < 1) return 0.0;
  // thread 0 serves 2i + 1, thread 1 returns 2i + 2; -1 ends the probe early (at most 50 ms: on
  // a busy machine thread 1 may wait for a core, and a round trip then lasts a slice)
  alignas(64) std::atomic<int> ball{0};
  double ns = 0.0;
  const long left = alone_left_;
  alone_left_ = 0;  // the probe needs both threads
  run([&](int t) {
    if (t == 0) {
      using Clock = std::chrono::steady_clock;
      const auto t0 = Clock::now();
      const auto limit = t0 + std::chrono::milliseconds(50);
      int done = 0;
      for (int i = 0; i < rounds; ++i) {
        ball.store(2 * i + 1, std::memory_order_release);
        for (int k = 0; ball.load(std::memory_order_acquire) != 2 * i + 2; ++k) {
          cpu_relax();
          if ((k & 1023) == 1023 && Clock::now() > limit) break;
        }
        if (ball.load(std::memory_order_acquire) != 2 * i + 2) break;
        done = i + 1;
        if ((i & 255) == 255 && Clock::now() > limit) break;
      }
      ns = done > 0 ? std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / done : 0.0;
      ball.store(-1, std::memory_order_release);
    } else if (t == 1) {
      for (int i = 0;; ++i) {
        int b;
        while ((b = ball.load(std::memory_order_acquire)) != 2 * i + 1 && b != -1) cpu_relax();
        // a compare-exchange, so that a late return never overwrites the end (-1)
        if (b == -1 || !ball.compare_exchange_strong(b, 2 * i + 2, std::memory_order_acq_rel)) break;
      }
    }
  });
  alone_left_ = left;
  return ns;
}

void ThreadTeam::barrier(int t) {
  if (t == kAlone) throw std::logic_error("ThreadTeam::barrier: a job run alone must not meet (it has every share)");
  if (T_ == 1) return;
  const unsigned g = gen_.load(std::memory_order_acquire);
  if (arrived_.fetch_add(1, std::memory_order_acq_rel) == static_cast<unsigned>(T_ - 1)) {
    arrived_.store(0, std::memory_order_relaxed);
    gen_.store(g + 1, std::memory_order_release);
    gen_.notify_all();
    return;
  }
  note_wait(adaptive_wait(gen_, budget_[static_cast<std::size_t>(t)].meet, kMaxSpinUs,
                          [&] { return gen_.load(std::memory_order_acquire) != g; }));
}

void ThreadTeam::helper(int t) {
  unsigned seen = 0;
  Budget& b = budget_[static_cast<std::size_t>(t)];
  for (;;) {
    const double before = b.idle;
    const double w = adaptive_wait(go_, b.idle, kMaxSpinUs, [&] { return go_.load(std::memory_order_acquire) != seen; });
    if (w > before) b.sleeps.fetch_add(1, std::memory_order_relaxed);
    seen = go_.load(std::memory_order_acquire);
    if (stop_.load(std::memory_order_acquire)) return;
    (*job_)(t);
    if (done_.fetch_add(1, std::memory_order_acq_rel) + 1 == static_cast<unsigned>(T_ - 1)) done_.notify_one();
  }
}

void ThreadTeam::stop_all() {
  stop_.store(true, std::memory_order_release);
  go_.fetch_add(1, std::memory_order_release);
  go_.notify_all();
  for (std::thread& h : helpers_) h.join();
  helpers_.clear();
}

}  // namespace fluidize
