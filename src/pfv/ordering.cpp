// Fill-reducing orderings of the pore graph (see ordering.hpp).
#include "pfv/ordering.hpp"

#include <metis.h>
#include <pthread.h>

#include <csignal>
#include <cstddef>
#include <stdexcept>
#include <algorithm>

namespace fluidize::pfv::detail {

namespace {

/// Blocks SIGINT and SIGTERM in the calling thread and keeps their dispositions; restores both.
struct SignalsHeld {
  sigset_t old_mask{};
  struct sigaction old_int {}, old_term {};
  SignalsHeld() {
    sigset_t s;
    sigemptyset(&s);
    sigaddset(&s, SIGINT);
    sigaddset(&s, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &s, &old_mask);
    sigaction(SIGINT, nullptr, &old_int);
    sigaction(SIGTERM, nullptr, &old_term);
  }
  ~SignalsHeld() {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
    pthread_sigmask(SIG_SETMASK, &old_mask, nullptr);
  }
  SignalsHeld(const SignalsHeld&) = delete;
  SignalsHeld& operator=(const SignalsHeld&) = delete;
};

static_assert(sizeof(idx_t) == sizeof(int), "the ordering hands METIS's idx_t to CHOLMOD as int");

}  // namespace

std::vector<int> metis_order(const Graph& g, int niter) {
  const int n = g.size();
  std::vector<int> order(static_cast<std::size_t>(n > 0 ? n : 0));
  if (n <= 1) {
    if (n == 1) order[0] = 0;
    return order;
  }
  std::vector<idx_t> ptr(g.ptr.begin(), g.ptr.end()), adj(g.adj.begin(), g.adj.end());  // METIS takes non-const
  idx_t options[METIS_NOPTIONS];
  METIS_SetDefaultOptions(options);
  options[METIS_OPTION_NITER] = niter;
  idx_t nv = n;
  std::vector<idx_t> iperm(static_cast<std::size_t>(n));
  int status = METIS_OK;
  {
    const SignalsHeld held;
    status = METIS_NodeND(&nv, ptr.data(), adj.data(), nullptr, options, order.data(), iperm.data());
  }
  if (status != METIS_OK) throw std::runtime_error("pfv: METIS ordering failed");
  return order;
}

std::vector<int> mapped_order(const Graph& g, std::span<const int> rank, std::span<const int> parent,
                              std::vector<int>* node_out) {
  const int n = g.size();
  const auto n_last = static_cast<int>(parent.size());
  const int root = n_last;  // above every root of the last tree
  // first[c]: the first column of c's subtree (postorder: the subtree is [first[c], c])
  std::vector<int> first(static_cast<std::size_t>(n_last) + 1);
  for (int c = 0; c < n_last; ++c) first[static_cast<std::size_t>(c)] = c;
  first[static_cast<std::size_t>(root)] = 0;
  for (int c = 0; c < n_last; ++c) {
    const int p = parent[static_cast<std::size_t>(c)];
    if (p >= 0) first[static_cast<std::size_t>(p)] = std::min(first[static_cast<std::size_t>(p)], first[static_cast<std::size_t>(c)]);
  }
  auto up = [&](int c) {
    const int p = parent[static_cast<std::size_t>(c)];
    return p < 0 ? root : p;
  };
  // a is an ancestor of b or b itself
  auto covers = [&](int a, int b) { return first[static_cast<std::size_t>(a)] <= b && b <= a; };
  auto lca = [&](int a, int b) {
    if (a < 0) return b;
    if (b < 0) return a;
    while (!covers(a, b)) a = up(a);
    return a;
  };
  constexpr int kNone = -1;
  std::vector<int> node(static_cast<std::size_t>(n), kNone);
  std::vector<int> fresh;  // the new vertices
  for (int v = 0; v < n; ++v) {
    if (rank[static_cast<std::size_t>(v)] >= 0) node[static_cast<std::size_t>(v)] = rank[static_cast<std::size_t>(v)];
    else fresh.push_back(v);
  }
  // The lowest node on one root path with every given node: the deepest of them when they lie on
  // one root path (a new vertex touching a subtree and the separator above it joins the subtree,
  // not the separator), else the common ancestor of the deepest ones.
  std::vector<int> xs;
  auto lowest = [&](int v, bool kept_only) {
    xs.clear();
    for (int q = g.ptr[static_cast<std::size_t>(v)]; q < g.ptr[static_cast<std::size_t>(v) + 1]; ++q) {
      const int w = g.adj[static_cast<std::size_t>(q)];
      if (kept_only && rank[static_cast<std::size_t>(w)] < 0) continue;
      const int x = node[static_cast<std::size_t>(w)];
      if (x != kNone) xs.push_back(x);
    }
    int a = kNone;
    for (std::size_t i = 0; i < xs.size(); ++i) {
      bool deepest = true;  // no other given node below xs[i]
      for (std::size_t j = 0; j < xs.size() && deepest; ++j)
        deepest = xs[j] == xs[i] || !covers(xs[i], xs[j]);
      if (deepest) a = lca(a, xs[i]);
    }
    return a;
  };
  for (int v : fresh) node[static_cast<std::size_t>(v)] = lowest(v, true);
  // new vertices without kept neighbours: from their placed neighbours, sweep after sweep (a
  // component of new vertices with no kept vertex at all goes last)
  for (bool more = true; more;) {
    more = false;
    bool placed = false;
    for (int v : fresh) {
      if (node[static_cast<std::size_t>(v)] != kNone) continue;
      const int a = lowest(v, false);
      if (a == kNone) {
        more = true;
        continue;
      }
      node[static_cast<std::size_t>(v)] = a;
      placed = true;
    }
    if (more && !placed) {
      for (int v : fresh)
        if (node[static_cast<std::size_t>(v)] == kNone) node[static_cast<std::size_t>(v)] = root;
      more = false;
    }
  }
  // every edge on one root path: raising a node keeps each edge already on one (the ancestors of
  // a node form a chain), so one pass over the edges of the new vertices suffices; edges between
  // two kept vertices were edges of the last graph, on one path already
  for (int v : fresh) {
    for (int q = g.ptr[static_cast<std::size_t>(v)]; q < g.ptr[static_cast<std::size_t>(v) + 1]; ++q) {
      const int a = node[static_cast<std::size_t>(v)], b = node[static_cast<std::size_t>(g.adj[static_cast<std::size_t>(q)])];
      if (!covers(a, b) && !covers(b, a)) node[static_cast<std::size_t>(v)] = lca(a, b);
    }
  }
  // slots: 2 r + 1 for a kept vertex at place r, 2 c for a new vertex just before column c, 2
  // n_last after everything; ties in vertex order (a stable counting sort)
  std::vector<int> start(static_cast<std::size_t>(2 * n_last) + 2, 0);
  auto slot = [&](int v) {
    const int r = rank[static_cast<std::size_t>(v)];
    return r >= 0 ? 2 * r + 1 : 2 * node[static_cast<std::size_t>(v)];
  };
  for (int v = 0; v < n; ++v) ++start[static_cast<std::size_t>(slot(v)) + 1];
  for (std::size_t k = 0; k + 1 < start.size(); ++k) start[k + 1] += start[k];
  std::vector<int> order(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) order[static_cast<std::size_t>(start[static_cast<std::size_t>(slot(v))]++)] = v;
  if (node_out) *node_out = std::move(node);
  return order;
}

}  // namespace fluidize::pfv::detail
