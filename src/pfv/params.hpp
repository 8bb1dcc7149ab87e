// The parameter tables of the pfv module (core/params.hpp), bound to FlowParams:
//   fluid_table()  [fluid]  viscosity, permeability_factor, solver, factor_precision, solve_tolerance,
//                           pcg_tolerance, ghost_band:
//                           the keys a scenario sets (the fluid density belongs to dem's buoyancy)
//   model_table()  [pfv]    top_gap, g_min_ratio, g_max_ratio, ordering, ordering_reuse, pcg_max_iterations,
//                           threads: set in code only (threads from [run]), validated alike.
#pragma once

#include <optional>

#include "core/params.hpp"
#include "pfv/types.hpp"

namespace fluidize::pfv {

const ParamTable<FlowParams>& fluid_table();
const ParamTable<FlowParams>& model_table();

/// The first field of `p` outside its spec in either table, if any.
std::optional<ParamViolation> check_params(const FlowParams& p);

}  // namespace fluidize::pfv
