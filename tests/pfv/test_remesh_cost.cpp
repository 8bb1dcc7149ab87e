// The remesh's numeric factorization (src/pfv/factor.cpp): our supernodal LL^T on CHOLMOD's
// symbolic factor against cholmod_factorize on the same symbolic factor, and its two-thread
// split of the elimination tree against one thread.
#include <gtest/gtest.h>

#include <cholmod.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <vector>

#include "core/rng.hpp"
#include "tests/pfv/packings.hpp"
#include "pfv/factor.hpp"
#include "pfv/flow.hpp"
#include "pfv/geometry.hpp"
#include "pfv/ordering.hpp"

namespace fluidize::pfv::detail {
namespace {

/// The pore-like test matrix: a 7-point nx*ny*nz grid graph with conductances spread over six
/// decades (log-uniform), held at p = 0 through the top layer (the diagonal keeps those
/// conductances), as full symmetric CSR rows in grid order.
struct GridMatrix {
  int n = 0;
  std::vector<int> row_ptr, col;
  std::vector<double> val;
  Graph graph;
};

GridMatrix grid_matrix(int nx, int ny, int nz, std::uint64_t seed) {
  GridMatrix g;
  g.n = nx * ny * nz;
  auto id = [&](int i, int j, int k) { return (k * ny + j) * nx + i; };
  Rng rng(seed);
  std::vector<std::vector<std::pair<int, double>>> rows(static_cast<std::size_t>(g.n));
  std::vector<double> diag(static_cast<std::size_t>(g.n), 0.0);
  auto cond = [&] { return std::pow(10.0, rng.uniform(-6.0, 0.0)); };
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int a = id(i, j, k);
        const int nb[3] = {i + 1 < nx ? id(i + 1, j, k) : -1, j + 1 < ny ? id(i, j + 1, k) : -1,
                           k + 1 < nz ? id(i, j, k + 1) : -1};
        for (int b : nb) {
          if (b < 0) continue;
          const double c = cond();
          rows[static_cast<std::size_t>(a)].emplace_back(b, -c);
          rows[static_cast<std::size_t>(b)].emplace_back(a, -c);
          diag[static_cast<std::size_t>(a)] += c;
          diag[static_cast<std::size_t>(b)] += c;
        }
        if (j == ny - 1) diag[static_cast<std::size_t>(a)] += cond();  // throat to a p = 0 pore
      }
  g.row_ptr.push_back(0);
  g.graph.ptr.push_back(0);
  for (int a = 0; a < g.n; ++a) {
    g.col.push_back(a);
    g.val.push_back(diag[static_cast<std::size_t>(a)]);
    for (const auto& [b, v] : rows[static_cast<std::size_t>(a)]) {
      g.col.push_back(b);
      g.val.push_back(v);
      g.graph.adj.push_back(b);
    }
    g.row_ptr.push_back(static_cast<int>(g.col.size()));
    g.graph.ptr.push_back(static_cast<int>(g.graph.adj.size()));
  }
  return g;
}

/// The upper triangle of the CSR rows as a CHOLMOD CSC matrix (column j: rows i <= j).
cholmod_sparse* upper(const GridMatrix& g, cholmod_common* cc) {
  std::size_t nnz = 0;
  for (int j = 0; j < g.n; ++j)
    for (int q = g.row_ptr[static_cast<std::size_t>(j)]; q < g.row_ptr[static_cast<std::size_t>(j) + 1]; ++q)
      if (g.col[static_cast<std::size_t>(q)] <= j) ++nnz;
  cholmod_sparse* A = cholmod_allocate_sparse(static_cast<std::size_t>(g.n), static_cast<std::size_t>(g.n), nnz, 1, 1, 1,
                                              CHOLMOD_REAL, cc);
  auto* Ap = static_cast<int*>(A->p);
  auto* Ai = static_cast<int*>(A->i);
  auto* Ax = static_cast<double*>(A->x);
  int pos = 0;
  for (int j = 0; j < g.n; ++j) {
    Ap[j] = pos;
    std::vector<std::pair<int, double>> e;
    for (int q = g.row_ptr[static_cast<std::size_t>(j)]; q < g.row_ptr[static_cast<std::size_t>(j) + 1]; ++q)
      if (g.col[static_cast<std::size_t>(q)] <= j) e.emplace_back(g.col[static_cast<std::size_t>(q)], g.val[static_cast<std::size_t>(q)]);
    std::sort(e.begin(), e.end());
    for (const auto& [i, v] : e) {
      Ai[pos] = i;
      Ax[pos] = v;
      ++pos;
    }
  }
  Ap[g.n] = pos;
  return A;
}

SupernodalPattern pattern_of(const cholmod_factor* L) {
  SupernodalPattern p;
  p.n = static_cast<int>(L->n);
  p.nsuper = static_cast<int>(L->nsuper);
  p.super = static_cast<const int*>(L->super);
  p.pi = static_cast<const int*>(L->pi);
  p.px = static_cast<const int*>(L->px);
  p.s_rows = static_cast<const int*>(L->s);
  p.perm = static_cast<const int*>(L->Perm);
  return p;
}

struct Cholmod {
  cholmod_common cc{};
  Cholmod() {
    cholmod_start(&cc);
    cc.supernodal = CHOLMOD_SUPERNODAL;
    cc.nmethods = 1;
    cc.method[0].ordering = CHOLMOD_GIVEN;
  }
  ~Cholmod() { cholmod_finish(&cc); }
  Cholmod(const Cholmod&) = delete;
  Cholmod& operator=(const Cholmod&) = delete;
};

TEST(PfvFactor, SupernodalFactorEqualsCholmodsAndIsTheSameOnTwoThreads) {
  const GridMatrix g = grid_matrix(20, 18, 16, 7);  // 5760 unknowns
  Cholmod ch;
  cholmod_sparse* A = upper(g, &ch.cc);
  std::vector<int> order = metis_order(g.graph);
  cholmod_factor* ref = cholmod_analyze_p(A, order.data(), nullptr, 0, &ch.cc);
  ASSERT_NE(ref, nullptr);
  ASSERT_TRUE(ref->is_super) << "CHOLMOD's analysis must be supernodal";
  ASSERT_TRUE(cholmod_factorize(A, ref, &ch.cc));
  ASSERT_EQ(ch.cc.status, CHOLMOD_OK);
  const SupernodalPattern p = pattern_of(ref);
  const TreeSplit split = split_tree(p);
  ASSERT_FALSE(split.group[0].empty());
  ASSERT_FALSE(split.group[1].empty()) << "the test matrix must split into two subtree groups";
  ASSERT_FALSE(split.top.empty());
  const SymmetricCsr csr{g.row_ptr.data(), g.col.data(), g.val.data()};
  const auto size = static_cast<std::size_t>(p.px[p.nsuper]);
  std::vector<double> one(size, -1.0), two(size, -2.0);
  ASSERT_EQ(factorize_supernodal(p, csr, split, 1, one.data()), -1);
  ASSERT_EQ(factorize_supernodal(p, csr, split, 2, two.data()), -1);
  EXPECT_EQ(std::memcmp(one.data(), two.data(), size * sizeof(double)), 0)
      << "the factor on two threads must equal the one-thread factor bit for bit";
  const auto* x = static_cast<const double*>(ref->x);
  double err = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < size; ++k) {
    err = std::max(err, std::abs(one[k] - x[k]));
    scale = std::max(scale, std::abs(x[k]));
  }
  {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", err / scale);
    RecordProperty("relative_difference", buf);
  }
  EXPECT_LE(err, 1e-12 * scale) << "max |L_ours - L_cholmod| <= 1e-12 max |L_cholmod| over all "
                                << size << " stored entries (same symbolic factor)";
  cholmod_free_factor(&ref, &ch.cc);
  cholmod_free_sparse(&A, &ch.cc);
}

