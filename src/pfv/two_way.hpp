// Internal to the pfv module: run `work(0)` and `work(1)` — two halves of a job that write to
// separate places — on two OpenMP threads when `parallel` is true, else one after the other. If
// the runtime grants fewer threads than asked (OMP_THREAD_LIMIT, nesting), the one thread does
// both. Callers keep their arithmetic independent of which thread runs which half, so results do
// not depend on the thread count.
#pragma once

#include <omp.h>

namespace fluidize::pfv::detail {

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
