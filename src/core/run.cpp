#include "core/run.hpp"

namespace fluidize {

const ParamTable<RunParams>& run_table() {
  static const auto table =  // immutable, built once
      ParamTable<RunParams>("run", "Execution.")
          .integer("threads", &RunParams::threads, closed(1, 256),
                   "threads of a step (one team: the DEM's, and two of them for the pore flow's rates, solve and forces) and of the remesh's OpenMP parts");
  return table;
}

}  // namespace fluidize
