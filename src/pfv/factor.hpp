// Internal to the pfv module: numeric supernodal Cholesky factorization on CHOLMOD's symbolic
// supernodal factor, the two independent subtree groups of the elimination tree on two threads.
#pragma once

#include <cstddef>
#include <vector>

namespace fluidize::pfv::detail {

/// The symbolic supernodal structure (CHOLMOD's L->super, pi, px, s, Perm, n, nsuper): supernode
/// s holds columns [super[s], super[s+1]), its rows are s_rows[pi[s] .. pi[s+1]) (the first ones
/// its own columns) and its dense column-major block starts at x[px[s]] with leading dimension
/// pi[s+1] - pi[s]. perm[k] is the original index of column k.
struct SupernodalPattern {
  int n = 0;
  int nsuper = 0;
  const int* super = nullptr;
  const int* pi = nullptr;
  const int* px = nullptr;
  const int* s_rows = nullptr;
  const int* perm = nullptr;
};

/// A symmetric matrix as full CSR rows in the original order (both triangles and the diagonal;
/// a repeated entry is summed).
struct SymmetricCsr {
  const int* row_ptr = nullptr;
  const int* col = nullptr;
  const double* val = nullptr;
};

/// The split of the supernodal elimination tree: the supernodes of group 0 and of group 1 (each
/// a union of whole subtrees) and the top chain (the root and its single-child descendants),
/// which depends on both; each list in increasing order. The subtrees below the top chain are
/// dealt largest first to the lighter group by stored entries (as the back-substitution's split
/// in solver.cpp).
struct TreeSplit {
  std::vector<int> group[2];
  std::vector<int> top;
};
TreeSplit split_tree(const SupernodalPattern& p);

/// The single-precision copy made during the factorization (FactorPrecision::single): each
/// supernode's block, as soon as it is final (after its dtrsm, while it is in cache), times
/// `scale` (a power of two, so exact) and rounded to float into `x` (the layout of the double
/// factor), and 1 / (L_kk scale) into `inv_diag` (1 / L_kk, then times 1 / scale); a value below
/// the smallest normal float is flushed to 0. The same values as rounding the finished double
/// factor entry by entry.
struct FloatCopy {
  float* x = nullptr;
  float* inv_diag = nullptr;
  double scale = 1.0;
};

/// L L^T = A(perm, perm) into x (size px[nsuper], the layout above), left-looking by supernode:
/// per supernode, A's entries, minus the update of every descendant whose rows reach its columns
/// (one dsyrk + dgemm each, OpenBLAS single-threaded), then dpotrf + dtrsm. With `threads` >= 2
/// the two groups of `split` run on two threads, then the top on one. A descendant's updates of a
/// top supernode are applied in a fixed order (group 0's, then group 1's, then the top's, each in
/// the order its thread met them), so the factor is the same bit for bit for 1 and 2 threads.
/// With `copy`, also the float copy above (x is then only scratch to the caller).
/// Returns -1 on success, else the first column whose pivot was not positive.
int factorize_supernodal(const SupernodalPattern& p, const SymmetricCsr& a, const TreeSplit& split, int threads,
                         double* x, const FloatCopy* copy = nullptr);

}  // namespace fluidize::pfv::detail