TEST(PfvFactor, FusedFloatCopyEqualsTheRoundedDoubleFactor) {
  // The float copy made supernode by supernode during the factorization (FloatCopy) must be the
  // double factor rounded entry by entry afterwards, float(2^e L_ij) and float(2^-e / L_kk) with
  // |v| < FLT_MIN flushed to 0 (what the solver did before, make_single_copy), on 1 and 2
  // threads; and the double values beside it the same as without the copy.
  const GridMatrix g = grid_matrix(20, 18, 16, 11);
  Cholmod ch;
  cholmod_sparse* A = upper(g, &ch.cc);
  std::vector<int> order = metis_order(g.graph);
  cholmod_factor* L = cholmod_analyze_p(A, order.data(), nullptr, 0, &ch.cc);
  ASSERT_NE(L, nullptr);
  const SupernodalPattern p = pattern_of(L);
  const TreeSplit split = split_tree(p);
  const SymmetricCsr csr{g.row_ptr.data(), g.col.data(), g.val.data()};
  const auto size = static_cast<std::size_t>(p.px[p.nsuper]);
  const auto n = static_cast<std::size_t>(p.n);
  std::vector<double> plain(size);
  ASSERT_EQ(factorize_supernodal(p, csr, split, 1, plain.data()), -1);
  const int e = 7;  // the scale 2^e (a power of two, as the solver's)
  const double up = std::ldexp(1.0, e), down = std::ldexp(1.0, -e);
  auto to_float = [](double v) {
    return std::abs(v) < static_cast<double>(std::numeric_limits<float>::min()) ? 0.0F : static_cast<float>(v);
  };
  std::vector<float> want_x(size), want_d(n);
  for (std::size_t k = 0; k < size; ++k) want_x[k] = to_float(plain[k] * up);
  for (int s = 0; s < p.nsuper; ++s) {
    const int nrow = p.pi[s + 1] - p.pi[s];
    for (int j = 0; j < p.super[s + 1] - p.super[s]; ++j)
      want_d[static_cast<std::size_t>(p.super[s] + j)] =
          to_float((1.0 / plain[static_cast<std::size_t>(p.px[s]) + static_cast<std::size_t>(j) * static_cast<std::size_t>(nrow + 1)]) * down);
  }
  for (int threads : {1, 2}) {
    std::vector<double> x(size, -3.0);
    std::vector<float> xf(size, -4.0F), df(n, -5.0F);
    const FloatCopy copy{xf.data(), df.data(), up};
    ASSERT_EQ(factorize_supernodal(p, csr, split, threads, x.data(), &copy), -1);
    EXPECT_EQ(std::memcmp(x.data(), plain.data(), size * sizeof(double)), 0)
        << "threads " << threads << ": the double values with the float copy must equal those without, bit for bit";
    EXPECT_EQ(std::memcmp(xf.data(), want_x.data(), size * sizeof(float)), 0)
        << "threads " << threads << ": xf[k] must be float(2^e L[k]) (|v| < FLT_MIN -> 0) for all " << size << " entries";
    EXPECT_EQ(std::memcmp(df.data(), want_d.data(), n * sizeof(float)), 0)
        << "threads " << threads << ": inv_diag[k] must be float(2^-e / L_kk) for all " << n << " columns";
  }
  cholmod_free_factor(&L, &ch.cc);
  cholmod_free_sparse(&A, &ch.cc);
}

