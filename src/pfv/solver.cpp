// Pressure solve: CHOLMOD supernodal Cholesky (analyse + factorize once per mesh, one
// back-substitution per solve, our own vectorized supernodal kernel) or Jacobi-PCG warm-started
// from the previous pressure.
#include "pfv/solver.hpp"

#include <cholmod.h>
#include <dlfcn.h>

#include <omp.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <ctime>
#include <string>
#include <utility>
#include <stdexcept>

#include "core/team.hpp"
#include "pfv/factor.hpp"
#include "pfv/ordering.hpp"

namespace fluidize::pfv::detail {

namespace {

/// Geometric nested dissection of the pore graph: split a set of pores at the median of its
/// widest coordinate, order both halves recursively, and the pores of one side that touch the
/// other (a vertex separator) last. O(n log n); reuses no state. `adj` is CSR without diagonal.
void dissect(std::vector<int>& set, const std::vector<Vec3>& pos, const std::vector<int>& ptr,
             const std::vector<int>& adj, std::vector<int>& side, std::vector<int>& order) {
  if (set.size() <= 48) {
    order.insert(order.end(), set.begin(), set.end());
    return;
  }
  // try the three axes, keep the smallest separator
  std::vector<int> best_left, best_right, best_sep;
  std::vector<int> work(set);
  for (int axis = 0; axis < 3; ++axis) {
    const auto mid = work.begin() + static_cast<std::ptrdiff_t>(work.size() / 2);
    std::nth_element(work.begin(), mid, work.end(), [&](int a, int b) {
      return pos[static_cast<std::size_t>(a)][axis] < pos[static_cast<std::size_t>(b)][axis];
    });
    for (auto it = work.begin(); it != mid; ++it) side[static_cast<std::size_t>(*it)] = 1;
    for (auto it = mid; it != work.end(); ++it) side[static_cast<std::size_t>(*it)] = 2;
    std::vector<int> sep, left_in;
    for (auto it = work.begin(); it != mid; ++it) {
      const int v = *it;
      bool touches = false;
      for (int q = ptr[static_cast<std::size_t>(v)]; q < ptr[static_cast<std::size_t>(v) + 1]; ++q)
        if (side[static_cast<std::size_t>(adj[static_cast<std::size_t>(q)])] == 2) { touches = true; break; }
      (touches ? sep : left_in).push_back(v);
    }
    for (int v : work) side[static_cast<std::size_t>(v)] = 0;
    if (axis == 0 || sep.size() < best_sep.size()) {
      best_sep = std::move(sep);
      best_left = std::move(left_in);
      best_right.assign(mid, work.end());
    }
  }
  set.clear();
  set.shrink_to_fit();
  work.clear();
  work.shrink_to_fit();
  dissect(best_left, pos, ptr, adj, side, order);
  dissect(best_right, pos, ptr, adj, side, order);
  order.insert(order.end(), best_sep.begin(), best_sep.end());
}

/// One BLAS thread for CHOLMOD's factorization. OpenBLAS (Debian's default libblas) starts a
/// worker per core, and after every threaded call its workers keep polling with sched_yield for
/// a while; in the coupled loop that takes a core from the solve and the DEM after each remesh
/// (coupled step 2.57 -> 2.04 ms on 2 threads, docs/benchmarks.md), while the factorization is no
/// faster with two BLAS threads here (0.32-0.37 s either way). The call is looked up at run time,
/// so another BLAS without it is left as it is.
void single_threaded_blas() {
  static const bool done = [] {
    using SetThreads = void (*)(int);
    if (void* f = dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))
      reinterpret_cast<SetThreads>(f)(1);
    return true;
  }();
  (void)done;
}

/// factor_exp of the float copy: 2^e brings the largest sqrt(A_kk), a bound of every |L_ij|,
/// near 1.
int single_exponent(const std::vector<double>& diag) {
  const double amax = *std::max_element(diag.begin(), diag.end());
  return -std::ilogb(std::sqrt(amax));
}

/// The double values of a single-precision factorization are scratch: rounded to the float copy
/// as they are made, then dropped. One spare buffer is kept process-wide for the next remesh,
/// because a fresh one is first touched page by page: at 30k pores 27 MB, ~6.6k page faults,
/// measured 4-9 ms of a remesh's CPU (docs/benchmarks.md, issue 14). Buffers above kKeepBytes
/// (a layer of about 45k spheres, the fill growing like N^4/3) are freed as before, so a large
/// run does not hold its double factor between remeshes. The peak is unchanged: the spare is at
/// most the double factor that a remesh allocates anyway. A remesh that finds the spare in use
/// (two at once) allocates its own. The contents never matter: the factorization zeroes each
/// block before it writes it.
class FactorScratch {
 public:
  static constexpr std::size_t kKeepBytes = std::size_t{512} << 20;
  static FactorScratch take(std::size_t n) {
    FactorScratch s;
    {
      const std::lock_guard<std::mutex> lock(mutex());
      if (spare().size_ >= n) s = std::move(spare());
    }
    if (s.size_ < n) {
      // a quarter spare, as the next mesh's factor is often a little larger; not value-initialized,
      // so the pages never written (the spare part, most of the time) are never mapped
      s = FactorScratch{};
      s.size_ = n + n / 4;
      s.p_ = std::unique_ptr<double[]>(new double[s.size_]);
    }
    return s;
  }
  static void give(FactorScratch s) {
    if (!s.p_ || s.size_ * sizeof(double) > kKeepBytes) return;
    const std::lock_guard<std::mutex> lock(mutex());
    if (s.size_ > spare().size_) spare() = std::move(s);
  }
  [[nodiscard]] double* data() const { return p_.get(); }
  FactorScratch() = default;
  FactorScratch(FactorScratch&& o) noexcept : p_(std::move(o.p_)), size_(std::exchange(o.size_, 0)) {}
  FactorScratch& operator=(FactorScratch&& o) noexcept {
    p_ = std::move(o.p_);
    size_ = std::exchange(o.size_, 0);
    return *this;
  }

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  static FactorScratch& spare() {
    static FactorScratch s;
    return s;
  }
  std::unique_ptr<double[]> p_;
  std::size_t size_ = 0;
};

/// The float factor's vector, handed from a released factor to the next setup. A fresh
/// std::vector<float> of the factor's size is zeroed (value-initialized) and first touched page
/// by page before the factorization overwrites every entry: 5-6 ms of a remesh's CPU at 30k
/// pores (13 MB; measured, docs/benchmarks.md, issue 14). The spare keeps its size, so that
/// resize() to the next factor's size initializes at most the few entries beyond it (and never
/// touches the reserve beyond that). The memory peak is
/// unchanged: a remesh releases the factor in use before it builds the next one
/// (FlowSolver::remesh), and the spare is that factor's vector; above kKeepBytes it is freed as
/// before. Never destroyed (a solver destroyed during static destruction may still give).
class FloatFactorSpare {
 public:
  static constexpr std::size_t kKeepBytes = std::size_t{512} << 20;
  static std::vector<float> take(std::size_t n) {
    std::vector<float> v;
    {
      const std::lock_guard<std::mutex> lock(state().mutex);
      if (state().spare.capacity() >= n) v.swap(state().spare);
    }
    if (v.capacity() < n) {
      v = {};
      v.reserve(n + n / 4);  // a quarter spare: the next factor is often a little larger
    }
    v.resize(n);  // initializes only the entries beyond the spare's last size
    return v;
  }
  static void give(std::vector<float>&& v) {
    if (v.capacity() == 0 || v.capacity() * sizeof(float) > kKeepBytes) return;
    const std::lock_guard<std::mutex> lock(state().mutex);
    if (v.capacity() > state().spare.capacity()) state().spare.swap(v);
  }

 private:
  struct State {
    std::mutex mutex;
    std::vector<float> spare;
  };
  static State& state() {
    static State* s = new State;  // never destroyed
    return *s;
  }
};

}  // namespace

/// The back-substitution's buffers in the value type T of the factor it reads: the right-hand side
/// / solution in the factor's order, the gathered rows of one supernode, and per thread label of
/// the two-way schedule its updates of the top rows and of the shared chain's rows (acc: the top
/// rows from 0, the chain's after them) and its scratch.
template <typename T>
struct SolveWork {
  std::vector<T> y, gather, dots;
  std::array<std::vector<T>, 2> acc, work2, dots2;
  std::array<std::vector<T>, 2> root_part;  // backward partial sums of the dense root's two row halves
  std::vector<T> acc_chain;                 // the shared chain's updates of the top rows
  void size(std::size_t n, std::size_t max_rows, std::size_t top_rows, std::size_t chain_rows, bool dense_root) {
    y.assign(n, T(0));
    gather.assign(max_rows, T(0));
    dots.assign(max_rows, T(0));
    for (auto& part : root_part) part.assign(dense_root ? top_rows : 0, T(0));
    acc_chain.assign(chain_rows > 0 ? top_rows : 0, T(0));
    for (std::size_t g = 0; g < 2; ++g) {
      acc[g].assign(top_rows + chain_rows, T(0));
      work2[g].assign(max_rows, T(0));
      dots2[g].assign(max_rows, T(0));
    }
  }
  void clear() { *this = SolveWork{}; }
};

/// The pores of a factor named by their sorted vertices (sphere or plane ids), each with its
/// place in that factor's order: bucketed by the largest vertex (a sphere id: every pore has one),
/// each bucket in insertion order, so a repeated key finds its first entry. Two passes to build
/// and a scan of about six entries per look-up, no allocation per pore (it replaced an
/// std::unordered_map: 3-4 ms less per remesh at 30k pores, docs/benchmarks.md, issue 14).
class PoreIndex {
 public:
  using Key = std::array<int, 4>;
  [[nodiscard]] bool empty() const { return rank_.empty(); }
  void clear() {
    start_.clear();
    rest_.clear();
    rank_.clear();
  }
  /// keys[k] (sorted ascending) is the pore at place k.
  void build(const std::vector<Key>& keys) {
    int nv = 0;
    for (const Key& k : keys) nv = std::max(nv, k[3] + 1);
    start_.assign(static_cast<std::size_t>(nv) + 1, 0);
    for (const Key& k : keys) {
      if (k[3] < 0) throw std::logic_error("pfv: a pore without a sphere vertex");
      ++start_[static_cast<std::size_t>(k[3]) + 1];
    }
    for (std::size_t v = 0; v + 1 < start_.size(); ++v) start_[v + 1] += start_[v];
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    rest_.resize(keys.size());
    rank_.resize(keys.size());
    for (std::size_t r = 0; r < keys.size(); ++r) {
      const Key& k = keys[r];
      const auto f = static_cast<std::size_t>(fill[static_cast<std::size_t>(k[3])]++);
      rest_[f] = {k[0], k[1], k[2]};
      rank_[f] = static_cast<int>(r);
    }
  }
  /// The place of the pore with sorted vertices `k`, or -1.
  [[nodiscard]] int find(const Key& k) const {
    if (k[3] < 0 || static_cast<std::size_t>(k[3]) + 1 >= start_.size()) return -1;
    const std::array<int, 3> head{k[0], k[1], k[2]};
    for (int q = start_[static_cast<std::size_t>(k[3])]; q < start_[static_cast<std::size_t>(k[3]) + 1]; ++q)
      if (rest_[static_cast<std::size_t>(q)] == head) return rank_[static_cast<std::size_t>(q)];
    return -1;
  }

 private:
  std::vector<int> start_;
  std::vector<std::array<int, 3>> rest_;
  std::vector<int> rank_;
};

namespace {

/// The longest spin of a wait in a two-thread solve before it sleeps (std::atomic::wait, a
/// futex), per thread an adaptive budget (fluidize::adaptive_wait, core/team.hpp): a wait that
/// ends within it doubles the budget, a longer one halves it. Idle, the two halves of a phase
/// end within a few tens of microseconds of each other, but just after a remesh (cold caches)
/// and when the host places the two vCPUs far apart they drift by more: with a fixed 20 us
/// spin a thread then slept at 5-7 of the meetings of each solve, and each futex wake-up made
/// the next drift larger (a solve of 1.3-2.0 ms instead of 0.7 for several solves after every
/// remesh, bench side_by_side scenario, 2026-12-24); at 150 us no meeting sleeps there. On a
/// loaded machine the waits outlast it and the budget falls to almost nothing: a waiting thread
/// then sleeps at once.
constexpr double kSolveSpinUs = 150.0;

/// A spin budget of one thread, on its own cache line, with the team its waits are reported to
/// (ThreadTeam::note_wait: the team runs its jobs alone on a busy machine).
struct alignas(64) SpinBudget {
  double us = kSolveSpinUs;
  ThreadTeam* team = nullptr;
  void waited(double w) const {
    if (team != nullptr) team->note_wait(w);
  }
};

/// Two threads meeting between the phases of the mixed solve: each waits until the other has
/// arrived, spinning within its budget, then sleeping.
class TeamSync {
 public:
  void operator()(SpinBudget& budget) {
    const unsigned g = gen_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) == 1) {
      arrived_.store(0, std::memory_order_relaxed);
      gen_.store(g + 1, std::memory_order_release);
      gen_.notify_one();
      return;
    }
    budget.waited(adaptive_wait(gen_, budget.us, kSolveSpinUs, [&] { return gen_.load(std::memory_order_acquire) != g; }));
  }

 private:
  alignas(64) std::atomic<unsigned> arrived_{0};
  alignas(64) std::atomic<unsigned> gen_{0};
};

/// A count that one thread of a team raises and the other waits on (the dependencies of the
/// two-way back-substitution): a tag (substitution << 16) + tasks done, where substitution counts
/// from 1 in each solve (set back to 0 before each solve's region, Impl::run: at most 50
/// iterations, so no tag wraps); the waiter spins within its budget, then sleeps, as TeamSync.
class Flag {
 public:
  static std::uint32_t tag(std::uint32_t seq, int count) {
    return (seq << 16) + static_cast<std::uint32_t>(count);
  }
  void set(std::uint32_t v) {
    v_.store(v, std::memory_order_release);
    v_.notify_all();
  }
  /// Returns whether it waited longer than its spin (the other thread was away: a loaded machine).
  bool wait_for(std::uint32_t target, SpinBudget& budget) const {
    auto reached = [&] { return static_cast<std::int32_t>(v_.load(std::memory_order_acquire) - target) >= 0; };
    if (reached()) return false;
    const double spin = budget.us;
    const double w = adaptive_wait(v_, budget.us, kSolveSpinUs, reached);
    budget.waited(w);
    return w > spin;
  }

