#include "core/team.hpp"

#include <pthread.h>

#include <algorithm>
#include <bit>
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
  long_wait_.store(false, std::memory_order_relaxed);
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
  recent_ = (recent_ << 1) | (long_wait_.load(std::memory_order_relaxed) ? 1U : 0U);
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
