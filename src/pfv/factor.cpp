// Numeric supernodal Cholesky on CHOLMOD's symbolic factor (see factor.hpp).
#include "pfv/factor.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <cstring>
#include <stdexcept>

#include "pfv/two_way.hpp"

extern "C" {
void dsyrk_(const char* uplo, const char* trans, const int* n, const int* k, const double* alpha, const double* a,
            const int* lda, const double* beta, double* c, const int* ldc);
void dgemm_(const char* ta, const char* tb, const int* m, const int* n, const int* k, const double* alpha,
            const double* a, const int* lda, const double* b, const int* ldb, const double* beta, double* c,
            const int* ldc);
void dtrsm_(const char* side, const char* uplo, const char* ta, const char* diag, const int* m, const int* n,
            const double* alpha, const double* a, const int* lda, double* b, const int* ldb);
void dpotrf_(const char* uplo, const int* n, double* a, const int* lda, int* info);
}

namespace fluidize::pfv::detail {

namespace {

using Size = std::size_t;
inline Size us(int v) { return static_cast<Size>(v); }

std::vector<int> column_super(const SupernodalPattern& p) {
  std::vector<int> cs(us(p.n));
  for (int s = 0; s < p.nsuper; ++s)
    for (int k = p.super[s]; k < p.super[s + 1]; ++k) cs[us(k)] = s;
  return cs;
}

}  // namespace

TreeSplit split_tree(const SupernodalPattern& p) {
  const int ns = p.nsuper;
  const std::vector<int> cs = column_super(p);
  std::vector<int> parent(us(ns), -1), nchild(us(ns), 0), only_child(us(ns), -1);
  std::vector<double> subtree(us(ns), 0.0);
  for (int s = 0; s < ns; ++s) {
    const int ncol = p.super[s + 1] - p.super[s], nrow = p.pi[s + 1] - p.pi[s];
    if (nrow > ncol) parent[us(s)] = cs[us(p.s_rows[p.pi[s] + ncol])];
    subtree[us(s)] += static_cast<double>(ncol) * nrow;
  }
  // a parent's index is above its children's (its columns come later), so one pass upwards
  // sums the subtrees
  for (int s = 0; s < ns; ++s) {
    const int up = parent[us(s)];
    if (up < 0) continue;
    if (up <= s) throw std::logic_error("pfv: a supernode's parent precedes it");
    ++nchild[us(up)];
    only_child[us(up)] = s;
    subtree[us(up)] += subtree[us(s)];
  }
  std::vector<int> roots, kids;
  for (int s = 0; s < ns; ++s)
    if (parent[us(s)] < 0) roots.push_back(s);
  // which part each supernode goes to: 0, 1, or 2 (the top chain)
  std::vector<int> part(us(ns), -1);
  if (roots.size() == 1) {
    int low = roots[0];
    part[us(low)] = 2;
    while (nchild[us(low)] == 1) {
      low = only_child[us(low)];
      part[us(low)] = 2;
    }
    for (int s = 0; s < ns; ++s)
      if (parent[us(s)] == low) kids.push_back(s);
  } else {
    kids = roots;
  }
  std::stable_sort(kids.begin(), kids.end(), [&](int a, int b) { return subtree[us(a)] > subtree[us(b)]; });
  double load[2] = {0.0, 0.0};
  for (int c : kids) {
    const int g = load[0] <= load[1] ? 0 : 1;
    part[us(c)] = g;
    load[g] += subtree[us(c)];
  }
  TreeSplit out;
  for (int s = ns - 1; s >= 0; --s) {
    if (part[us(s)] < 0) part[us(s)] = part[us(parent[us(s)])];  // a descendant of a kid
    if (part[us(s)] < 0) throw std::logic_error("pfv: supernode outside the tree split");
  }
  for (int s = 0; s < ns; ++s) (part[us(s)] == 2 ? out.top : out.group[part[us(s)]]).push_back(s);
  return out;
}

int factorize_supernodal(const SupernodalPattern& p, const SymmetricCsr& a, const TreeSplit& split, int threads,
                         double* x, const FloatCopy* copy) {
  const int n = p.n, ns = p.nsuper;
  const std::vector<int> cs = column_super(p);
  std::vector<int> iperm(us(n));
  for (int k = 0; k < n; ++k) iperm[us(p.perm[k])] = k;
  // which part each supernode belongs to: 0, 1 or 2 (top)
  std::vector<unsigned char> part(us(ns), 3);
  for (int g = 0; g < 2; ++g)
    for (int s : split.group[g]) part[us(s)] = static_cast<unsigned char>(g);
  for (int s : split.top) part[us(s)] = 2;
  for (int s = 0; s < ns; ++s)
    if (part[us(s)] == 3) throw std::invalid_argument("pfv: the tree split leaves out a supernode");
  // descendants waiting to update each supernode, by the part that linked them (a group's
  // supernodes are only reached from their own group; a top one from any part)
  std::vector<std::vector<int>> pending[3];
  for (auto& v : pending) v.resize(us(ns));
  std::vector<int> next(us(ns), 0);  // each supernode's first row not yet used in an update
  // an update block has at most (rows below a descendant's columns) x (columns of its target)
  int max_below = 0, max_cols = 0;
  for (int s = 0; s < ns; ++s) {
    const int ncol = p.super[s + 1] - p.super[s];
    max_below = std::max(max_below, p.pi[s + 1] - p.pi[s] - ncol);
    max_cols = std::max(max_cols, ncol);
  }
  std::atomic<int> failed{-1};
  std::vector<int> map[2];
  std::vector<double> cbuf[2];

  auto link = [&](int s, int from, int linker) {
    // s has rows from `from` on still to apply: queue it on the supernode of that row
    next[us(s)] = from;
    const int t = cs[us(p.s_rows[from])];
    pending[linker][us(t)].push_back(s);
  };

  // s is final: its float copy (FloatCopy), the same arithmetic on either thread
  auto to_float = [&](int s, const double* ls, int nsrow, int nscol) {
    const double up = copy->scale, down = 1.0 / copy->scale;
    const double tiny = static_cast<double>(std::numeric_limits<float>::min());
    const auto len = static_cast<std::size_t>(nsrow) * static_cast<std::size_t>(nscol);
    float* xf = copy->x + p.px[s];
    for (std::size_t k = 0; k < len; ++k) {
      const double v = ls[k] * up;
      xf[k] = std::abs(v) < tiny ? 0.0F : static_cast<float>(v);
    }
    for (int j = 0; j < nscol; ++j) {
      const double v = (1.0 / ls[static_cast<std::size_t>(j) * static_cast<std::size_t>(nsrow + 1)]) * down;
      copy->inv_diag[p.super[s] + j] = std::abs(v) < tiny ? 0.0F : static_cast<float>(v);
    }
  };

  auto process = [&](int s, int w, int linker) {
    std::vector<int>& mp = map[w];
    double* c = cbuf[w].data();
    const int k1 = p.super[s], k2 = p.super[s + 1], nscol = k2 - k1;
    const int psi = p.pi[s], nsrow = p.pi[s + 1] - psi;
    double* ls = x + p.px[s];
    for (int r = 0; r < nsrow; ++r) mp[us(p.s_rows[psi + r])] = r;
    std::fill(ls, ls + static_cast<std::ptrdiff_t>(nsrow) * nscol, 0.0);
    for (int k = k1; k < k2; ++k) {
      const int j = p.perm[k];
      double* colk = ls + static_cast<std::ptrdiff_t>(k - k1) * nsrow;
      for (int q = a.row_ptr[j]; q < a.row_ptr[j + 1]; ++q) {
        const int i = iperm[us(a.col[q])];
        if (i >= k) colk[mp[us(i)]] += a.val[q];
      }
    }
    const int parts = part[us(s)] == 2 ? 3 : 1;
    for (int lp = 0; lp < parts; ++lp) {
      const std::vector<int>& list = pending[parts == 1 ? part[us(s)] : lp][us(s)];
      for (std::size_t li = 0; li < list.size(); ++li) {
        const int d = list[li];
        const int pdi = p.pi[d], pdend = p.pi[d + 1], ndrow = pdend - pdi;
        const int ndcol = p.super[d + 1] - p.super[d];
        const int pdi1 = next[us(d)];
        int pdi2 = pdi1;
        while (pdi2 < pdend && p.s_rows[pdi2] < k2) ++pdi2;
        const int ndrow1 = pdi2 - pdi1, ndrow2 = pdend - pdi1, ndrow3 = ndrow2 - ndrow1;
        const double* ld1 = x + p.px[d] + (pdi1 - pdi);
        const double one = 1.0, zero = 0.0;
        dsyrk_("L", "N", &ndrow1, &ndcol, &one, ld1, &ndrow, &zero, c, &ndrow2);
        if (ndrow3 > 0) dgemm_("N", "T", &ndrow3, &ndrow1, &ndcol, &one, ld1 + ndrow1, &ndrow, ld1, &ndrow, &zero,
                               c + ndrow1, &ndrow2);
        for (int jj = 0; jj < ndrow1; ++jj) {
          double* dst = ls + static_cast<std::ptrdiff_t>(mp[us(p.s_rows[pdi1 + jj])]) * nsrow;
          const double* src = c + static_cast<std::ptrdiff_t>(jj) * ndrow2;
          for (int ii = jj; ii < ndrow2; ++ii) dst[mp[us(p.s_rows[pdi1 + ii])]] -= src[ii];
        }
        if (pdi2 < pdend) link(d, pdi2, linker);
      }
    }
    int info = 0;
    dpotrf_("L", &nscol, ls, &nsrow, &info);
    if (info != 0) {
      int expected = -1;
      failed.compare_exchange_strong(expected, k1 + info - 1);
      return false;
    }
    if (nsrow > nscol) {
      const int m = nsrow - nscol;
      const double one = 1.0;
      dtrsm_("R", "L", "T", "N", &m, &nscol, &one, ls, &nsrow, ls + nscol, &nsrow);
      link(s, psi + nscol, linker);
    }
    if (copy) to_float(s, ls, nsrow, nscol);
    return true;
  };

  const bool two = threads >= 2 && !split.group[1].empty();
  for (int w = 0; w < 2; ++w) {
    map[w].assign(us(n), 0);
    cbuf[w].assign(static_cast<Size>(max_below) * static_cast<Size>(max_cols) + 1, 0.0);
  }
  two_way(two, [&](int g) {
    for (int s : split.group[g])
      if (failed.load(std::memory_order_relaxed) >= 0 || !process(s, g, g)) return;
  });
  if (failed.load() >= 0) return failed.load();
  for (int s : split.top)
    if (!process(s, 0, 2)) return failed.load();
  return -1;
}

}  // namespace fluidize::pfv::detail