 private:
  std::atomic<std::uint32_t> v_{0};
};

/// The flags of a team, each raised by one label only: forward tasks, dense-root blocks (see
/// root_forward) and backward tasks done; each on its own cache line. With the meeting and the
/// spin budget of each thread: they persist from solve to solve.
struct TeamFlags {
  struct alignas(64) Line {
    Flag f;
  };
  std::array<Line, 2> fwd, root, bwd;
  /// a wait of the dense root's blocks outlasted its spin in this substitution (see root_team)
  alignas(64) std::atomic<bool> root_slept{false};
  TeamSync sync;
  std::array<SpinBudget, 2> spin;
};

/// The most tasks a label may have in one list (the flags count them in 16 bits).
constexpr std::size_t kMaxTasks = 30000;
/// The cost of a supernode's row in the two-way schedule, in factor entries (schedule()).
constexpr double kRowCost = 18.0;
/// Columns per block of the dense root (root_forward, root_backward): a multiple of 4, as the
/// kernels' groups of columns.
constexpr int kRootBlock = 64;

/// The two halves of a phase that either thread of a team may do: each does its own half unless
/// the other has taken it, then the other's if still free, then waits until both are done. The
/// first phase after the fork: the calling thread starts at once, while the other is still waking
/// (a passive wait: tens of us on this VM), and goes on as soon as both halves are done, whoever
/// did them; each half's arithmetic is the same whoever does it.
struct Claims {
  std::array<std::atomic<bool>, 2> taken{};
  std::atomic<std::uint32_t> done{0};
};

/// How the mixed solve's body runs: serially (one thread does both halves of every phase, and the
/// master parts), or as thread `me` of a team of two (its half of every phase, then a meeting;
/// `flags`: the team's flags for the back-substitution's dependencies).
/// The halves and the order of every sum are the same either way.
struct Exec {
  int me = -1;  ///< -1: serial; 0 or 1: this thread of the team
  TeamFlags* flags = nullptr;
  /// this thread's spin budget (team only)
  [[nodiscard]] SpinBudget& spin() const { return flags->spin[static_cast<std::size_t>(me)]; }
  void meet() const {
    if (me >= 0) flags->sync(spin());
  }
  /// f(h) for this thread's halves with no meeting after it: the last phase of a region, whose
  /// end joins the threads
  template <typename F>
  void last_phase(F&& f) const {
    if (me < 0) {
      f(0);
      f(1);
    } else {
      f(me);
    }
  }
  /// f(h) for this thread's halves, then (team) wait for the other thread
  template <typename F>
  void phase(F&& f) const {
    last_phase(f);
    meet();
  }
  /// f(h) for both halves as in phase(), but on a team each half by whichever thread takes it
  /// first (Claims), and no meeting: each thread goes on once both halves are done
  template <typename F>
  void claimed_phase(F&& f, Claims& c) const {
    if (me < 0) {
      f(0);
      f(1);
      return;
    }
    for (const int h : {me, 1 - me}) {
      if (c.taken[static_cast<std::size_t>(h)].exchange(true, std::memory_order_acq_rel)) continue;
      f(h);
      c.done.fetch_add(1, std::memory_order_acq_rel);
      c.done.notify_all();
    }
    spin().waited(adaptive_wait(c.done, spin().us, kSolveSpinUs, [&] { return c.done.load(std::memory_order_acquire) >= 2; }));
  }
  [[nodiscard]] bool is_master() const { return me <= 0; }
};

}  // namespace

struct PressureSolver::Impl {
  cholmod_common cc{};
  cholmod_factor* L = nullptr;
  bool started = false;
  LinearSolver kind = LinearSolver::cholmod;
  double tol = 1e-10;
  int max_iter = 1000;
  int iterations = 0;
  std::vector<int> unknown;       // pore -> unknown index or -1
  std::vector<int> pore_of;       // unknown -> pore
  // full symmetric CSR of the matrix (PCG and checks)
  std::vector<int> row_ptr, col;
  std::vector<double> val, diag;
  std::vector<double> x_last;
  std::vector<double> inv_diag;  // 1 / L_kk, in the factor's (permuted) order
  SolveWork<double> wd;          // buffers of the double back-substitution
  // Mixed precision (FactorPrecision::single): the factor's values and inv_diag in float (the
  // double ones freed), the matrix in the factor's order (CSR), and the CG vectors.
  FactorPrecision precision = FactorPrecision::double_;
  double solve_tol = 1e-10;
  std::vector<float> lx_f, inv_diag_f;
  int factor_exp = 0;  // lx_f = float(2^factor_exp lx)
  SolveWork<float> wf;
  std::vector<int> fr_ptr, fr_col;
  std::vector<double> fr_val;
  std::vector<double> cg_b, cg_x, cg_r, cg_z, cg_d, cg_q;
  // Two-way schedule of the supernodal elimination tree (see schedule()): per thread label, the
  // tasks of the forward pass in order (whole subtrees, and at most one shared chain, the one
  // whose subtree both labels work in) and those of the backward pass; the top chain
  // [top_begin, nsuper) after both.
  struct Task {
    std::size_t lo = 0, hi = 0;  // supernodes [lo, hi)
    bool chain = false;          // the shared chain (its owner merges the other label's updates)
    int need = 0;                // tasks of the other label's list done before this one
  };
  std::array<std::vector<Task>, 2> fwd_tasks, bwd_tasks;
  std::vector<std::pair<int, Task>> serial_fwd;  // all the tasks with their labels, in postorder
  int chain_owner = -1;                    // label that solves the shared chain (-1: none)
  int chain_lo = 0, chain_len = 0;         // its columns
  std::size_t top_begin = 0;
  int split = 0;                           // first column of the top chain
  std::size_t top_rows = 0;                // columns of the top chain
  int threads = 1;                         // threads allowed to the back-substitution
  std::vector<int> pore_perm;     // factor order -> pore (pore_of[Perm[k]])
  std::vector<int> pos_of_pore;   // its inverse: pore -> factor order (-1: a p = 0 pore)
  std::vector<int> top_pores;     // pores held at p = 0
  bool dense_root = false;                 // the top chain is one dense root (see root_forward)
  std::vector<int> root_fcut, root_bcut;   // per column block of the dense root (see root_cuts)
  std::unique_ptr<TeamFlags> flags = std::make_unique<TeamFlags>();
  // The dense root on both threads of a team (root_forward: two flags per column block each way)
  // or on the first alone while the other waits at a meeting: the same arithmetic. On a loaded
  // machine the other thread is often away, and every block would wait for it: after a
  // substitution in which a root wait outlasted its spin, the next kRootAloneSolves solves run
  // the root alone, then both are tried again. Only the work depends on it.
  static constexpr int kRootAloneSolves = 64;
  int root_alone_left = 0;
  bool root_team = true;                   // this solve's choice (read by both threads)
  [[nodiscard]] bool team_ok() const { return threads > 1 && !fwd_tasks[0].empty() && !fwd_tasks[1].empty(); }
  void schedule();
  // w.y := (L L^T)^-1 w.y in the factor's order with the factor values lx (double or float), the
  // right-hand side put in by init(k0, k1) (entries [k0, k1) of w.y, called once for every
  // column, before any update of it), and p[pore] from the result when p is not null. On a team
  // (ex.me >= 0) each thread runs its label's tasks; serially the same tasks in an order that
  // meets their dependencies: the same arithmetic either way.
  template <typename T, typename Init>
  void substitute(const Exec& ex, std::uint32_t tag_seq, SolveWork<T>& w, const T* lx, const T* idiag, double* p,
                  Init&& init);
  template <typename T, typename Init>
  void root_forward(int me, std::uint32_t tag_seq, SolveWork<T>& w, const T* lx, const T* idiag, Init&& init);
  template <typename T>
  void root_backward(int me, std::uint32_t tag_seq, SolveWork<T>& w, const T* lx, const T* idiag, double* p);
  // body(ex) on two threads of `team` when there is one and team_ok(), else serially
  ThreadTeam* team = nullptr;  // the current solve's (solve())
  template <typename Body>
  void run(Body&& body);
  void make_single_copy();
  void mixed_solve(const std::vector<double>& source, const std::vector<double>& rate, std::vector<double>& p,
                   SolveHints hints);
  // what the mixed solve keeps between calls (valid only after a solve that returned): the
  // sources in the factor's order and their sums per half (source_kept), and cg_x = the last
  // solution, of which p is the scatter (start_kept)
  std::vector<double> src_f;
  std::array<double, 2> src_sum{};
  bool source_kept = false, start_kept = false;
  // A x0 carried from the last solve instead of a new product (ax_f, the factor's order): a true
  // product when the start is not the solver's own, then ax += alpha q at each update. ax_drift
  // bounds ||ax_f - A x||_2 (A x exact) by the rounding of those updates; the stopping rule
  // allows for it, and a true product is taken again when it exceeds 0.1 of the solve's
  // targets (see mixed_solve).
  std::vector<double> ax_f;
  double ax_drift = 0.0;
  bool ax_kept = false;       // ax_f belongs to cg_x (with start_kept)
  bool ax_restored = false;   // restore_product(): ax_f belongs to the p of the next solve
  double abs_row = 0.0;       // max_i sum_j |A_ij| (0: not yet computed for this factor)
  int row_nnz = 0;            // max entries of a row of A
  double analyse_cpu_s = 0, flops = 0;
  // Ordering kept across remeshes (FlowParams::ordering_reuse): each pore of the last factor,
  // named by its sorted vertices, with its place in that factor's order; the fill per unknown
  // of the last fresh ordering; what the last setup did.
  PoreIndex last_rank;
  std::vector<int> last_parent;  // elimination-tree parent of each column of the last factor (-1: root)
  double fresh_fill = 0.0;  // L entries per unknown of the last fresh ordering
  std::vector<int> restored_perm;  // restore_ordering(): the permutation the next setup takes
  OrderingStats stats;

