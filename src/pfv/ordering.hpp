// Internal to the pfv module: the fill-reducing ordering of the pore graph (solver.cpp).
#pragma once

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

}  // namespace fluidize::pfv::detail
