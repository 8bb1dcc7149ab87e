// Internal to the pfv module: the pressure system sum_j g_ij (p_i - p_j) = Q_i - dV_i/dt over the
// free pores (p = 0 in the top pores), solved by CHOLMOD (factorized once per mesh) or by a
// warm-started Jacobi-preconditioned CG.
#pragma once

#include <memory>
#include <utility>
#include <vector>

#include "pfv/types.hpp"
#include "pfv/geometry.hpp"

namespace fluidize {
class ThreadTeam;
}  // namespace fluidize

namespace fluidize::pfv::detail {

/// What the last setup did about the fill-reducing ordering (FlowParams::ordering_reuse).
struct OrderingStats {
  std::size_t unknowns = 0;
  std::size_t kept = 0;       ///< unknowns found in the last mesh (same four vertices)
  bool reused = false;        ///< the last mesh's ordering, mapped, was kept
  double mapped_fill = 0.0;   ///< entries of L with the mapped ordering (0: not tried)
  double fill = 0.0;          ///< entries of L of the factor in use
  double fresh_cpu_s = 0.0;   ///< CPU time of the fresh ordering + analysis (0 when reused)
};

/// What the caller knows of a solve's inputs, so that the mixed solve can skip a pass:
/// `same_source`: `source` equals that of the last solve of this solver; `same_start`: `p` is
/// what the last solve of this solver returned, unchanged since. Both false is always right.
struct SolveHints {
  bool same_source = false;
  bool same_start = false;
};

class PressureSolver {
 public:
  PressureSolver();
  ~PressureSolver();
  PressureSolver(PressureSolver&&) noexcept;
  PressureSolver& operator=(PressureSolver&&) noexcept;

  /// Assembles the matrix of `geo` and, for CHOLMOD, analyses and factorizes it. `previous`:
  /// the factor of the last mesh, whose ordering FlowParams::ordering_reuse maps onto this one
  /// (only read, so it may be solving on another thread meanwhile); nullptr for none. Each
  /// solver has its own cholmod_common: two solvers may be set up or solved on two threads.
  /// `factor_threads`: threads of the numeric factorization (1 or 2; 0: FlowParams::threads);
  /// the factor is the same for any count.
  void setup(const Geometry& geo, const FlowParams& params, const PressureSolver* previous,
             int factor_threads = 0);
  /// p (size = pores) from the sources and volume rates per pore; p = 0 in top pores. The
  /// iterative solves start from p. The result does not depend on `hints` (only the work does).
  /// `team`: two of its threads substitute when FlowParams::threads > 1 (else, or null, one
  /// thread); the result does not depend on it either.
  void solve(const std::vector<double>& source, const std::vector<double>& rate,
             std::vector<double>& p, SolveHints hints = {}, ThreadTeam* team = nullptr);
  /// The mixed solve's carried product A p of the last solution (per pore, 0 in the p = 0 pores)
  /// with the bound of its drift from the exact A p; `ax` empty when there is none (another
  /// solver kind, or no solve since setup or a restore).
  struct Product {
    std::vector<double> ax;
    double drift = 0.0;
  };
  [[nodiscard]] Product product() const;
  /// Puts back what product() returned, for the next solve from the pressures it belonged to (a
  /// checkpoint: the resumed run then carries the same product as the uninterrupted one). Ignored
  /// when the sizes do not fit.
  void restore_product(const Product& prod);
  [[nodiscard]] std::size_t unknowns() const;
  [[nodiscard]] int last_iterations() const;  ///< PCG iterations of the last solve (0 for CHOLMOD)
  [[nodiscard]] double factor_nnz() const;    ///< nonzeros of the Cholesky factor
  [[nodiscard]] double analyse_cpu_s() const;  ///< CPU time of the last symbolic analysis
  [[nodiscard]] double factor_flops() const;   ///< flop count of the factorization
  [[nodiscard]] const OrderingStats& ordering_stats() const;
  /// The current factor's permutation (unknown indices in elimination order) and the fill per
  /// unknown of the last fresh ordering: what the next remesh's kept ordering derives from.
  /// restore_ordering() makes the next setup() use exactly that permutation (a checkpoint's
  /// mesh rebuilt on the same positions then gets the same factor, bit for bit).
  [[nodiscard]] std::pair<std::vector<int>, double> ordering_memory() const;
  void restore_ordering(std::vector<int> perm, double fresh_fill);
  /// Frees the numeric factor (the largest part of a mesh: 1.5 GB at 100k spheres) and keeps what
  /// the next setup() maps its ordering from; solve() then throws until the next setup().
  void release_factor();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fluidize::pfv::detail