  Impl() {
    single_threaded_blas();
    cholmod_start(&cc);
    started = true;
    cc.supernodal = CHOLMOD_SUPERNODAL;
    // setup() hands CHOLMOD a nested-dissection ordering (METIS or geometric): on these 3D pore
    // graphs it fills about half as much as AMD, and no AMD trial is spent
    cc.nmethods = 1;
    cc.method[0].ordering = CHOLMOD_GIVEN;
  }
  ~Impl() {
    release();
    if (started) cholmod_finish(&cc);
  }
  void release() {
    if (L) cholmod_free_factor(&L, &cc);
    FloatFactorSpare::give(std::move(lx_f));  // for the next setup (see FloatFactorSpare)
    lx_f = {};
    inv_diag_f = {};
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
};

PressureSolver::PressureSolver() : impl_(std::make_unique<Impl>()) {}
PressureSolver::~PressureSolver() = default;
PressureSolver::PressureSolver(PressureSolver&&) noexcept = default;
PressureSolver& PressureSolver::operator=(PressureSolver&&) noexcept = default;
std::size_t PressureSolver::unknowns() const { return impl_->pore_of.size(); }
int PressureSolver::last_iterations() const { return impl_->iterations; }
double PressureSolver::analyse_cpu_s() const { return impl_->analyse_cpu_s; }
double PressureSolver::factor_flops() const { return impl_->flops; }
const OrderingStats& PressureSolver::ordering_stats() const { return impl_->stats; }
void PressureSolver::release_factor() { impl_->release(); }

std::pair<std::vector<int>, double> PressureSolver::ordering_memory() const {
  const Impl& m = *impl_;
  std::vector<int> perm;
  if (m.L) {
    const auto* p = static_cast<const int*>(m.L->Perm);
    perm.assign(p, p + m.L->n);
  }
  return {perm, m.fresh_fill};
}
void PressureSolver::restore_ordering(std::vector<int> perm, double fresh_fill) {
  impl_->restored_perm = std::move(perm);
  impl_->fresh_fill = fresh_fill;
}
double PressureSolver::factor_nnz() const {
  if (!impl_->L) return 0.0;
  // supernodal: xsize is the number of entries stored
  return static_cast<double>(impl_->L->is_super ? impl_->L->xsize : impl_->L->nzmax);
}

void PressureSolver::setup(const Geometry& geo, const FlowParams& params, const PressureSolver* previous,
                           int factor_threads) {
  Impl& m = *impl_;
  const Impl* prev = previous && previous != this ? previous->impl_.get() : nullptr;
  if (prev) m.fresh_fill = prev->fresh_fill;  // carried over while the ordering is reused
  m.release();
  m.kind = params.solver;
  m.threads = params.threads > 0 ? params.threads : omp_get_max_threads();
  m.tol = params.pcg_tolerance;
  m.precision = params.factor_precision;
  m.solve_tol = params.solve_tolerance;
  m.max_iter = params.pcg_max_iterations;
  const std::size_t np = geo.pores();
  m.unknown.assign(np, -1);
  m.pore_of.clear();
  for (std::size_t c = 0; c < np; ++c) {
    if (geo.kind[c] == PoreKind::top) continue;
    m.unknown[c] = static_cast<int>(m.pore_of.size());
    m.pore_of.push_back(static_cast<int>(c));
  }
  const std::size_t nu = m.pore_of.size();
  if (nu == 0) throw std::runtime_error("pfv: no free pore");
  // CSR by counting
  m.diag.assign(nu, 0.0);
  std::vector<int> count(nu, 0);
  for (std::size_t t = 0; t < geo.throats(); ++t) {
    const int i = m.unknown[static_cast<std::size_t>(geo.throat_pore[t][0])];
    const int j = m.unknown[static_cast<std::size_t>(geo.throat_pore[t][1])];
    const double g = geo.conductance[t];
    if (i >= 0) m.diag[static_cast<std::size_t>(i)] += g;
    if (j >= 0) m.diag[static_cast<std::size_t>(j)] += g;
    if (i >= 0 && j >= 0) {
      ++count[static_cast<std::size_t>(i)];
      ++count[static_cast<std::size_t>(j)];
    }
  }
  m.row_ptr.assign(nu + 1, 0);
  for (std::size_t i = 0; i < nu; ++i) m.row_ptr[i + 1] = m.row_ptr[i] + count[i] + 1;
  m.col.assign(static_cast<std::size_t>(m.row_ptr[nu]), 0);
  m.val.assign(m.col.size(), 0.0);
  std::vector<int> fill(m.row_ptr.begin(), m.row_ptr.end() - 1);
  for (std::size_t i = 0; i < nu; ++i) {
    const auto f = static_cast<std::size_t>(fill[i]++);
    m.col[f] = static_cast<int>(i);
    m.val[f] = m.diag[i];
  }
  for (std::size_t t = 0; t < geo.throats(); ++t) {
    const int i = m.unknown[static_cast<std::size_t>(geo.throat_pore[t][0])];
    const int j = m.unknown[static_cast<std::size_t>(geo.throat_pore[t][1])];
    if (i < 0 || j < 0) continue;
    const double g = geo.conductance[t];
    auto fi = static_cast<std::size_t>(fill[static_cast<std::size_t>(i)]++);
    m.col[fi] = j;
    m.val[fi] = -g;
    auto fj = static_cast<std::size_t>(fill[static_cast<std::size_t>(j)]++);
    m.col[fj] = i;
    m.val[fj] = -g;
  }
  m.x_last.assign(nu, 0.0);
  m.top_pores.clear();
  for (std::size_t c = 0; c < np; ++c)
    if (m.unknown[c] < 0) m.top_pores.push_back(static_cast<int>(c));
  for (std::size_t i = 0; i < nu; ++i)
    if (!(m.diag[i] > 0)) throw std::runtime_error("pfv: isolated pore (no throat)");
  if (m.kind != LinearSolver::cholmod) return;

  // upper triangle, column-major (CSC) = lower triangle of the CSR rows read as columns
  const std::size_t nnz_upper = nu + (m.col.size() - nu) / 2;
  cholmod_sparse* A = cholmod_allocate_sparse(nu, nu, nnz_upper, 1, 1, 1, CHOLMOD_REAL, &m.cc);
  auto* Ap = static_cast<int*>(A->p);
  auto* Ai = static_cast<int*>(A->i);
  auto* Ax = static_cast<double*>(A->x);
  // column j of the upper triangle holds rows i <= j: take row j's entries with col <= j
  std::size_t pos = 0;
  std::vector<std::pair<int, double>> row;
  for (std::size_t j = 0; j < nu; ++j) {
    Ap[j] = static_cast<int>(pos);
    // entries of row j with column <= j, sorted
    row.clear();
    for (int q = m.row_ptr[j]; q < m.row_ptr[j + 1]; ++q) {
      const auto uq = static_cast<std::size_t>(q);
      if (m.col[uq] <= static_cast<int>(j)) row.emplace_back(m.col[uq], m.val[uq]);
    }
    std::sort(row.begin(), row.end());
    for (auto& [i, v] : row) {
      if (pos > 0 && static_cast<std::size_t>(Ap[j]) < pos && Ai[pos - 1] == i) {
        Ax[pos - 1] += v;  // duplicate throat between the same pair of pores
        continue;
      }
      Ai[pos] = i;
      Ax[pos] = v;
      ++pos;
    }
  }
  Ap[nu] = static_cast<int>(pos);
  const double c0 = static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
  Graph graph;  // the pore graph without the diagonal (built at the first use)
  auto pore_graph = [&]() -> const Graph& {
    if (graph.ptr.empty()) {
      graph.ptr.assign(nu + 1, 0);
      graph.adj.reserve(m.col.size() - nu);
      for (std::size_t i = 0; i < nu; ++i) {
        for (int q = m.row_ptr[i]; q < m.row_ptr[i + 1]; ++q)
          if (m.col[static_cast<std::size_t>(q)] != static_cast<int>(i)) graph.adj.push_back(m.col[static_cast<std::size_t>(q)]);
        graph.ptr[i + 1] = static_cast<int>(graph.adj.size());
      }
    }
    return graph;
  };
  auto key_of = [&](std::size_t u) {
    std::array<int, 4> k = geo.vertex[static_cast<std::size_t>(m.pore_of[u])];
    std::sort(k.begin(), k.end());
    return k;
  };
  m.stats = OrderingStats{};
  m.stats.unknowns = nu;
  std::vector<int> restored;
  restored.swap(m.restored_perm);
  if (!restored.empty()) {
    // a checkpoint's factor: its final permutation as it was (already postordered, so CHOLMOD
    // must not postorder it again), and no fresh ordering
    if (restored.size() != nu) {
      cholmod_free_sparse(&A, &m.cc);
      throw std::runtime_error("checkpoint: the kept ordering does not fit the rebuilt mesh");
    }
    const int postorder = m.cc.postorder;
    m.cc.postorder = 0;
    m.cc.nmethods = 1;
    m.cc.method[0].ordering = CHOLMOD_GIVEN;
    m.L = cholmod_analyze_p(A, restored.data(), nullptr, 0, &m.cc);
    m.cc.postorder = postorder;
    m.stats.reused = m.L != nullptr;
  } else if (params.ordering_reuse > 0.0 && prev && !prev->last_rank.empty() && m.fresh_fill > 0.0) {
    // The last factor's order for the pores that persist (same four vertices); each new pore
    // joins the separator of the last elimination tree that splits its neighbours, and no edge
    // links two subtrees that tree kept apart (mapped_order, ordering.hpp). CHOLMOD analyses
    // that order; it is kept unless its fill exceeds the last fresh ordering's per unknown by
    // more than FlowParams::ordering_reuse.
    constexpr int kUnplaced = -1;
    std::vector<int> rank(nu, kUnplaced);
    std::size_t kept = 0;
    for (std::size_t i = 0; i < nu; ++i) {
      const int r = prev->last_rank.find(key_of(i));
      if (r >= 0) {
        rank[i] = r;
        ++kept;
      }
    }
    m.stats.kept = kept;
    std::vector<int> order = mapped_order(pore_graph(), rank, prev->last_parent);
    m.cc.nmethods = 1;
    m.cc.method[0].ordering = CHOLMOD_GIVEN;
    m.L = cholmod_analyze_p(A, order.data(), nullptr, 0, &m.cc);
    if (m.L && m.cc.lnz <= (1.0 + params.ordering_reuse) * m.fresh_fill * static_cast<double>(nu)) {
      m.stats.reused = true;
    } else if (m.L) {
      cholmod_free_factor(&m.L, &m.cc);
    }
    m.stats.mapped_fill = m.cc.lnz;
  }
  const double c_order = static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
  if (m.stats.reused) {
    // nothing more to order
  } else if (params.ordering == FillOrdering::amd) {
    m.cc.nmethods = 1;
    m.cc.method[0].ordering = CHOLMOD_AMD;
    m.L = cholmod_analyze(A, &m.cc);
    m.cc.method[0].ordering = CHOLMOD_GIVEN;
  } else if (params.ordering == FillOrdering::geometric) {
    // adjacency without the diagonal, pore centres of the unknowns
    std::vector<int> ptr(nu + 1, 0), adj;
    adj.reserve(m.col.size());
    std::vector<Vec3> centre(nu);
    for (std::size_t i = 0; i < nu; ++i) {
      centre[i] = geo.center[static_cast<std::size_t>(m.pore_of[i])];
      for (int q = m.row_ptr[i]; q < m.row_ptr[i + 1]; ++q)
        if (m.col[static_cast<std::size_t>(q)] != static_cast<int>(i)) adj.push_back(m.col[static_cast<std::size_t>(q)]);
      ptr[i + 1] = static_cast<int>(adj.size());
    }
    std::vector<int> set(nu), order, side(nu, 0);
    order.reserve(nu);
    for (std::size_t i = 0; i < nu; ++i) set[i] = static_cast<int>(i);
    dissect(set, centre, ptr, adj, side, order);
    m.cc.nmethods = 1;
    m.cc.method[0].ordering = CHOLMOD_GIVEN;
    m.L = cholmod_analyze_p(A, order.data(), nullptr, 0, &m.cc);
  } else {
    // METIS nested dissection of the pore graph, called directly rather than through
    // CHOLMOD_METIS so that its refinement passes can be set: 1 pass instead of METIS's default
    // 10 cuts the ordering time by about a quarter with the same fill on the paper packing
    // (2.34 M vs 2.36 M entries of L; docs/pfv.md). METIS is deterministic for a fixed seed.
    std::vector<int> perm;
    try {
      perm = metis_order(pore_graph(), 1);
    } catch (...) {
      cholmod_free_sparse(&A, &m.cc);
      throw;
    }
    m.cc.nmethods = 1;
    m.cc.method[0].ordering = CHOLMOD_GIVEN;
    m.L = cholmod_analyze_p(A, perm.data(), nullptr, 0, &m.cc);
  }
  m.analyse_cpu_s = static_cast<double>(std::clock()) / CLOCKS_PER_SEC - c0;
  m.stats.fresh_cpu_s = static_cast<double>(std::clock()) / CLOCKS_PER_SEC - c_order;
  m.flops = m.cc.fl;
  if (!m.L) { cholmod_free_sparse(&A, &m.cc); throw std::runtime_error("pfv: CHOLMOD analyse failed"); }
  m.stats.fill = m.cc.lnz;
  if (!m.stats.reused) m.fresh_fill = m.cc.lnz / static_cast<double>(nu);
  if (!restored.empty()) {
    const auto* perm = static_cast<const int*>(m.L->Perm);
    if (!std::equal(restored.begin(), restored.end(), perm)) {
      cholmod_free_sparse(&A, &m.cc);
      throw std::runtime_error("checkpoint: CHOLMOD changed the kept ordering");
    }
  }
  // FLUIDIZE_CHOLMOD_FACTORIZE=1 (benchmarks only: A/B against CHOLMOD's numeric factorization)
  static const bool cholmod_numeric = [] {
    const char* e = std::getenv("FLUIDIZE_CHOLMOD_FACTORIZE");
    return e && std::string(e) == "1";
  }();
  if (!cholmod_numeric && m.L->is_super) {
    // our supernodal numeric factorization on CHOLMOD's symbolic factor (factor.cpp): the two
    // subtree groups of the elimination tree on two threads, the same factor for 1 and 2
    cholmod_free_sparse(&A, &m.cc);
    // Single precision: the float copy is made supernode by supernode as the factorization
    // finishes each (factor.hpp, FloatCopy), and the double values are scratch from
    // factor_scratch(): CHOLMOD's factor stays symbolic. Double: the values go into CHOLMOD's.
    const bool fused = m.precision == FactorPrecision::single;
    const std::size_t nx = m.L->xsize;
    FactorScratch scratch;
    FloatCopy copy;
    double* x = nullptr;
    if (fused) {
      if (nx == 0) throw std::runtime_error("pfv: the symbolic factor has no size");
      scratch = FactorScratch::take(nx);
      x = scratch.data();
      m.factor_exp = single_exponent(m.diag);
      m.lx_f = FloatFactorSpare::take(nx);
      m.inv_diag_f.resize(nu);
      copy = FloatCopy{m.lx_f.data(), m.inv_diag_f.data(), std::ldexp(1.0, m.factor_exp)};
    } else {
      if (!cholmod_change_factor(CHOLMOD_REAL, true, true, true, true, m.L, &m.cc) || !m.L->x)
        throw std::runtime_error("pfv: CHOLMOD could not allocate the factor");
      x = static_cast<double*>(m.L->x);
    }
    SupernodalPattern pat;
    pat.n = static_cast<int>(nu);
    pat.nsuper = static_cast<int>(m.L->nsuper);
    pat.super = static_cast<const int*>(m.L->super);
    pat.pi = static_cast<const int*>(m.L->pi);
    pat.px = static_cast<const int*>(m.L->px);
    pat.s_rows = static_cast<const int*>(m.L->s);
    pat.perm = static_cast<const int*>(m.L->Perm);
    const SymmetricCsr csr{m.row_ptr.data(), m.col.data(), m.val.data()};
    const int bad = factorize_supernodal(pat, csr, split_tree(pat), factor_threads > 0 ? factor_threads : m.threads,
                                         x, fused ? &copy : nullptr);
    FactorScratch::give(std::move(scratch));
    if (bad >= 0) throw std::runtime_error("pfv: factorization failed (matrix not positive definite)");
    m.L->minor = nu;
  } else {
    cholmod_factorize(A, m.L, &m.cc);
    cholmod_free_sparse(&A, &m.cc);
    if (m.cc.status != CHOLMOD_OK)
      throw std::runtime_error("pfv: CHOLMOD factorization failed (matrix not positive definite)");
  }
  {
    const auto* perm = static_cast<const int*>(m.L->Perm);
    m.pore_perm.resize(nu);
    for (std::size_t k = 0; k < nu; ++k) m.pore_perm[k] = m.pore_of[static_cast<std::size_t>(perm[k])];
    m.pos_of_pore.assign(m.unknown.size(), -1);
    for (std::size_t k = 0; k < nu; ++k) m.pos_of_pore[static_cast<std::size_t>(m.pore_perm[k])] = static_cast<int>(k);
    m.last_rank.clear();
    m.last_parent.clear();
    if (params.ordering_reuse > 0.0 && m.L->is_super) {
      std::vector<PoreIndex::Key> keys(nu);
      for (std::size_t k = 0; k < nu; ++k) keys[k] = key_of(static_cast<std::size_t>(perm[k]));
      m.last_rank.build(keys);
      // column parents: the next column inside a supernode; after its last column, the first
      // row below the supernode's diagonal block
      const auto* su = static_cast<const int*>(m.L->super);
      const auto* lpi = static_cast<const int*>(m.L->pi);
      const auto* ls = static_cast<const int*>(m.L->s);
      m.last_parent.assign(nu, -1);
      for (std::size_t sn = 0; sn < m.L->nsuper; ++sn) {
        const int f = su[sn], l = su[sn + 1], ncol = l - f;
        for (int c = f; c + 1 < l; ++c) m.last_parent[static_cast<std::size_t>(c)] = c + 1;
        if (lpi[sn] + ncol < lpi[sn + 1]) m.last_parent[static_cast<std::size_t>(l - 1)] = ls[lpi[sn] + ncol];
      }
    }
  }
  if (!m.L->is_super)
    throw std::runtime_error("pfv: CHOLMOD returned a simplicial factor (supernodal expected)");
  const auto* pi = static_cast<const int*>(m.L->pi);
  if (m.L->x) {  // the double factor (not the fused float copy): its reciprocal diagonal
    const auto* su = static_cast<const int*>(m.L->super);
    const auto* lpx = static_cast<const int*>(m.L->px);
    const auto* lx = static_cast<const double*>(m.L->x);
    m.inv_diag.assign(nu, 0.0);
    for (std::size_t sn = 0; sn < m.L->nsuper; ++sn) {
      const int nrow = pi[sn + 1] - pi[sn];
      for (int j = 0; j < su[sn + 1] - su[sn]; ++j)
        m.inv_diag[static_cast<std::size_t>(su[sn] + j)] =
            1.0 / lx[static_cast<std::size_t>(lpx[sn]) + static_cast<std::size_t>(j) * static_cast<std::size_t>(nrow + 1)];
    }
  }
  m.schedule();
  if (m.precision == FactorPrecision::single) m.make_single_copy();
}

namespace {

/// Forward solve with the dense lower triangle of columns [j0, j1) (column-major, leading
/// dimension `ld`; `y` and `dk` indexed like the columns), four columns at a time: their 4x4
/// diagonal block in order, then one pass over the triangle's rows below it, up to row j1.
template <typename T>
[[gnu::always_inline]] inline void triangle_forward(const T* blk, int ld, const T* dk, T* y,
                                                    int j0, int j1) {
  int jt = j0;
  for (; jt + 4 <= j1; jt += 4) {
    const T* c0 = blk + static_cast<std::ptrdiff_t>(jt) * ld;
    const T* c1 = c0 + ld;
    const T* c2 = c1 + ld;
    const T* c3 = c2 + ld;
    const T y0 = y[jt] * dk[jt];
    const T y1 = (y[jt + 1] - c0[jt + 1] * y0) * dk[jt + 1];
    const T y2 = (y[jt + 2] - c0[jt + 2] * y0 - c1[jt + 2] * y1) * dk[jt + 2];
    const T y3 = (y[jt + 3] - c0[jt + 3] * y0 - c1[jt + 3] * y1 - c2[jt + 3] * y2) * dk[jt + 3];
    y[jt] = y0;
    y[jt + 1] = y1;
    y[jt + 2] = y2;
    y[jt + 3] = y3;
#pragma omp simd
    for (int i = jt + 4; i < j1; ++i) y[i] -= c0[i] * y0 + c1[i] * y1 + c2[i] * y2 + c3[i] * y3;
  }
  for (; jt < j1; ++jt) {
    const T* colj = blk + static_cast<std::ptrdiff_t>(jt) * ld;
    const T yj = y[jt] * dk[jt];
    y[jt] = yj;
    for (int i = jt + 1; i < j1; ++i) y[i] -= colj[i] * yj;
  }
}

/// s[j] = sum over i in [lo, hi) of base[j ld + i] v[i], for j in [j0, j1), four columns per pass.
template <typename T>
[[gnu::always_inline]] inline void column_dots(const T* base, int ld, const T* v, int j0, int j1,
                                               int lo, int hi, T* s) {
  int j = j0;
  for (; j + 4 <= j1; j += 4) {
    const T* c0 = base + static_cast<std::ptrdiff_t>(j) * ld;
    const T* c1 = c0 + ld;
    const T* c2 = c1 + ld;
    const T* c3 = c2 + ld;
    T s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
#pragma omp simd reduction(+ : s0, s1, s2, s3)
    for (int i = lo; i < hi; ++i) {
      const T w = v[i];
      s0 += c0[i] * w;
      s1 += c1[i] * w;
      s2 += c2[i] * w;
      s3 += c3[i] * w;
    }
    s[j] = s0;
    s[j + 1] = s1;
    s[j + 2] = s2;
    s[j + 3] = s3;
  }
  for (; j < j1; ++j) {
    const T* c0 = base + static_cast<std::ptrdiff_t>(j) * ld;
    T s0 = 0.0;
#pragma omp simd reduction(+ : s0)
    for (int i = lo; i < hi; ++i) s0 += c0[i] * v[i];
    s[j] = s0;
  }
}

/// Backward (transposed) solve with the same triangle, blocks of four columns from the last; the
/// rows below j1 enter as s(j) = sa[j], or sa[j] + sb[j] when `sb` is given (two partial sums).
template <typename T>
[[gnu::always_inline]] inline void triangle_backward(const T* blk, int ld, const T* dk, T* y,
                                                     int j0, int j1, const T* sa, const T* sb) {
  auto below = [&](int j) { return sb != nullptr ? sa[j] + sb[j] : sa[j]; };
  int jt = j1;
  for (; jt - 4 >= j0; jt -= 4) {
    const int b = jt - 4;
    const T* c0 = blk + static_cast<std::ptrdiff_t>(b) * ld;
    const T* c1 = c0 + ld;
    const T* c2 = c1 + ld;
    T in[4];  // the block's rows below these four columns, already solved
    column_dots(c0, ld, y, 0, 4, jt, j1, in);
    const T s0 = in[0] + below(b), s1 = in[1] + below(b + 1), s2 = in[2] + below(b + 2),
                 s3 = in[3] + below(b + 3);
    const T y3 = (y[b + 3] - s3) * dk[b + 3];
    const T y2 = (y[b + 2] - s2 - c2[b + 3] * y3) * dk[b + 2];
    const T y1 = (y[b + 1] - s1 - c1[b + 2] * y2 - c1[b + 3] * y3) * dk[b + 1];
    const T y0 = (y[b] - s0 - c0[b + 1] * y1 - c0[b + 2] * y2 - c0[b + 3] * y3) * dk[b];
    y[b] = y0;
    y[b + 1] = y1;
    y[b + 2] = y2;
    y[b + 3] = y3;
  }
  for (int jj = jt; jj-- > j0;) {
    const T* colj = blk + static_cast<std::ptrdiff_t>(jj) * ld;
    T sum = below(jj);
    for (int i = jj + 1; i < j1; ++i) sum += colj[i] * y[i];
    y[jj] = (y[jj] - sum) * dk[jj];
  }
}

/// Forward substitution L y = y over the supernodes [begin, end) of CHOLMOD's supernodal factor
/// P A P^T = L L^T, in the factor's (permuted) order: per supernode the dense diagonal triangle,
/// then the rows below it as one column-major block. Updates of rows >= `split` are added to
/// `acc` (indexed from `split`) instead of y, and those of rows in [chain_lo, chain_lo + chain_len)
/// to acc[top_rows + row - chain_lo], so that two independent subtrees can run at once.
/// `work` is scratch of the largest supernode's row count. Every dense product goes four columns
/// per pass over the rows, in loops the compiler vectorizes, instead of one BLAS call (dtrsv +
/// dgemv) per supernode as in cholmod_solve2: 2x faster on the paper packing (docs/pfv.md).
template <typename T>
[[gnu::always_inline]] inline void forward_impl(const cholmod_factor& f, const T* lx, const T* inv_diag,
                                             std::size_t begin, std::size_t end, int split, T* y, T* acc,
                                             T* work, int chain_lo, int chain_len, int top_rows) {
  const auto* super = static_cast<const int*>(f.super);
  const auto* pi = static_cast<const int*>(f.pi);
  const auto* px = static_cast<const int*>(f.px);
  const auto* ls = static_cast<const int*>(f.s);
  for (std::size_t sn = begin; sn < end; ++sn) {
    const int k1 = super[sn];
    const int ncol = super[sn + 1] - k1;
    const int nrow = pi[sn + 1] - pi[sn];
    const int nbelow = nrow - ncol;
    const int* rows = ls + pi[sn] + ncol;
    const T* blk = lx + px[sn];
    T* yk = y + k1;
    const T* dk = inv_diag + k1;
    triangle_forward(blk, nrow, dk, yk, 0, ncol);
    if (nbelow == 0) continue;
    // rows below: work = B yk, the first columns assigned (no separate zeroing pass)
    int j = 0;
    if (ncol >= 4) {
      const T* c0 = blk + ncol;
      const T* c1 = c0 + nrow;
      const T* c2 = c1 + nrow;
      const T* c3 = c2 + nrow;
      const T y0 = yk[0], y1 = yk[1], y2 = yk[2], y3 = yk[3];
#pragma omp simd
      for (int i = 0; i < nbelow; ++i) work[i] = c0[i] * y0 + c1[i] * y1 + c2[i] * y2 + c3[i] * y3;
      j = 4;
    } else {
      const T* c0 = blk + ncol;
      const T y0 = yk[0];
#pragma omp simd
      for (int i = 0; i < nbelow; ++i) work[i] = c0[i] * y0;
      j = 1;
    }
    for (; j + 4 <= ncol; j += 4) {
      const T* c0 = blk + static_cast<std::ptrdiff_t>(j) * nrow + ncol;
      const T* c1 = c0 + nrow;
      const T* c2 = c1 + nrow;
      const T* c3 = c2 + nrow;
      const T y0 = yk[j], y1 = yk[j + 1], y2 = yk[j + 2], y3 = yk[j + 3];
#pragma omp simd
      for (int i = 0; i < nbelow; ++i) work[i] += c0[i] * y0 + c1[i] * y1 + c2[i] * y2 + c3[i] * y3;
    }
    for (; j < ncol; ++j) {
      const T* c0 = blk + static_cast<std::ptrdiff_t>(j) * nrow + ncol;
      const T y0 = yk[j];
#pragma omp simd
      for (int i = 0; i < nbelow; ++i) work[i] += c0[i] * y0;
    }
    for (int i = 0; i < nbelow; ++i) {
      const int r = rows[i];
      if (r >= split) acc[r - split] += work[i];
      else if (static_cast<unsigned>(r - chain_lo) < static_cast<unsigned>(chain_len))
        acc[top_rows + (r - chain_lo)] += work[i];
      else y[r] -= work[i];
    }
  }
}

/// Backward substitution L^T y = y over the supernodes [begin, end), in reverse order; reads the
/// rows of later supernodes (already solved). `work` and `dots`: scratch as above. Each solved
/// unknown k is also written to p[pore_of_k[k]].
template <typename T>
[[gnu::always_inline]] inline void backward_impl(const cholmod_factor& f, const T* lx, const T* inv_diag,
                                              std::size_t begin, std::size_t end, T* y, T* work, T* dots,
                                              const int* pore_of_k, double* p) {
  const auto* super = static_cast<const int*>(f.super);
  const auto* pi = static_cast<const int*>(f.pi);
  const auto* px = static_cast<const int*>(f.px);
  const auto* ls = static_cast<const int*>(f.s);
  // The supernodes are visited from the last to the first, but each is read upwards, a pattern
  // the hardware prefetcher does not follow from one small supernode to the next: keep the
  // 16 KB below the current block prefetched (paper packing, bench pfv: 2.23 -> 2.09 ms on one
  // thread, 0.95 -> 0.90 ms on two).
  constexpr std::ptrdiff_t kAhead = 16384;
  const char* const first = reinterpret_cast<const char*>(lx + px[begin]);
  const char* fetched = reinterpret_cast<const char*>(lx + px[end]);  // lowest address fetched
  for (std::size_t sn = end; sn-- > begin;) {
    const int k1 = super[sn];
    const int ncol = super[sn + 1] - k1;
    const int nrow = pi[sn + 1] - pi[sn];
    const int nbelow = nrow - ncol;
    const int* rows = ls + pi[sn] + ncol;
    const T* blk = lx + px[sn];
    {
      const char* here = reinterpret_cast<const char*>(blk);
      const char* target = here - first > kAhead ? here - kAhead : first;
      if (fetched > here) fetched = here;
      for (; fetched > target; fetched -= 64) __builtin_prefetch(fetched - 64, 0, 2);
    }
    T* yk = y + k1;
    const T* dk = inv_diag + k1;
    for (int i = 0; i < nbelow; ++i) work[i] = y[rows[i]];
    column_dots(blk + ncol, nrow, work, 0, ncol, 0, nbelow, dots);  // the rows below, solved
    triangle_backward(blk, nrow, dk, yk, 0, ncol, dots, static_cast<const T*>(nullptr));
    // this supernode's unknowns are final: hand them to their pores while they are in cache
    if (p != nullptr)
      for (int c = 0; c < ncol; ++c) p[pore_of_k[k1 + c]] = yk[c];
  }
}

// The dense root (the top separator when it is one supernode with no rows below it): its lower
// triangle, column-major with leading dimension `ld`, in column blocks, the rows below each block
// in two halves. `y` and `dk` start at the root's first unknown.

/// Forward, diagonal block [j0, j1) (the rows below it get the same updates, in the same order,
/// from root_update_rows).
template <typename T>
[[gnu::always_inline]] inline void root_diag_forward_impl(const T* blk, int ld, const T* dk, T* y, int j0, int j1) {
  triangle_forward(blk, ld, dk, y, j0, j1);
}

/// Forward: rows [lo, hi) (below the block) minus the block's columns [j0, j1) times their solved
/// unknowns, four columns per pass.
template <typename T>
[[gnu::always_inline]] inline void root_update_rows_impl(const T* blk, int ld, T* y, int j0, int j1, int lo, int hi) {
  int jt = j0;
  for (; jt + 4 <= j1; jt += 4) {
    const T* c0 = blk + static_cast<std::ptrdiff_t>(jt) * ld;
    const T* c1 = c0 + ld;
    const T* c2 = c1 + ld;
    const T* c3 = c2 + ld;
    const T y0 = y[jt], y1 = y[jt + 1], y2 = y[jt + 2], y3 = y[jt + 3];
#pragma omp simd
    for (int i = lo; i < hi; ++i) y[i] -= c0[i] * y0 + c1[i] * y1 + c2[i] * y2 + c3[i] * y3;
  }
  for (; jt < j1; ++jt) {
    const T* c0 = blk + static_cast<std::ptrdiff_t>(jt) * ld;
    const T y0 = y[jt];
#pragma omp simd
    for (int i = lo; i < hi; ++i) y[i] -= c0[i] * y0;
  }
}

/// Backward: s[j] = sum over rows [lo, hi) of L(i, j) y(i), for the block's columns [j0, j1).
template <typename T>
[[gnu::always_inline]] inline void root_partial_dots_impl(const T* blk, int ld, const T* y, int j0, int j1, int lo, int hi,
                       T* s) {
  column_dots(blk, ld, y, j0, j1, lo, hi, s);
}

/// Backward, diagonal block [j0, j1), with the rows below it as the two partial sums sa + sb.
template <typename T>
[[gnu::always_inline]] inline void root_diag_backward_impl(const T* blk, int ld, const T* dk, T* y, int j0, int j1,
                        const T* sa, const T* sb) {
  triangle_backward(blk, ld, dk, y, j0, j1, sa, sb);
}


// The kernels above for the double factor (the reference) and for its single-precision copy
// (the preconditioner of the mixed solve): one AVX2 clone of each, chosen at load time.
#define FLUIDIZE_KERNELS(T)                                                                              \
  __attribute__((target_clones("default", "arch=x86-64-v3"))) void forward_supernodes(                 \
      const cholmod_factor& f, const T* lx, const T* inv_diag, std::size_t begin, std::size_t end,     \
      int split, T* y, T* acc, T* work, int chain_lo, int chain_len, int top_rows) {                    \
    forward_impl(f, lx, inv_diag, begin, end, split, y, acc, work, chain_lo, chain_len, top_rows);      \
  }                                                                                                     \
  __attribute__((target_clones("default", "arch=x86-64-v3"))) void backward_supernodes(                \
      const cholmod_factor& f, const T* lx, const T* inv_diag, std::size_t begin, std::size_t end,     \
      T* y, T* work, T* dots, const int* pore_of_k, double* p) {                                        \
    backward_impl(f, lx, inv_diag, begin, end, y, work, dots, pore_of_k, p);                            \
  }                                                                                                     \
  __attribute__((target_clones("default", "arch=x86-64-v3"))) void root_diag_forward(                  \
      const T* blk, int ld, const T* dk, T* y, int j0, int j1) {                                        \
    root_diag_forward_impl(blk, ld, dk, y, j0, j1);                                                     \
  }                                                                                                     \
  __attribute__((target_clones("default", "arch=x86-64-v3"))) void root_update_rows(                   \
      const T* blk, int ld, T* y, int j0, int j1, int lo, int hi) {                                     \
    root_update_rows_impl(blk, ld, y, j0, j1, lo, hi);                                                  \
  }                                                                                                     \
  __attribute__((target_clones("default", "arch=x86-64-v3"))) void root_partial_dots(                  \
      const T* blk, int ld, const T* y, int j0, int j1, int lo, int hi, T* s) {                         \
    root_partial_dots_impl(blk, ld, y, j0, j1, lo, hi, s);                                              \
  }                                                                                                     \
  __attribute__((target_clones("default", "arch=x86-64-v3"))) void root_diag_backward(                 \
      const T* blk, int ld, const T* dk, T* y, int j0, int j1, const T* sa, const T* sb) {              \
    root_diag_backward_impl(blk, ld, dk, y, j0, j1, sa, sb);                                            \
  }
FLUIDIZE_KERNELS(double)
FLUIDIZE_KERNELS(float)
#undef FLUIDIZE_KERNELS

}  // namespace

// The supernodes come in postorder (CHOLMOD postorders the elimination tree), so every subtree
// is a contiguous range. From the root, follow single children down to the first supernode with
// several children: that chain is the top, [top_begin, nsuper); the subtrees of its lowest node's
// children (the kids) tile [0, top_begin). A forest (several roots) has an empty top and its
// trees are the kids. The kids are dealt to two thread labels, or, when that balances their
// cost (own[]: entries and rows) better, the largest kid is opened: its own chain (the shared
// chain) and the subtrees below it are dealt instead, the chain to the label for which both
// labels finish earliest (it waits, forward, for the other label's subtrees below it; backward,
// that label's subtrees below it wait for it). On the paper packing the kids hold 1.53 M, 0.68 M
// and 0.62 M stored entries: dealt whole, one label gets 1.53 M and the other 1.30 M.
void PressureSolver::Impl::schedule() {
  const auto ns = static_cast<std::size_t>(L->nsuper);
  const auto* super = static_cast<const int*>(L->super);
  const auto* pi = static_cast<const int*>(L->pi);
  const auto* ls = static_cast<const int*>(L->s);
  const std::size_t n = pore_of.size();
  std::vector<int> col_super(n), parent(ns, -1), nchild(ns, 0), first(ns);
  std::vector<double> subtree(ns, 0.0), own(ns, 0.0);
  for (std::size_t sn = 0; sn < ns; ++sn)
    for (int k = super[sn]; k < super[sn + 1]; ++k) col_super[static_cast<std::size_t>(k)] = static_cast<int>(sn);
  for (std::size_t sn = 0; sn < ns; ++sn) {
    const int ncol = super[sn + 1] - super[sn];
    const int nrow = pi[sn + 1] - pi[sn];
    if (nrow > ncol) parent[sn] = col_super[static_cast<std::size_t>(ls[pi[sn] + ncol])];
    first[sn] = static_cast<int>(sn);
    // the cost of a supernode in both passes: the entries it uses (its block less the unused
    // upper triangle of its diagonal block) and kRowCost per row (the gather or scatter of its
    // rows and the loops' set-up). Thread CPU time per task on the paper packing (bench pfv, load
    // 7): the subtrees 0.17-0.18 us per thousand stored entries, the shared chain (one supernode
    // of 241 columns and 689 rows) 0.086; dealt by stored entries the labels were 12-14 % apart
    // in thread CPU time per pass, with this cost 1-9 %.
    const double used = static_cast<double>(ncol) * nrow - 0.5 * static_cast<double>(ncol) * (ncol - 1);
    own[sn] = used + kRowCost * nrow;
    subtree[sn] += own[sn];
  }
  for (std::size_t sn = 0; sn < ns; ++sn) {
    const int p = parent[sn];
    if (p < 0) continue;
    const auto up = static_cast<std::size_t>(p);
    if (up <= sn) throw std::logic_error("pfv: supernodes are not in postorder");
    ++nchild[up];
    subtree[up] += subtree[sn];
    first[up] = std::min(first[up], first[sn]);
  }
  // the lowest node of the single-child chain from sn down (postorder: a single child sits just
  // before its parent), and the children of a node
  auto chain_low = [&](std::size_t sn) {
    while (nchild[sn] == 1) --sn;
    return sn;
  };
  auto children = [&](std::size_t low) {
    std::vector<std::size_t> out;
    for (auto sn = static_cast<std::size_t>(first[low]); sn < low; ++sn)
      if (parent[sn] == static_cast<int>(low)) out.push_back(sn);
    return out;
  };
  std::vector<std::size_t> roots, kids;
  for (std::size_t sn = 0; sn < ns; ++sn)
    if (parent[sn] < 0) roots.push_back(sn);
  if (roots.size() == 1) {
    const std::size_t low = chain_low(roots[0]);
    top_begin = low;
    kids = children(low);
  } else {
    top_begin = ns;
    kids = roots;
  }
  // The items to deal: whole subtrees [first, c + 1) with their entries; `below`: inside the
  // opened kid (under the shared chain).
  struct Item {
    std::size_t lo, hi;
    double w;
    bool below;
  };
  // the best split of `items` into two labels, with a chain of weight cw (0: none) given to
  // label `owner`: each label's forward and backward finishing times (see above), summed over
  // both passes; exhaustive over the subsets up to 14 items (a few thousand cases), else largest
  // first to the label that would finish first
  struct Deal {
    double cost = std::numeric_limits<double>::infinity();
    std::vector<int> label;
  };
  auto deal = [&](const std::vector<Item>& items, double cw, int owner) {
    // items in postorder, as each label runs them
    auto cost_of = [&](const std::vector<int>& lab) {
      double load[2] = {0.0, 0.0};
      for (std::size_t i = 0; i < items.size(); ++i) load[lab[i]] += items[i].w;
      if (cw <= 0.0) return std::max(load[0], load[1]) * 2.0;
      const int o = owner, q = 1 - owner;
      double t = 0.0, below_done = 0.0;  // forward: label q's last subtree below the chain done
      for (std::size_t i = 0; i < items.size(); ++i) {
        if (lab[i] != q) continue;
        t += items[i].w;
        if (items[i].below) below_done = t;
      }
      const double fwd = std::max(std::max(load[o], below_done) + cw, load[q]);
      t = 0.0;  // backward: label q's subtrees below the chain after the chain
      for (std::size_t i = items.size(); i-- > 0;) {
        if (lab[i] != q) continue;
        if (items[i].below) t = std::max(t, cw);
        t += items[i].w;
      }
      const double bwd = std::max(cw + load[o], t);
      return fwd + bwd;
    };
    Deal best;
    const std::size_t m = items.size();
    if (m <= 14) {
      std::vector<int> lab(m);
      for (std::uint32_t mask = 0; mask < (1U << m); ++mask) {
        for (std::size_t i = 0; i < m; ++i) lab[i] = static_cast<int>((mask >> i) & 1U);
        const double c = cost_of(lab);
        if (c < best.cost) {
          best.cost = c;
          best.label = lab;
        }
      }
    } else {
      std::vector<std::size_t> order(m);
      for (std::size_t i = 0; i < m; ++i) order[i] = i;
      std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return items[a].w > items[b].w; });
      double load[2] = {cw > 0.0 && owner == 0 ? cw : 0.0, cw > 0.0 && owner == 1 ? cw : 0.0};
      best.label.assign(m, 0);
      for (std::size_t i : order) {
        const int g = load[0] <= load[1] ? 0 : 1;
        best.label[i] = g;
        load[g] += items[i].w;
      }
      best.cost = cost_of(best.label);
    }
    return best;
  };
  std::vector<Item> whole;
  for (std::size_t c : kids) whole.push_back({static_cast<std::size_t>(first[c]), c + 1, subtree[c], false});
  auto by_lo = [](const Item& a, const Item& b) { return a.lo < b.lo; };
  std::sort(whole.begin(), whole.end(), by_lo);
  Deal plain = deal(whole, 0.0, 0);
  // the largest kid opened (the first of the largest, for a fixed choice)
  std::vector<Item> opened;
  std::size_t chain_b = 0, chain_e = 0;
  double chain_w = 0.0;
  Deal split_deal;
  int owner = -1;
  if (!kids.empty()) {
    std::size_t big = kids[0];
    for (std::size_t c : kids)
      if (subtree[c] > subtree[big]) big = c;
    const std::size_t low = chain_low(big);
    const std::vector<std::size_t> under = children(low);
    if (!under.empty()) {
      chain_b = low;
      chain_e = big + 1;
      for (std::size_t sn = chain_b; sn < chain_e; ++sn) chain_w += own[sn];
      for (std::size_t c : kids)
        if (c != big) opened.push_back({static_cast<std::size_t>(first[c]), c + 1, subtree[c], false});
      for (std::size_t c : under) opened.push_back({static_cast<std::size_t>(first[c]), c + 1, subtree[c], true});
      std::sort(opened.begin(), opened.end(), by_lo);
      for (int o = 0; o < 2; ++o) {
        Deal d = deal(opened, chain_w, o);
        if (d.cost < split_deal.cost) {
          split_deal = std::move(d);
          owner = o;
        }
      }
    }
  }
  for (auto& l : fwd_tasks) l.clear();
  for (auto& l : bwd_tasks) l.clear();
  chain_owner = -1;
  chain_lo = chain_len = 0;
  const bool open = owner >= 0 && split_deal.cost < plain.cost;
  const std::vector<Item>& items = open ? opened : whole;
  const std::vector<int>& label = open ? split_deal.label : plain.label;
  // Forward: per label its subtrees in postorder, then (owner) the chain, after the other label's
  // subtrees below it; backward: the reverse, the other label's subtrees below the chain after the
  // chain. Serially: all the tasks in postorder (forward; backward the reverse), the chain among
  // them, which streams the factor in one direction (one thread: 1.06 -> 1.02 ms per solve on
  // the paper packing, bench pfv). The same arithmetic: a label's updates of the top rows are
  // added in its order of subtrees either way, and the chain's go to their own acc.
  std::array<std::vector<Item>, 2> mine;
  for (std::size_t i = 0; i < items.size(); ++i) mine[static_cast<std::size_t>(label[i])].push_back(items[i]);
  int below_last[2] = {0, 0};  // tasks of each label up to its last one below the chain
  for (int g = 0; g < 2; ++g) {
    auto& l = mine[static_cast<std::size_t>(g)];
    std::sort(l.begin(), l.end(), [](const Item& a, const Item& b) { return a.lo < b.lo; });
    for (std::size_t i = 0; i < l.size(); ++i) {
      fwd_tasks[static_cast<std::size_t>(g)].push_back({l[i].lo, l[i].hi, false, 0});
      if (l[i].below) below_last[g] = static_cast<int>(i) + 1;
    }
  }
  if (open) {
    chain_owner = owner;
    chain_lo = super[chain_b];
    chain_len = super[chain_e] - chain_lo;
    fwd_tasks[static_cast<std::size_t>(owner)].push_back({chain_b, chain_e, true, below_last[1 - owner]});
  }
  for (int g = 0; g < 2; ++g) {
    const auto& f = fwd_tasks[static_cast<std::size_t>(g)];
    auto& b = bwd_tasks[static_cast<std::size_t>(g)];
    b.clear();
    // the owner's chain first
    if (open && g == owner) b.push_back({chain_b, chain_e, true, 0});
    for (std::size_t i = f.size(); i-- > 0;) {
      if (f[i].chain) continue;
      Task t = f[i];
      // the other label's subtrees below the chain wait for the chain: the owner's first task
      t.need = open && g != owner && mine[static_cast<std::size_t>(g)][i].below ? 1 : 0;
      b.push_back(t);
    }
  }
  serial_fwd.clear();
  for (int g = 0; g < 2; ++g)
    for (std::size_t i = 0; i < fwd_tasks[static_cast<std::size_t>(g)].size(); ++i)
      serial_fwd.emplace_back(g, fwd_tasks[static_cast<std::size_t>(g)][i]);
  std::sort(serial_fwd.begin(), serial_fwd.end(), [](const auto& a, const auto& b) { return a.second.lo < b.second.lo; });
  std::size_t covered = 0;
  for (const auto& l : fwd_tasks)
    for (const Task& t : l) covered += t.hi - t.lo;
  if (covered != top_begin) throw std::logic_error("pfv: the tasks do not tile the elimination tree");
  if (fwd_tasks[0].size() > kMaxTasks || fwd_tasks[1].size() > kMaxTasks) {
    // more than the flags count: one label (run serially)
    for (auto& t : fwd_tasks[1]) fwd_tasks[0].push_back(t);
    std::sort(fwd_tasks[0].begin(), fwd_tasks[0].end(), [](const Task& a, const Task& b) { return a.lo < b.lo; });
    for (auto& t : fwd_tasks[0]) t.need = 0;
    fwd_tasks[1].clear();
    bwd_tasks[0].assign(fwd_tasks[0].rbegin(), fwd_tasks[0].rend());
    bwd_tasks[1].clear();
    chain_owner = -1;
    chain_lo = chain_len = 0;
    serial_fwd.clear();
    for (const Task& t : fwd_tasks[0]) serial_fwd.emplace_back(0, t);
  }
  split = top_begin < ns ? super[top_begin] : static_cast<int>(n);
  top_rows = n - static_cast<std::size_t>(split);
  // A top chain that is one supernode without rows below (the root separator; 737 columns on
  // the paper packing) is solved by column blocks (root_forward, root_backward).
  dense_root = top_begin + 1 == ns && pi[ns] - pi[ns - 1] == super[ns] - super[ns - 1] &&
               super[ns] - super[ns - 1] >= 128;
  root_fcut.clear();
  root_bcut.clear();
  if (dense_root) {
    // Per column block [j0, j1) of the root: the forward updates of rows [j1, fcut) go to label
    // 0 (which also solves the block's triangle), those of [fcut, nt) to label 1; backward, the
    // sums over rows [j1, bcut) to label 0 (with the triangle), [bcut, nt) to label 1. The cut
    // gives both about the same entries (a triangle of 64 columns is 32 rows of 64); forward it
    // is at least the end of the next block (so that label 0 can solve that block's triangle
    // without waiting for label 1) and never decreases (each row passes from label 1 to label 0
    // once).
    const int nt = static_cast<int>(top_rows);
    int last = 0;
    for (int j0 = 0; j0 < nt; j0 += kRootBlock) {
      const int j1 = std::min(nt, j0 + kRootBlock);
      const int even = std::clamp((nt + j1) / 2 - kRootBlock / 4, j1, nt);
      const int f = std::max({even, std::min(nt, j1 + kRootBlock), last});
      root_fcut.push_back(f);
      root_bcut.push_back(even);
      last = f;
    }
  }
  std::size_t max_rows = 0;
  for (std::size_t sn = 0; sn < ns; ++sn) max_rows = std::max(max_rows, static_cast<std::size_t>(pi[sn + 1] - pi[sn]));
  wd.clear();
  wf.clear();
  source_kept = start_kept = false;  // a new factor: the mixed solve keeps nothing of the last
  src_f.clear();
  ax_kept = ax_restored = false;
  ax_f.clear();
  ax_drift = abs_row = 0.0;
  row_nnz = 0;
  const auto chain_rows = static_cast<std::size_t>(chain_len);
  if (precision == FactorPrecision::single) wf.size(n, max_rows, top_rows, chain_rows, dense_root);
  else wd.size(n, max_rows, top_rows, chain_rows, dense_root);
}