TEST(PfvFactor, Atan2BatchMatchesStd) {
  // The geometry's batched arc tangent (geometry.cpp, atan2_batch) against std::atan2: within
  // 2 ulp of it over all four quadrants and magnitudes 1e-30..1e30 (|r - r_std| <= 2 ulp(r_std)),
  // and exact at the axes.
  Rng rng(5);
  const std::size_t n = 200000;
  std::vector<double> y(n), x(n), out(n);
  for (std::size_t i = 0; i < n; ++i) {
    y[i] = rng.uniform(-1.0, 1.0) * std::pow(10.0, i % 3 == 0 ? rng.uniform(-30.0, 30.0) : 0.0);
    x[i] = rng.uniform(-1.0, 1.0) * std::pow(10.0, i % 5 == 0 ? rng.uniform(-30.0, 30.0) : 0.0);
  }
  atan2_batch(y.data(), x.data(), out.data(), n);
  double worst = 0.0;
  std::size_t at = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = std::atan2(y[i], x[i]);
    const double ulp = std::nextafter(std::abs(r), INFINITY) - std::abs(r);
    const double e = std::abs(out[i] - r) / ulp;
    if (e > worst) { worst = e; at = i; }
  }
  EXPECT_LE(worst, 2.0) << "|atan2_batch - std::atan2| <= 2 ulp; worst at y = " << y[at] << ", x = " << x[at]
                        << ": " << out[at] << " vs " << std::atan2(y[at], x[at]);
  const double ys[] = {0.0, 0.0, 1.0, -1.0, 1.0, 1.0, 0.0};
  const double xs[] = {1.0, -1.0, 0.0, 0.0, 1.0, -1.0, 0.0};
  double axes[7];
  atan2_batch(ys, xs, axes, 7);
  for (int i = 0; i < 7; ++i)
    EXPECT_EQ(axes[i], std::atan2(ys[i], xs[i])) << "atan2(" << ys[i] << ", " << xs[i] << ") must be exact (0, pi, +-pi/2, pi/4, 3pi/4, 0)";
}

