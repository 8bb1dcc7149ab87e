// Internal to the pfv module: run `work(0)` and `work(1)` — two halves of a job that write to
// separate places — on two threads, else one after the other. Callers keep their arithmetic
// independent of which thread runs which half, so results do not depend on the thread count.
//   * on a ThreadTeam (the solve path: volume rates, substitution, forces; core/team.hpp), when
//     it is given and has two threads or more;
//   * on two OpenMP threads when `parallel` is true (the remesh's factorization, which may run on
//     the background build's thread, away from the team); if the runtime grants fewer threads
//     than asked (OMP_THREAD_LIMIT, nesting), the one thread does both.
#pragma once

#include <omp.h>

#include "core/team.hpp"

namespace fluidize::pfv::detail {

template <typename Work>
void two_way(ThreadTeam* team, Work&& work) {
  if (team != nullptr && team->size() >= 2) {
    team->run([&](int t) {
      if (t == ThreadTeam::kAlone) {  // the team runs alone (a busy machine)
        work(0);
        work(1);
      } else if (t < 2) {
        work(t);
      }
    });
  } else {
    work(0);
    work(1);
  }
}

template <typename Work>
void two_way(bool parallel, Work&& work) {
  if (parallel) {
#pragma omp parallel num_threads(2)
    {
      if (omp_get_num_threads() == 2) {
        work(omp_get_thread_num());
      } else {
        work(0);
        work(1);
      }
    }
  } else {
    work(0);
    work(1);
  }
}

}  // namespace fluidize::pfv::detail