template <typename Body>
void PressureSolver::Impl::run(Body&& body) {
  if (team != nullptr && team->size() >= 2 && team_ok()) {
    root_team = root_alone_left == 0;
    if (root_alone_left > 0) --root_alone_left;
    flags->root_slept.store(false, std::memory_order_relaxed);
    for (auto* lines : {&flags->fwd, &flags->root, &flags->bwd})
      for (auto& l : *lines) l.f.set(0);  // no thread waits yet: each solve's tags start afresh
    for (SpinBudget& b : flags->spin) b.team = team;
    team->run([&](int t) {
      if (t == ThreadTeam::kAlone) body(Exec{});  // a busy machine: all of it on this thread
      else if (t < 2) body(Exec{t, flags.get()});
    });
    if (flags->root_slept.load(std::memory_order_relaxed)) root_alone_left = kRootAloneSolves;
  } else {
    body(Exec{});
  }
}

// Forward: each label's tasks (its thread's on a team), then the top chain; backward: the top
// chain, then each label's tasks. On a team the labels wait for each other's tasks through the
// flags and meet after the forward tasks and after the backward ones; serially, the tasks of both
// labels run in an order that meets the same dependencies. Each label's updates of the top rows
// and of the shared chain's rows go to its acc, added in a fixed order: the same arithmetic
// whoever runs them.
template <typename T, typename Init>
void PressureSolver::Impl::substitute(const Exec& ex, std::uint32_t tag_seq, SolveWork<T>& w, const T* lx,
                                      const T* idiag, double* p, Init&& init) {
  const std::size_t n = pore_of.size();
  const auto ns = static_cast<std::size_t>(L->nsuper);
  const auto* super = static_cast<const int*>(L->super);
  T* y = w.y.data();
  const int trows = static_cast<int>(top_rows);
  auto start = [&](int g) {
    const auto ug = static_cast<std::size_t>(g);
    std::fill(w.acc[ug].begin(), w.acc[ug].end(), T(0));
    if (g == chain_owner) std::fill(w.acc_chain.begin(), w.acc_chain.end(), T(0));
    for (const Task& t : fwd_tasks[ug])
      init(static_cast<std::size_t>(super[t.lo]), static_cast<std::size_t>(super[t.hi]));
  };
  auto forward = [&](int g, const Task& t) {
    const auto ug = static_cast<std::size_t>(g);
    if (t.chain) {
      const T* other = w.acc[1 - ug].data() + top_rows;
      for (int k = 0; k < chain_len; ++k) y[chain_lo + k] -= other[k];
    }
    forward_supernodes(*L, lx, idiag, t.lo, t.hi, split, y, t.chain ? w.acc_chain.data() : w.acc[ug].data(),
                       w.work2[ug].data(), chain_lo, g == chain_owner ? 0 : chain_len, trows);
  };
  auto backward = [&](int g, const Task& t) {
    const auto ug = static_cast<std::size_t>(g);
    backward_supernodes(*L, lx, idiag, t.lo, t.hi, y, w.work2[ug].data(), w.dots2[ug].data(), pore_perm.data(), p);
  };
  auto own_list = [&](const std::array<std::vector<Task>, 2>& lists, std::array<TeamFlags::Line, 2>& fl,
                      auto&& work) {
    const auto me = static_cast<std::size_t>(ex.me);
    const auto& list = lists[me];
    for (std::size_t i = 0; i < list.size(); ++i) {
      if (list[i].need > 0) fl[1 - me].f.wait_for(Flag::tag(tag_seq, list[i].need), ex.spin());
      work(ex.me, list[i]);
      fl[me].f.set(Flag::tag(tag_seq, static_cast<int>(i) + 1));
    }
  };
  if (ex.me < 0) {
    start(0);
    start(1);
    for (const auto& [g, t] : serial_fwd) forward(g, t);
  } else {
    start(ex.me);
    own_list(fwd_tasks, ex.flags->fwd, forward);
  }
  ex.meet();
  if (dense_root && (ex.me < 0 || root_team)) {
    root_forward(ex.me, tag_seq, w, lx, idiag, init);
    root_backward(ex.me, tag_seq, w, lx, idiag, p);
    // label 1's tasks read the root's unknowns: wait for label 0's last block
    if (ex.me == 1)
      ex.flags->root[0].f.wait_for(Flag::tag(tag_seq, 2 * static_cast<int>(root_fcut.size())), ex.spin());
  } else if (dense_root) {
    if (ex.me == 0) {
      root_forward(-1, tag_seq, w, lx, idiag, init);
      root_backward(-1, tag_seq, w, lx, idiag, p);
    }
    ex.meet();
  } else if (top_begin < ns) {
    if (ex.is_master()) {
      init(static_cast<std::size_t>(split), n);
      const auto s0 = static_cast<std::size_t>(split);
      if (chain_len > 0)
        for (std::size_t k = s0; k < n; ++k) y[k] -= (w.acc[0][k - s0] + w.acc[1][k - s0]) + w.acc_chain[k - s0];
      else
        for (std::size_t k = s0; k < n; ++k) y[k] -= w.acc[0][k - s0] + w.acc[1][k - s0];
      forward_supernodes(*L, lx, idiag, top_begin, ns, static_cast<int>(n), y, static_cast<T*>(nullptr),
                         w.gather.data(), 0, 0, 0);
      backward_supernodes(*L, lx, idiag, top_begin, ns, y, w.gather.data(), w.dots.data(), pore_perm.data(), p);
    }
    ex.meet();
  }
  if (ex.me < 0) {
    for (auto it = serial_fwd.rbegin(); it != serial_fwd.rend(); ++it) backward(it->first, it->second);
  } else {
    own_list(bwd_tasks, ex.flags->bwd, backward);
  }
  ex.meet();
}