TEST(PfvFactor, ReusedFactorBuffersDoNotChangeTheSolution) {
  // The single-precision setup factorizes into a spare double buffer and a float vector handed
  // on from the last released factor (solver.cpp, FactorScratch and FloatFactorSpare), so their
  // old contents must not matter: a solver remeshed three times (ordering afresh each time) and
  // a new solver remeshed once on the last positions give the same pressures bit for bit.
  const Packing p = testing::fcc_packing(6, 5, 3, 0.0166, 1.06, 0.01, 21);
  FlowParams params;
  params.ordering_reuse = 0.0;
  params.factor_precision = FactorPrecision::single;
  Rng rng(4);
  std::vector<Vec3> c(p.centers.begin(), p.centers.end()), v(p.size(), Vec3{});
  for (auto& x : v) x = Vec3{rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3)};
  const FlowBox box{p.period_x, p.period_z, 0.0};
  auto run = [&](FlowSolver& f) {
    f.remesh(c, p.radii, box);
    f.set_injection({Aperture::band, 0.5 * p.period_x, 0.0, 0.2 * p.period_x, 1e-5});
    f.set_velocities(v);
    f.solve();
    return f.network().pore_pressure;
  };
  FlowSolver a(params);
  std::vector<double> pa;
  for (int r = 0; r < 3; ++r) {
    if (r > 0)
      for (auto& x : c) x += Vec3{rng.uniform(-2e-2, 2e-2), rng.uniform(-2e-2, 2e-2), rng.uniform(-2e-2, 2e-2)} * 0.0166;
    pa = run(a);
  }
  FlowSolver b(params);
  const std::vector<double> pb = run(b);
  ASSERT_EQ(pa.size(), pb.size()) << "the same mesh";
  ASSERT_GT(pa.size(), 0u);
  EXPECT_EQ(std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(double)), 0)
      << "pressures after two earlier remeshes (reused buffers) must equal a fresh solver's bit for bit";
}

TEST(PfvFactor, NotPositiveDefiniteNamesTheColumn) {
  GridMatrix g = grid_matrix(8, 8, 8, 3);
  Cholmod ch;
  cholmod_sparse* A = upper(g, &ch.cc);
  std::vector<int> order = metis_order(g.graph);
  cholmod_factor* L = cholmod_analyze_p(A, order.data(), nullptr, 0, &ch.cc);
  ASSERT_NE(L, nullptr);
  // a negative diagonal entry at the unknown eliminated last: its pivot fails, none before
  const int last = static_cast<const int*>(L->Perm)[L->n - 1];
  g.val[static_cast<std::size_t>(g.row_ptr[static_cast<std::size_t>(last)])] = -1.0;
  const SupernodalPattern p = pattern_of(L);
  std::vector<double> x(static_cast<std::size_t>(p.px[p.nsuper]));
  const SymmetricCsr csr{g.row_ptr.data(), g.col.data(), g.val.data()};
  for (int threads : {1, 2}) {
    const int bad = factorize_supernodal(p, csr, split_tree(p), threads, x.data());
    EXPECT_GE(bad, 0) << "a matrix with a negative diagonal entry is not positive definite";
    EXPECT_LT(bad, p.n);
  }
  cholmod_free_factor(&L, &ch.cc);
  cholmod_free_sparse(&A, &ch.cc);
}

