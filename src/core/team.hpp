// A team of threads that lives as long as its owner and runs one job at a time on all of them.
//
// The coupled step has several short parallel parts (the DEM's contact forces and integration,
// the volume rates, the pressure substitution, the fluid forces), each a fraction of a
// millisecond. Run on two pools of helper threads on two cores (the DEM's own and OpenMP's),
// whichever pool ran last has its helper awake and the other's must be woken: a futex wake and a
// scheduling latency per part, and runs that settle in a slow mode (docs/benchmarks.md,
// 2026-12-24). One team handed from part to part keeps one helper per core, spinning for a short
// adaptive budget between jobs and sleeping only when the next job is late (a loaded machine).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <thread>
#include <vector>

namespace fluidize {

/// One pause of a spinning wait (x86 PAUSE: the core yields to its sibling and the loop does not
/// flood the memory order machinery).
inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

/// Waits until `pred()` holds: spins (with a pause) for at most `budget_us`, then sleeps on `a`
/// (C++20 atomic wait: a futex) until a store to `a` that is notified. The budget follows the
/// waits it serves: a wait that ended within `max_us` (the other thread was running and arrived
/// soon: a spin catches it without a sleep and a wake-up) doubles it, up to max_us; a longer one
/// (the other thread had lost its core, or the next job came late) halves it. Idle, the threads
/// meet without sleeping; on a busy machine the budget falls to almost nothing and a waiting
/// thread sleeps at once, as under the passive OpenMP wait policy. Returns the wait in us.
template <typename A, typename Pred>
double adaptive_wait(const A& a, double& budget_us, double max_us, Pred&& pred) {
  if (pred()) return 0.0;
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const auto spin = std::chrono::duration<double, std::micro>(budget_us);
  bool met = false;
  for (int i = 0;; ++i) {
    if (pred()) {
      met = true;
      break;
    }
    cpu_relax();
    if ((i & 31) == 31 && Clock::now() - t0 > spin) break;
  }
  if (!met) {
    for (;;) {
      const auto seen = a.load(std::memory_order_acquire);
      if (pred()) break;
      a.wait(seen, std::memory_order_acquire);
    }
  }
  const double waited = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
  budget_us = waited <= max_us ? std::min(max_us, 2.0 * budget_us + 1.0) : 0.5 * budget_us;
  return waited;
}

/// T threads: the caller of run() (thread 0) and T - 1 helpers created with the team, which live
/// until it is destroyed. run(job) runs job(t) on every thread t and returns when all have
/// finished; barrier(t) meets all T inside a job. Between two jobs a helper spins for its
/// adaptive budget (at most kMaxSpinUs), then sleeps until the next. One job at a time, started
/// by one thread at a time (the team's owner): run() from inside a job, or while another thread's
/// job runs, throws std::logic_error. A job must not throw (std::terminate, as an exception
/// escaping an OpenMP region). The helpers block every signal (the owner polls its own). They do
/// not survive fork().
///
/// Alone: a job is also ready to be called once as job(kAlone), on the caller only, to do all of
/// it (every t's share, in an order that meets its meetings); barrier(kAlone) throws
/// std::logic_error (a job that is not ready to run alone).
/// The team runs its jobs that way for a while when the machine is busy with other work: when
/// kBusyJobs of the last kWindow jobs had a wait inside them longer than kLongWaitUs and than
/// kBusyShare of the job's time (a thread that lost its core: on two cores shared with other
/// work, a two-thread step waited a scheduler slice at its meetings and took 5-12 ms where one
/// thread takes 2-3; the share keeps the imbalance of long jobs out, a 20,000-sphere solve's
/// threads may part by a millisecond or two in a job of ten), the next jobs run alone,
/// then the team tries again: kMinAloneJobs jobs at first (a passing disturbance costs about
/// 128 coupled steps on one thread), twice as many each time the team goes alone again within
/// 2 kWindow jobs of its return (a lasting load: the tries cost less and less), up to
/// kMaxAloneJobs. Results must not depend on it (the callers' shares sum in a fixed order
/// whoever computes them).
class ThreadTeam {
 public:
  /// The longest spin of a wait [us], at a meeting or for the next job. Idle, the threads of a
  /// coupled step meet within a few tens of microseconds, but more after a remesh (cold caches)
  /// or when the host has placed the two vCPUs far apart (round_trip_ns): 20 us made them sleep
  /// at several meetings of each step there, and each wake-up (tens of us) widened the next gap.
  static constexpr double kMaxSpinUs = 150.0;
  static constexpr int kAlone = -1;              ///< the t of a job run alone
  static constexpr double kLongWaitUs = 1000.0;  ///< a wait this long, and
  static constexpr double kBusyShare = 0.3;      ///< this share of its job: the partner lost its core
  static constexpr int kWindow = 64, kBusyJobs = 4;
  static constexpr long kMinAloneJobs = 512, kMaxAloneJobs = 65536;