// The dense root, forward, in column blocks of kRootBlock: per block its diagonal triangle, then
// the rows below it minus the block's columns times its solved unknowns. Serially all of it; on a
// team label 0 the triangles and the rows [j1, fcut), label 1 the rows [fcut, nt), each block's
// after label 0's triangle (flag root[0] = blocks solved), label 0 a row's update after label
// 1's of the earlier blocks (flag root[1] = blocks updated). Each row gets the same updates in
// the same order (and the same row ranges) either way. The top rows' right-hand side and the
// subtrees' updates of them are put in first: label 0 those of rows [0, fcut of block 0), label
// 1 the others.
template <typename T, typename Init>
void PressureSolver::Impl::root_forward(int me, std::uint32_t tag_seq, SolveWork<T>& w, const T* lx,
                                        const T* idiag, Init&& init) {
  const auto ns = static_cast<std::size_t>(L->nsuper);
  const int nt = static_cast<int>(top_rows);
  const T* blk = lx + static_cast<const int*>(L->px)[ns - 1];
  const T* dk = idiag + split;
  T* yr = w.y.data() + split;
  const T* a0 = w.acc[0].data();
  const T* a1 = w.acc[1].data();
  const int nb = static_cast<int>(root_fcut.size());
  const T* ac = w.acc_chain.data();
  auto merge = [&](int lo, int hi) {
    init(static_cast<std::size_t>(split + lo), static_cast<std::size_t>(split + hi));
    if (chain_len > 0)
      for (int k = lo; k < hi; ++k) yr[k] -= (a0[k] + a1[k]) + ac[k];
    else
      for (int k = lo; k < hi; ++k) yr[k] -= a0[k] + a1[k];
  };
  // the three row ranges of block b below its triangle: [j1, c1) and [c1, c2) label 0's (the
  // second after label 1's updates of the earlier blocks), [c2, nt) label 1's
  auto cuts = [&](int b, int j1) {
    const int c2 = root_fcut[static_cast<std::size_t>(b)];
    const int c1 = std::clamp(b > 0 ? root_fcut[static_cast<std::size_t>(b) - 1] : c2, j1, c2);
    return std::pair<int, int>{c1, c2};
  };
  Flag* f0 = me >= 0 ? &flags->root[0].f : nullptr;
  Flag* f1 = me >= 0 ? &flags->root[1].f : nullptr;
  bool slept = false;
  if (me != 1) merge(0, root_fcut[0]);
  if (me != 0) merge(root_fcut[0], nt);
  for (int b = 0; b < nb; ++b) {
    const int j0 = b * kRootBlock, j1 = std::min(nt, j0 + kRootBlock);
    const auto [c1, c2] = cuts(b, j1);
    if (me != 1) {
      root_diag_forward(blk, nt, dk, yr, j0, j1);
      if (f0) f0->set(Flag::tag(tag_seq, b + 1));
      root_update_rows(blk, nt, yr, j0, j1, j1, c1);
      if (f1 && c1 < c2 && f1->wait_for(Flag::tag(tag_seq, b), flags->spin[0])) slept = true;
      root_update_rows(blk, nt, yr, j0, j1, c1, c2);
    }
    if (me != 0) {
      if (f0 && c2 < nt && f0->wait_for(Flag::tag(tag_seq, b + 1), flags->spin[1])) slept = true;
      root_update_rows(blk, nt, yr, j0, j1, c2, nt);
      if (f1) f1->set(Flag::tag(tag_seq, b + 1));
    }
  }
  if (slept) flags->root_slept.store(true, std::memory_order_relaxed);
}