/// The matrix of a graph (diagonal degree + 1, off-diagonal -1): what CHOLMOD's analysis needs.
GridMatrix matrix_of(const Graph& gr) {
  GridMatrix g;
  g.n = gr.size();
  g.graph = gr;
  g.row_ptr.push_back(0);
  for (int a = 0; a < g.n; ++a) {
    const int b0 = gr.ptr[static_cast<std::size_t>(a)], b1 = gr.ptr[static_cast<std::size_t>(a) + 1];
    g.col.push_back(a);
    g.val.push_back(b1 - b0 + 1.0);
    for (int q = b0; q < b1; ++q) {
      g.col.push_back(gr.adj[static_cast<std::size_t>(q)]);
      g.val.push_back(-1.0);
    }
    g.row_ptr.push_back(static_cast<int>(g.col.size()));
  }
  return g;
}

/// The column elimination tree of a supernodal factor (as PressureSolver::setup keeps it): the
/// next column inside a supernode, then the first row below the supernode's diagonal block.
std::vector<int> column_parents(const cholmod_factor* L) {
  const auto* su = static_cast<const int*>(L->super);
  const auto* pi = static_cast<const int*>(L->pi);
  const auto* s = static_cast<const int*>(L->s);
  std::vector<int> parent(L->n, -1);
  for (std::size_t sn = 0; sn < L->nsuper; ++sn) {
    const int f = su[sn], l = su[sn + 1], ncol = l - f;
    for (int c = f; c + 1 < l; ++c) parent[static_cast<std::size_t>(c)] = c + 1;
    if (pi[sn] + ncol < pi[sn + 1]) parent[static_cast<std::size_t>(l - 1)] = s[pi[sn] + ncol];
  }
  return parent;
}

