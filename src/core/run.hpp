// Execution settings shared by every verb that runs a simulation ([run] section).
#pragma once

#include "core/params.hpp"

namespace fluidize {

struct RunParams {
  int threads = 1;  ///< OpenMP threads of the DEM and of the pore flow
};

/// [run]: threads.
const ParamTable<RunParams>& run_table();

}  // namespace fluidize