// The dense root, backward, blocks from the last: per block the dot products of its columns with
// the rows below it as two partial sums, over [j1, bcut) and [bcut, nt), then its triangle with
// their sum. On a team label 1 the second sums (after label 0 has solved the blocks they read:
// flag root[0] = nb + blocks solved), label 0 the first and the triangle (after label 1's sum of
// that block: flag root[1] = nb + blocks summed). The same sums either way.
template <typename T>
void PressureSolver::Impl::root_backward(int me, std::uint32_t tag_seq, SolveWork<T>& w, const T* lx,
                                         const T* idiag, double* p) {
  const auto ns = static_cast<std::size_t>(L->nsuper);
  const int nt = static_cast<int>(top_rows);
  const T* blk = lx + static_cast<const int*>(L->px)[ns - 1];
  const T* dk = idiag + split;
  T* yr = w.y.data() + split;
  T* sa = w.root_part[0].data();
  T* sb = w.root_part[1].data();
  const int nb = static_cast<int>(root_bcut.size());
  Flag* f0 = me >= 0 ? &flags->root[0].f : nullptr;
  Flag* f1 = me >= 0 ? &flags->root[1].f : nullptr;
  bool slept = false;
  for (int b = nb - 1; b >= 0; --b) {
    const int j0 = b * kRootBlock, j1 = std::min(nt, j0 + kRootBlock);
    const int cut = root_bcut[static_cast<std::size_t>(b)];
    const int count = nb + (nb - b);
    if (me != 0) {
      if (f0 && cut < nt && f0->wait_for(Flag::tag(tag_seq, nb + (nb - cut / kRootBlock)), flags->spin[1])) slept = true;
      root_partial_dots(blk, nt, yr, j0, j1, cut, nt, sb);  // an empty range gives zeros
      if (f1) f1->set(Flag::tag(tag_seq, count));
    }
    if (me != 1) {
      root_partial_dots(blk, nt, yr, j0, j1, j1, cut, sa);
      if (f1 && f1->wait_for(Flag::tag(tag_seq, count), flags->spin[0])) slept = true;
      root_diag_backward(blk, nt, dk, yr, j0, j1, sa, sb);
      if (f0) f0->set(Flag::tag(tag_seq, count));
    }
  }
  if (slept) flags->root_slept.store(true, std::memory_order_relaxed);
  if (p != nullptr && me != 1)
    for (int k = 0; k < nt; ++k) p[pore_perm[static_cast<std::size_t>(split + k)]] = yr[k];
}

