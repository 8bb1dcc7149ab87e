// Internal to the pfv module: the fill-reducing ordering of the pore graph (solver.cpp).
#pragma once

#include <span>
#include <vector>

namespace fluidize::pfv::detail {

/// A graph in CSR form without the diagonal: the neighbours of v are adj[ptr[v] .. ptr[v+1]).
struct Graph {
  std::vector<int> ptr, adj;
  [[nodiscard]] int size() const { return static_cast<int>(ptr.size()) - 1; }
};

/// METIS nested dissection (METIS_NodeND) with `niter` refinement passes per level (METIS's
/// default is 10; 1 gives the same fill on the pore graphs in less time, docs/pfv.md), METIS's
/// fixed seed. Returns the order (position k -> vertex); throws on failure. SIGINT and SIGTERM are
/// held while METIS runs (GKlib's own handler would longjmp out of it) and put back after.
/// Not for two threads at once: GKlib keeps its random state in a global, so two concurrent calls
/// are not deterministic (measured: the orderings differed from run to run).
std::vector<int> metis_order(const Graph& g, int niter = 1);

/// The last factor's order carried to a new pore graph `g`. rank[v] is the place of vertex v in
/// the last factor's order (-1: a new vertex); parent is that factor's column elimination tree,
/// postordered (parent[c] > c, -1 at a root: the subtree of c is the range [first(c), c]).
/// Each vertex gets a node of that tree: its own place for a kept vertex; for a new one the
/// deepest node on one root path with each of its kept neighbours' places (the deepest of them
/// when they lie on one root path: a vertex touching a subtree and the separator above it joins
/// the subtree; else the common ancestor of the deepest ones), from its new neighbours' nodes
/// for a new vertex without kept neighbours, then raised until every edge joins two nodes of
/// which one is an ancestor of the other: no edge links two subtrees that the last order kept
/// apart (two adjacent new vertices on either side of a separator would otherwise merge the two
/// sides' eliminations). A new vertex goes just before its node in the order, or last when its
/// node is above every root; ties in vertex order. Returns the order (position -> vertex);
/// `node_out`, when given, receives each vertex's node (parent.size() for above every root).
std::vector<int> mapped_order(const Graph& g, std::span<const int> rank, std::span<const int> parent,
                              std::vector<int>* node_out = nullptr);

}  // namespace fluidize::pfv::detail