  explicit ThreadTeam(int threads);  ///< threads >= 1 (1: run() calls job(0) here)
  ~ThreadTeam();
  ThreadTeam(const ThreadTeam&) = delete;
  ThreadTeam& operator=(const ThreadTeam&) = delete;

  [[nodiscard]] int size() const { return T_; }

  template <typename Job>
  void run(Job&& job) {
    const std::function<void(int)> f = std::ref(job);
    run_function(f);
  }
  void barrier(int t);
  /// A wait of `us` microseconds inside the current job, by any of its threads (the team times
  /// its own meetings; a caller's own meetings report theirs here).
  void note_wait(double us) {
    if (!(us > kLongWaitUs)) return;
    double seen = longest_wait_us_.load(std::memory_order_relaxed);
    while (us > seen && !longest_wait_us_.compare_exchange_weak(seen, us, std::memory_order_relaxed)) {
    }
  }

  /// Jobs run so far, the helpers' waits for a job that outlasted their spin (they slept), and
  /// the jobs run alone: what tells an idle machine from a busy one.
  [[nodiscard]] long jobs() const { return jobs_; }
  [[nodiscard]] long helper_sleeps() const;
  [[nodiscard]] long jobs_alone() const { return jobs_alone_; }
  /// The mean round trip of a cache line between thread 0 and thread 1 of the team [ns] over
  /// `rounds` exchanges (one job, at most 50 ms; 0 for a team of one): what the host's placement
  /// of the two cores costs every meeting and every line that one thread writes and the other
  /// reads. On this VM it ranged over 45-1076 ns between runs of one day (docs/benchmarks.md).
  [[nodiscard]] double round_trip_ns(int rounds = 20000);
  /// Whether the next job runs alone, and (tests) making the next `jobs` jobs run alone.
  [[nodiscard]] bool alone() const { return T_ == 1 || alone_left_ > 0; }
  void run_alone_for(long jobs) { alone_left_ = jobs; }
  /// Whether a busy machine makes the team run alone (default true); false: always all threads.
  void allow_alone(bool allow) { allow_alone_ = allow; }

 private:
  void run_function(const std::function<void(int)>& f);
  void helper(int t);
  void stop_all();

  struct alignas(64) Budget {
    double meet = kMaxSpinUs;  ///< [us] spin of this thread at a meeting
    double idle = kMaxSpinUs;  ///< [us] spin of a helper waiting for the next job
    std::atomic<long> sleeps{0};
  };
  int T_;
  long jobs_ = 0, jobs_alone_ = 0;
  long alone_left_ = 0;
  long alone_period_ = kMinAloneJobs;
  long team_jobs_since_alone_ = 0;  ///< jobs on the team since the last alone period
  bool allow_alone_ = true;
  std::uint64_t recent_ = 0;  ///< bit i: job (jobs_ - i) had a long wait (the last kWindow)
  std::atomic<double> longest_wait_us_{0.0};  ///< in the current job, if over kLongWaitUs
  const std::function<void(int)>* job_ = nullptr;  ///< the job of the current run()
  std::vector<Budget> budget_;
  std::vector<std::thread> helpers_;
  alignas(64) std::atomic<unsigned> go_{0};    ///< bumped by run(): a new job
  alignas(64) std::atomic<unsigned> done_{0};  ///< helpers done with the current job
  alignas(64) std::atomic<unsigned> arrived_{0};
  alignas(64) std::atomic<unsigned> gen_{0};  ///< barrier generation
  std::atomic<bool> busy_{false};
  std::atomic<bool> stop_{false};
};

}  // namespace fluidize