namespace {

/// Sum over [lo, hi) of f(k) in four interleaved partial sums added in a fixed order: the same
/// rounding for any thread count (the ranges are fixed), and four independent chains.
template <typename F>
[[gnu::always_inline]] inline double sum4(std::size_t lo, std::size_t hi, F&& f) {
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  std::size_t k = lo;
  for (; k + 4 <= hi; k += 4) {
    s0 += f(k);
    s1 += f(k + 1);
    s2 += f(k + 2);
    s3 += f(k + 3);
  }
  for (; k < hi; ++k) s0 += f(k);
  return (s0 + s1) + (s2 + s3);
}

/// sum4 of N quantities in one pass: f(k) returns the k-th term of each (and may write entry k
/// of some array: it is called once per k, in increasing k). Each sum is the one sum4 gives.
template <std::size_t N, typename F>
[[gnu::always_inline]] inline std::array<double, N> sum4n(std::size_t lo, std::size_t hi, F&& f) {
  std::array<double, N> s0{}, s1{}, s2{}, s3{};
  std::size_t k = lo;
  for (; k + 4 <= hi; k += 4) {
    const auto v0 = f(k);
    const auto v1 = f(k + 1);
    const auto v2 = f(k + 2);
    const auto v3 = f(k + 3);
    for (std::size_t i = 0; i < N; ++i) {
      s0[i] += v0[i];
      s1[i] += v1[i];
      s2[i] += v2[i];
      s3[i] += v3[i];
    }
  }
  for (; k < hi; ++k) {
    const auto v = f(k);
    for (std::size_t i = 0; i < N; ++i) s0[i] += v[i];
  }
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) out[i] = (s0[i] + s1[i]) + (s2[i] + s3[i]);
  return out;
}

}  // namespace

// The single-precision copy: the factor's values times a power of two s (exact) that brings the
// largest sqrt(A_kk), a bound of every |L_ij|, near 1, rounded to float, and the reciprocal
// diagonal divided by s, so that the float range holds the factor whatever the units or
// permeability_factor; values below the smallest normal float flushed to 0, so that no subnormal
// slows the kernels. Then the double values freed (CHOLMOD keeps the factor as a symbolic supernodal one: its pattern,
// permutation and size stay), and the matrix permuted into the factor's order for the residuals.
// Our factorization makes the float copy as it goes (setup, FloatCopy in factor.hpp) and never
// fills CHOLMOD's values; CHOLMOD's numeric factorization (FLUIDIZE_CHOLMOD_FACTORIZE=1) leaves
// them in L->x, rounded here the same way.
void PressureSolver::Impl::make_single_copy() {
  const std::size_t n = pore_of.size();
  if (L->x) {
    const std::size_t nx = L->xsize;
    const auto* lx = static_cast<const double*>(L->x);
    auto to_float = [](double v) {
      return std::abs(v) < static_cast<double>(std::numeric_limits<float>::min()) ? 0.0F : static_cast<float>(v);
    };
    factor_exp = single_exponent(diag);
    // times 2^e, not std::ldexp per entry: the same correctly rounded result, but a multiply the
    // compiler vectorizes instead of a libm call (ldexp was 6 % of a remesh's CPU by perf)
    const double up = std::ldexp(1.0, factor_exp), down = std::ldexp(1.0, -factor_exp);
    lx_f.resize(nx);
    for (std::size_t k = 0; k < nx; ++k) lx_f[k] = to_float(lx[k] * up);
    inv_diag_f.resize(n);
    for (std::size_t k = 0; k < n; ++k) inv_diag_f[k] = to_float(inv_diag[k] * down);
    if (!cholmod_change_factor(CHOLMOD_PATTERN, 1, 1, 1, 1, L, &cc) || !L->is_super || L->xsize != nx)
      throw std::runtime_error("pfv: could not free the double factor values");
  }
  inv_diag = {};
  const auto* perm = static_cast<const int*>(L->Perm);
  std::vector<int> rank(n);
  for (std::size_t k = 0; k < n; ++k) rank[static_cast<std::size_t>(perm[k])] = static_cast<int>(k);
  fr_ptr.assign(n + 1, 0);
  fr_col.resize(col.size());
  fr_val.resize(col.size());
  std::size_t pos = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(perm[k]);
    for (int q = row_ptr[i]; q < row_ptr[i + 1]; ++q) {
      fr_col[pos] = rank[static_cast<std::size_t>(col[static_cast<std::size_t>(q)])];
      fr_val[pos] = val[static_cast<std::size_t>(q)];
      ++pos;
    }
    fr_ptr[k + 1] = static_cast<int>(pos);
  }
  for (auto* v : {&cg_b, &cg_x, &cg_r, &cg_z, &cg_d, &cg_q}) v->assign(n, 0.0);
}

