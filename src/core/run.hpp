// Execution settings shared by every verb that runs a simulation ([run] section).
#pragma once

#include "core/params.hpp"

namespace fluidize {

struct RunParams {
  int threads = 1;  ///< threads of a step (one team for the DEM and the pore flow) and of the remesh
};

/// [run]: threads.
const ParamTable<RunParams>& run_table();

}  // namespace fluidize
