// Fill-reducing orderings of the pore graph (see ordering.hpp).
#include "pfv/ordering.hpp"

#include <metis.h>
#include <pthread.h>

#include <csignal>
#include <cstddef>
#include <stdexcept>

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

}  // namespace fluidize::pfv::detail