// Conjugate gradient on P A P^T x = b in double, preconditioned by the float factor
// (M = L_f L_f^T, applied by the float back-substitution), from x0 = the pressures in p (the last
// solution; with hints.same_start, the solver's own copy of it in the factor's order, the same
// values, so that p is not gathered again), and then from A x0 as the last solve left it (ax_f,
// updated with x; see the members) instead of a new product, while the bound of its drift is
// below 0.1 of the targets. Stops when the recursive double residual r = b - A x, widened by
// that drift bound, has ||r||_2 <= solve_tol ||b||_2 and |sum_i r_i| (the global mass balance)
// <= min(solve_tol, 1e-6) max(|sum Q|, |sum dV/dt|, 1e-4 ||b||_2); b = 0 gives x = 0 at once.
// The preconditioner is applied in rounded arithmetic, so beta is the flexible (Polak-Ribiere)
// one, z_k+1 . (r_k+1 - r_k) / z_k . r_k. Every loop runs over two fixed halves of the unknowns
// and every sum adds the halves' partial sums in a fixed order. On two threads the whole solve is
// one parallel region: each thread does its half of every vector phase (the first one taken by
// whichever thread comes first, Exec::claimed_phase) and its label's tasks of the elimination
// tree in the back-substitution (substitute: flags between the tasks, the dense root on both),
// and the two meet between phases (TeamSync); both compute the same scalars from the same partial
// sums, so they take the same decisions. On one thread the same halves run one after the other: the result does not
// depend on the thread count.
void PressureSolver::Impl::mixed_solve(const std::vector<double>& source, const std::vector<double>& rate,
                                       std::vector<double>& p, SolveHints hints) {
  constexpr int kMaxIterations = 50;
  // the mass balance at most this fraction off, whatever solve_tol: the coupled loop's checks
  // (tests/coupling) allow 1e-6
  constexpr double kMassTolerance = 1e-6;
  const std::size_t n = pore_of.size();
  const int* pp = pore_perm.data();
  double* x = cg_x.data();
  double* r = cg_r.data();
  double* z = cg_z.data();
  double* d = cg_d.data();
  double* q = cg_q.data();
  float* y = wf.y.data();
  const float* lx = lx_f.data();
  const float* idiag = inv_diag_f.data();
  const int* rp = fr_ptr.data();
  const int* rc = fr_col.data();
  const double* rv = fr_val.data();
  using Pair = std::array<double, 2>;
  // partial sums of the halves: written by the thread of that half, read after the meeting
  Pair s_bb{}, s_rr{}, s_rz{}, s_zq{}, s_dq{}, s_rate{}, s_r{};
  auto range = [n](int h) {
    return std::pair<std::size_t, std::size_t>{h == 0 ? 0 : n / 2, h == 0 ? n / 2 : n};
  };
  auto sum = [](const Pair& s) { return s[0] + s[1]; };
  // z = M^-1 r: r scaled by a power of two (exact) to a norm near 1 into the float buffer (with
  // the factor's scale, L_f = 2^factor_exp L, make_single_copy, no float under- or overflows
  // whatever the units), column by column as the substitution reaches it, then
  // (L_f L_f^T)^-1 of it (the flags' tags: 1 + the iteration)
  auto precondition = [&](const Exec& ex, int it, double rr) {
    const double down = std::ldexp(1.0, -std::ilogb(std::sqrt(rr)));
    substitute(ex, 1 + static_cast<std::uint32_t>(it), wf, lx, idiag, static_cast<double*>(nullptr),
               [&](std::size_t lo, std::size_t hi) {
                 for (std::size_t k = lo; k < hi; ++k) y[k] = static_cast<float>(r[k] * down);
               });
  };
  const bool kept_start = hints.same_start && start_kept;
  const bool kept_source = hints.same_source && source_kept;
  // the carried product may serve (if its drift allows) when it belongs to this solve's start
  const bool ax_belongs = kept_start ? ax_kept : ax_restored;
  start_kept = false;  // until this solve returns
  source_kept = false;
  ax_kept = ax_restored = false;
  if (!kept_source) src_f.resize(n);
  const double* sf = src_f.data();
  if (ax_f.size() != n) ax_f.assign(n, 0.0);
  double* axf = ax_f.data();
  if (abs_row == 0.0) {
    for (std::size_t k = 0; k < n; ++k) {
      double a = 0.0;
      for (int e = rp[k]; e < rp[k + 1]; ++e) a += std::abs(rv[e]);
      abs_row = std::max(abs_row, a);
      row_nnz = std::max(row_nnz, rp[k + 1] - rp[k]);
    }
  }
  // Rounding bounds (u the unit roundoff): a computed product fl(A v) is within gamma_m |A| |v|
  // of A v (m entries per row), and || |A| v ||_2 <= rho ||v||_2 with rho = max_i sum_j |A_ij|
  // (|A| is symmetric: its 2-norm is at most its largest row sum).
  constexpr double u = std::numeric_limits<double>::epsilon() / 2;
  const double gamma = row_nnz * u / (1.0 - row_nnz * u);
  const double rho = abs_row;
  Pair s_dd{}, s_qq{}, s_aa{}, x_sq{};
  // what the master reports (the other thread of a team reaches the same values)
  enum class End { converged, zero, no_convergence, breakdown };
  std::array<Claims, 3> claims;  // the gather of x0 and (at most two) first passes
  End end = End::converged;
  double end_rr = 0.0, end_bb = 0.0, end_dq = 0.0, end_drift = 0.0;
  int end_iterations = 0;
  auto body = [&](const Exec& ex) {
    // x0: the last solution as the solver left it (cg_x, of which p is the scatter: the same
    // values), or gathered from p
    if (!kept_start)
      ex.claimed_phase([&](int h) {
        const auto [lo, hi] = range(h);
        for (std::size_t k = lo; k < hi; ++k) x[k] = p[static_cast<std::size_t>(pp[k])];
      }, claims[0]);
    // A x0 carried when it belongs to x0; else a true product (drift 0), kept for the next solve
    bool carried = ax_belongs;
    double drift = carried ? ax_drift : 0.0;
    // one pass: the sources in the factor's order and their sum per half unless kept (they change
    // with the injection only), b = Q - dV/dt, r = b - A x0 (A x0 carried, or a true product
    // kept for the next solve), and the sums of b^2, r^2, r and dV/dt, each in the four
    // interleaved partial sums of sum4 (the same values as four separate sum4 passes). From
    // x0 = 0 the product is exactly 0, so r = b, as if it were skipped.
    int passes = 0;
    auto first_pass = [&] {
      ex.claimed_phase([&](int h) {
        const auto [lo, hi] = range(h);
        const auto uh = static_cast<std::size_t>(h);
        if (!kept_source) {
          for (std::size_t k = lo; k < hi; ++k) src_f[k] = source[static_cast<std::size_t>(pp[k])];
          src_sum[uh] = sum4(lo, hi, [&](std::size_t k) { return sf[k]; });
        }
        const auto s = carried ? sum4n<4>(lo, hi, [&](std::size_t k) {
          const double rate_k = rate[static_cast<std::size_t>(pp[k])];
          const double bk = sf[k] - rate_k;
          const double rk = bk - axf[k];
          r[k] = rk;
          return std::array<double, 4>{bk * bk, rk * rk, rk, rate_k};
        }) : sum4n<4>(lo, hi, [&](std::size_t k) {
          const double rate_k = rate[static_cast<std::size_t>(pp[k])];
          const double bk = sf[k] - rate_k;
          double ax = 0.0;
          for (int e = rp[k]; e < rp[k + 1]; ++e) ax += rv[e] * x[rc[e]];
          const double rk = bk - ax;
          axf[k] = ax;
          r[k] = rk;
          return std::array<double, 4>{bk * bk, rk * rk, rk, rate_k};
        });
        s_bb[uh] = s[0];
        s_rr[uh] = s[1];
        s_r[uh] = s[2];
        s_rate[uh] = s[3];
      }, claims[static_cast<std::size_t>(1 + passes++)]);
    };
    first_pass();
    const double bb = sum(s_bb);
    if (bb == 0.0) {
      if (ex.is_master()) end = End::zero;
      return;
    }
    const double t = solve_tol * std::sqrt(bb);
    const double target2 = t * t;
    // The global mass balance: sum_i r_i = injected - outflow - sum dV/dt (the interior fluxes
    // cancel), which the 2-norm rule does not bound when the volume rates, large pore by pore,
    // nearly cancel in the sum (walled box, tol 1e-5: 8e-3 of the injected flux). So also
    // |sum_i r_i| <= min(tol, 1e-6) max(|sum Q_i|, |sum dV_i/dt|, 1e-4 ||b||_2), the last a floor
    // that the double CG always reaches.
    const double mass_target = std::min(solve_tol, kMassTolerance) *
                               std::max({std::abs(sum(src_sum)), std::abs(sum(s_rate)), 1e-4 * std::sqrt(bb)});
    // The rule on the recursive residual r, which starts from r0 = b - ax. With a carried
    // product r0 may be off the exact b - A x0 by the drift bound carried in (in the 2-norm, so
    // by sqrt(n) times it in the sum): the rule then holds for r widened by it. The updates of
    // this solve round as those of any CG do (a true product's r0 has its own rounding, gamma_m
    // |A| |x0|); they are added to the drift for the next solve. With a true product (drift 0)
    // the rule is the plain one.
    const double sqrt_n = std::sqrt(static_cast<double>(n));
    // the product is carried while its drift tightens these rules by at most 10 % (the drift
    // bound grows by the rounding of each update: a true product every few tens of solves)
    if (carried && !(drift <= 0.1 * std::min(t, mass_target / sqrt_n))) {
      carried = false;
      drift = 0.0;
      first_pass();
    }
    const double drift0 = drift;
    auto met = [&](double rr_, double sum_r) {
      if (drift0 == 0.0) return rr_ <= target2 && std::abs(sum_r) <= mass_target;
      return std::sqrt(rr_) + drift0 <= t && std::abs(sum_r) + sqrt_n * drift0 <= mass_target;
    };
    double rr = sum(s_rr);
    bool done = met(rr, sum(s_r));
    double rz_prev = 0.0, alpha_prev = 0.0;
    int it = 0;
    // converged at x0: p is already its scatter (p gathered or kept)
    while (!done) {
      if (it == kMaxIterations || !std::isfinite(rr)) {
        if (ex.is_master()) {
          end = End::no_convergence;
          end_rr = rr;
          end_bb = bb;
          end_iterations = it;
        }
        return;
      }
      // z = M^-1 r = 2^(2 factor_exp) (L_f L_f^T)^-1 r
      precondition(ex, it, rr);
      const double up = std::ldexp(1.0, std::ilogb(std::sqrt(rr)) + 2 * factor_exp);
      const bool first = it == 0;
      if (first) {
        // beta = 0, so d = z = 2^e y: d, q = A d (each d_j formed again from y_j, the same
        // value: y is not written in this pass), z . r and d . q in one pass
        ex.phase([&](int h) {
          const auto [lo, hi] = range(h);
          const auto s = sum4n<4>(lo, hi, [&](std::size_t k) {
            const double zk = static_cast<double>(y[k]) * up;
            double ad = 0.0;
            for (int e = rp[k]; e < rp[k + 1]; ++e) ad += rv[e] * (static_cast<double>(y[rc[e]]) * up);
            d[k] = zk;
            q[k] = ad;
            return std::array<double, 4>{r[k] * zk, zk * ad, zk * zk, ad * ad};
          });
          const auto uh = static_cast<std::size_t>(h);
          s_rz[uh] = s[0];
          s_dq[uh] = s[1];
          s_dd[uh] = s[2];
          s_qq[uh] = s[3];
        });
      } else {
        ex.phase([&](int h) {
          const auto [lo, hi] = range(h);
          for (std::size_t k = lo; k < hi; ++k) z[k] = static_cast<double>(y[k]) * up;
          s_rz[static_cast<std::size_t>(h)] = sum4(lo, hi, [&](std::size_t k) { return r[k] * z[k]; });
          s_zq[static_cast<std::size_t>(h)] = sum4(lo, hi, [&](std::size_t k) { return z[k] * q[k]; });
        });
      }
      const double rz = sum(s_rz);
      if (!first) {
        const double beta = -alpha_prev * sum(s_zq) / rz_prev;
        ex.phase([&](int h) {
          const auto [lo, hi] = range(h);
          for (std::size_t k = lo; k < hi; ++k) d[k] = z[k] + beta * d[k];
        });
      }
      if (!first)
        ex.phase([&](int h) {
          const auto [lo, hi] = range(h);
          for (std::size_t k = lo; k < hi; ++k) {
            double s = 0.0;
            for (int e = rp[k]; e < rp[k + 1]; ++e) s += rv[e] * d[rc[e]];
            q[k] = s;
          }
          s_dq[static_cast<std::size_t>(h)] = sum4(lo, hi, [&](std::size_t k) { return d[k] * q[k]; });
          s_dd[static_cast<std::size_t>(h)] = sum4(lo, hi, [&](std::size_t k) { return d[k] * d[k]; });
          s_qq[static_cast<std::size_t>(h)] = sum4(lo, hi, [&](std::size_t k) { return q[k] * q[k]; });
        });
      const double dq = sum(s_dq);
      if (!(dq > 0.0)) {
        if (ex.is_master()) {
          end = End::breakdown;
          end_dq = dq;
        }
        return;
      }
      const double alpha = rz / dq;
      // x and r updated (x is handed to the pores after the last iteration)
      ex.phase([&](int h) {
        const auto [lo, hi] = range(h);
        const auto s = sum4n<4>(lo, hi, [&](std::size_t k) {
          const double xk = x[k] + alpha * d[k];
          const double rk = r[k] - alpha * q[k];
          const double ak = axf[k] + alpha * q[k];
          x[k] = xk;
          r[k] = rk;
          axf[k] = ak;
          return std::array<double, 4>{rk * rk, rk, xk * xk, ak * ak};
        });
        const auto uh = static_cast<std::size_t>(h);
        s_rr[uh] = s[0];
        s_r[uh] = s[1];
        x_sq[uh] = s[2];
        s_aa[uh] = s[3];
      });
      // ax_f - A x after this update: the error of q = fl(A d) times alpha, the roundings of
      // alpha q and of the sum, and A times the rounding of x (a relative margin of 1 %
      // for the rounding of this bound itself)
      drift += 1.01 * (std::abs(alpha) * (gamma * rho * std::sqrt(sum(s_dd)) + u * std::sqrt(sum(s_qq))) +
                       u * (std::sqrt(sum(s_aa)) + rho * std::sqrt(sum(x_sq))));
      rr = sum(s_rr);
      done = met(rr, sum(s_r));
      rz_prev = rz;
      alpha_prev = alpha;
      ++it;
    }
    // p from x, each thread its half of the pores (written in pore order: a scatter from the
    // factor's order by both threads wrote into the same cache lines of p, which then moved
    // between the cores at every solve); the region's end is the meeting
    if (it > 0)
      ex.last_phase([&](int h) {
        const std::size_t np = p.size();
        const int* pos = pos_of_pore.data();
        for (std::size_t c = h == 0 ? 0 : np / 2, e = h == 0 ? np / 2 : np; c < e; ++c)
          if (pos[c] >= 0) p[c] = x[pos[c]];
      });
    if (ex.is_master()) {
      end_iterations = it;
      end_drift = drift;
    }
  };
  run(body);
  iterations = end_iterations;
  switch (end) {
    case End::zero:
      std::fill(p.begin(), p.end(), 0.0);
      std::fill(cg_x.begin(), cg_x.end(), 0.0);
      std::fill(ax_f.begin(), ax_f.end(), 0.0);
      end_drift = 0.0;
      break;
    case End::no_convergence:
      throw std::runtime_error(
          "pfv: the mixed-precision pressure solve did not converge (relative residual " +
          std::to_string(std::sqrt(end_rr / end_bb)) + " after " + std::to_string(end_iterations) +
          " iterations, fluid.solve_tolerance " + std::to_string(solve_tol) +
          "); use fluid.factor_precision = \"double\"");
    case End::breakdown:
      throw std::runtime_error("pfv: the mixed-precision pressure solve broke down (d . A d = " +
                               std::to_string(end_dq) + "); use fluid.factor_precision = \"double\"");
    case End::converged:
      for (const int c : top_pores) p[static_cast<std::size_t>(c)] = 0.0;
      break;
  }
  start_kept = source_kept = ax_kept = true;
  ax_drift = end_drift;
}

PressureSolver::Product PressureSolver::product() const {
  const Impl& m = *impl_;
  Product out;
  if (!(m.start_kept && m.ax_kept) || m.ax_f.size() != m.pore_perm.size()) return out;
  out.ax.assign(m.unknown.size(), 0.0);
  for (std::size_t k = 0; k < m.ax_f.size(); ++k) out.ax[static_cast<std::size_t>(m.pore_perm[k])] = m.ax_f[k];
  out.drift = m.ax_drift;
  return out;
}

void PressureSolver::restore_product(const Product& prod) {
  Impl& m = *impl_;
  m.ax_restored = false;
  if (prod.ax.size() != m.unknown.size() || m.pore_perm.empty() || m.precision != FactorPrecision::single ||
      m.kind != LinearSolver::cholmod)
    return;
  m.ax_f.resize(m.pore_perm.size());
  for (std::size_t k = 0; k < m.ax_f.size(); ++k) m.ax_f[k] = prod.ax[static_cast<std::size_t>(m.pore_perm[k])];
  m.ax_drift = prod.drift;
  m.ax_restored = true;
}

void PressureSolver::solve(const std::vector<double>& source, const std::vector<double>& rate,
                           std::vector<double>& p, SolveHints hints, ThreadTeam* team) {
  Impl& m = *impl_;
  m.team = m.threads > 1 ? team : nullptr;
  const std::size_t nu = m.pore_of.size();
  if (p.size() != m.unknown.size()) {
    p.assign(m.unknown.size(), 0.0);
    hints.same_start = false;
  }
  if (m.kind == LinearSolver::cholmod) {
    if (m.L == nullptr) throw std::logic_error("pfv: pressure solve without a factor (released by a remesh that failed)");
    if (m.precision == FactorPrecision::single) {
      m.mixed_solve(source, rate, p, hints);
      return;
    }
    // right-hand side gathered straight into the factor's order as the substitution reaches each
    // column, solved in place, scattered back to the pores; the p = 0 pores are set apart
    const int* pp = m.pore_perm.data();
    double* y = m.wd.y.data();
    m.iterations = 0;
    const std::uint32_t tag = 1;
    const auto* lx = static_cast<const double*>(m.L->x);
    m.run([&](const Exec& ex) {
      m.substitute(ex, tag, m.wd, lx, m.inv_diag.data(), p.data(), [&](std::size_t lo, std::size_t hi) {
        for (std::size_t k = lo; k < hi; ++k) {
          const auto c = static_cast<std::size_t>(pp[k]);
          y[k] = source[c] - rate[c];
        }
      });
    });
    for (const int c : m.top_pores) p[static_cast<std::size_t>(c)] = 0.0;
    return;
  }
  std::fill(p.begin(), p.end(), 0.0);
  // Jacobi-preconditioned CG from the last solution
  std::vector<double> b(nu), r(nu), z(nu), d(nu), q(nu);
  std::vector<double>& x = m.x_last;
  double bnorm = 0;
  for (std::size_t i = 0; i < nu; ++i) {
    const auto c = static_cast<std::size_t>(m.pore_of[i]);
    b[i] = source[c] - rate[c];
    bnorm += b[i] * b[i];
  }
  bnorm = std::sqrt(bnorm);
  auto matvec = [&](const std::vector<double>& in, std::vector<double>& out) {
    for (std::size_t i = 0; i < nu; ++i) {
      double s = 0;
      for (int k = m.row_ptr[i]; k < m.row_ptr[i + 1]; ++k)
        s += m.val[static_cast<std::size_t>(k)] * in[static_cast<std::size_t>(m.col[static_cast<std::size_t>(k)])];
      out[i] = s;
    }
  };
  matvec(x, q);
  double rz = 0, rr = 0;
  for (std::size_t i = 0; i < nu; ++i) {
    r[i] = b[i] - q[i];
    z[i] = r[i] / m.diag[i];
    d[i] = z[i];
    rz += r[i] * z[i];
    rr += r[i] * r[i];
  }
  int it = 0;
  const double target = m.tol * (bnorm > 0 ? bnorm : 1.0);
  while (std::sqrt(rr) > target && it < m.max_iter) {
    matvec(d, q);
    double dq = 0;
    for (std::size_t i = 0; i < nu; ++i) dq += d[i] * q[i];
    const double alpha = rz / dq;
    rr = 0;
    double rz_new = 0;
    for (std::size_t i = 0; i < nu; ++i) {
      x[i] += alpha * d[i];
      r[i] -= alpha * q[i];
      z[i] = r[i] / m.diag[i];
      rz_new += r[i] * z[i];
      rr += r[i] * r[i];
    }
    const double beta = rz_new / rz;
    rz = rz_new;
    for (std::size_t i = 0; i < nu; ++i) d[i] = z[i] + beta * d[i];
    ++it;
  }
  m.iterations = it;
  for (std::size_t i = 0; i < nu; ++i) p[static_cast<std::size_t>(m.pore_of[i])] = x[i];
}

}  // namespace fluidize::pfv::detail
