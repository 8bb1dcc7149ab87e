#include "core/run.hpp"

namespace fluidize {

const ParamTable<RunParams>& run_table() {
  static const auto table =  // immutable, built once
      ParamTable<RunParams>("run", "Execution.")
          .integer("threads", &RunParams::threads, closed(1, 256),
                   "OpenMP threads of the DEM and of the pore flow (its back-substitution uses at most 2)");
  return table;
}

}  // namespace fluidize