TEST(PfvOrdering, MappedOrderKeepsTheLastOrderAndNoEdgeAcrossItsSubtrees) {
  // A remesh that re-creates a slab of pores across the whole layer (new vertices, new edges
  // between them), as the chimney does: the slab crosses the last nested dissection's top
  // separators, so new pores on either side of a separator are adjacent.
  constexpr int nx = 20, ny = 18, nz = 16;
  const GridMatrix old_g = grid_matrix(nx, ny, nz, 5);
  Cholmod ch;
  cholmod_sparse* A0 = upper(old_g, &ch.cc);
  std::vector<int> old_order = metis_order(old_g.graph);
  cholmod_factor* L0 = cholmod_analyze_p(A0, old_order.data(), nullptr, 0, &ch.cc);
  ASSERT_NE(L0, nullptr);
  const std::vector<int> parent = column_parents(L0);
  const auto n = static_cast<std::size_t>(old_g.n);
  std::vector<int> rank(n);
  for (std::size_t k = 0; k < n; ++k) rank[static_cast<std::size_t>(static_cast<const int*>(L0->Perm)[k])] = static_cast<int>(k);
  // the last tree is postordered: parent above child
  for (std::size_t c = 0; c < n; ++c) {
    if (parent[c] >= 0) {
      ASSERT_GT(parent[c], static_cast<int>(c)) << "postordered elimination tree";
    }
  }
  {
    // nothing new: the last order itself
    const std::vector<int> same = mapped_order(old_g.graph, rank, parent);
    EXPECT_TRUE(std::equal(same.begin(), same.end(), static_cast<const int*>(L0->Perm)))
        << "a mesh with no new pore keeps the last factor's order";
  }
  // the new graph: the slab 8 <= i < 12 new, with a diagonal edge (i,j,k)-(i+1,j+1,k) inside it
  auto id = [&](int i, int j, int k) { return (k * ny + j) * nx + i; };
  auto in_slab = [](int i) { return i >= 8 && i < 12; };
  std::vector<std::vector<int>> adj(n);
  for (std::size_t a = 0; a < n; ++a)
    for (int q = old_g.graph.ptr[a]; q < old_g.graph.ptr[a + 1]; ++q) adj[a].push_back(old_g.graph.adj[static_cast<std::size_t>(q)]);
  std::vector<int> new_rank = rank;
  int fresh = 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        if (!in_slab(i)) continue;
        new_rank[static_cast<std::size_t>(id(i, j, k))] = -1;
        ++fresh;
        auto link = [&](int a, int b) {
          adj[static_cast<std::size_t>(a)].push_back(b);
          adj[static_cast<std::size_t>(b)].push_back(a);
        };
        if (in_slab(i + 1) && j + 1 < ny) link(id(i, j, k), id(i + 1, j + 1, k));
        // on the slab's faces, new vertices whose kept neighbours are two rows apart (possibly on
        // either side of a separator of the last order)
        if ((i == 8 || i == 11) && j + 2 < ny) link(id(i, j, k), id(i, j + 2, k));
        if ((i == 8 || i == 11) && k + 2 < nz) link(id(i, j, k), id(i, j, k + 2));
      }
  Graph ng;
  ng.ptr.push_back(0);
  for (const auto& a : adj) {
    ng.adj.insert(ng.adj.end(), a.begin(), a.end());
    ng.ptr.push_back(static_cast<int>(ng.adj.size()));
  }
  std::vector<int> node;
  const std::vector<int> order = mapped_order(ng, new_rank, parent, &node);
  ASSERT_EQ(order.size(), n);
  std::vector<int> pos(n, -1);
  for (std::size_t k = 0; k < n; ++k) pos[static_cast<std::size_t>(order[k])] = static_cast<int>(k);
  EXPECT_EQ(std::count(pos.begin(), pos.end(), -1), 0) << "the mapped order is a permutation";
  // kept vertices in their last order
  int last_kept = -1, out_of_order = 0;
  for (int v : order) {
    const int r = new_rank[static_cast<std::size_t>(v)];
    if (r < 0) continue;
    out_of_order += r < last_kept ? 1 : 0;
    last_kept = r;
  }
  EXPECT_EQ(out_of_order, 0) << "the kept vertices keep their order of the last factor";
  // every edge on one root path of the last tree: node(u) an ancestor of node(w), or the reverse
  std::vector<int> first(n + 1);
  for (std::size_t c = 0; c <= n; ++c) first[c] = c < n ? static_cast<int>(c) : 0;
  for (std::size_t c = 0; c < n; ++c)
    if (parent[c] >= 0) first[static_cast<std::size_t>(parent[c])] = std::min(first[static_cast<std::size_t>(parent[c])], first[c]);
  auto covers = [&](int a, int b) { return first[static_cast<std::size_t>(a)] <= b && b <= a; };
  int across = 0;
  for (std::size_t u = 0; u < n; ++u)
    for (int w : adj[u]) {
      const int a = node[u], b = node[static_cast<std::size_t>(w)];
      across += covers(a, b) || covers(b, a) ? 0 : 1;
    }
  EXPECT_EQ(across, 0) << "edges whose two vertices' nodes lie in disjoint subtrees of the last elimination tree (of "
                       << fresh << " new vertices)";
  // the fill against a fresh METIS ordering of the new graph
  const GridMatrix new_g = matrix_of(ng);
  cholmod_sparse* A1 = upper(new_g, &ch.cc);
  std::vector<int> mapped = order;
  cholmod_factor* Lm = cholmod_analyze_p(A1, mapped.data(), nullptr, 0, &ch.cc);
  ASSERT_NE(Lm, nullptr);
  const double fill_mapped = ch.cc.lnz;
  std::vector<int> fresh_order = metis_order(ng);
  cholmod_factor* Lf = cholmod_analyze_p(A1, fresh_order.data(), nullptr, 0, &ch.cc);
  ASSERT_NE(Lf, nullptr);
  const double fill_fresh = ch.cc.lnz;
  {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4f", fill_mapped / fill_fresh);
    RecordProperty("mapped_over_fresh_fill", buf);
  }
  EXPECT_LE(fill_mapped, 1.5 * fill_fresh) << "entries of L, mapped order (" << fill_mapped << ") <= 1.5 x a fresh METIS order's ("
                                          << fill_fresh << ") with " << fresh << " of " << n << " vertices new";
  cholmod_free_factor(&Lf, &ch.cc);
  cholmod_free_factor(&Lm, &ch.cc);
  cholmod_free_factor(&L0, &ch.cc);
  cholmod_free_sparse(&A1, &ch.cc);
  cholmod_free_sparse(&A0, &ch.cc);
}

}  // namespace
}  // namespace fluidize::pfv::detail
