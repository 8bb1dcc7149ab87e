// The scenario sections of the DEM engine (core/params.hpp tables bound to SystemConfig):
//   [particles] density    grain density
//   [fluid]     density    buoyancy of the grains (gravity acts on (rho_s - rho_f) V g)
//   [contact]   young, stiffness_ratio, friction_deg, restitution (ContactParams), and
//               local_damping (the damping of a coupled run; the deposition has its own)
//   [time]      dt_factor
//   [neighbour] skin
//   [box]       periodic_x, periodic_z (Boundaries: periodic axes, or frictional walls)
// Every verb that builds a System from a scenario composes these same tables; System's
// constructor validates a configuration filled in code against them too.
#pragma once

#include <optional>

#include "core/params.hpp"
#include "dem/system.hpp"

namespace fluidize::dem {

const ParamTable<SystemConfig>& particles_table();
/// Its default is the paper's oil (850 kg/m^3); SystemConfig{} itself is dry.
const ParamTable<SystemConfig>& buoyancy_table();
const ParamTable<ContactParams>& contact_table();
const ParamTable<SystemConfig>& damping_table();
const ParamTable<SystemConfig>& time_table();
const ParamTable<SystemConfig>& neighbour_table();
/// [box] periodic_x, periodic_z: which horizontal axes are periodic (the others have walls at 0
/// and at the period). Shared by deposit (where the box is made) and inject (which must use the
/// box its layer was made in).
const ParamTable<Boundaries>& walls_table();

/// Engine configuration from a scenario composed of the tables above (those absent from its
/// schema keep SystemConfig's defaults) and [run] threads. Rule: fluid.density below
/// particles.density (InputError naming the file that set fluid.density).
SystemConfig system_config(const ParamSource& scenario);

/// The first field of a configuration filled in code outside its table's range, if any.
std::optional<ParamViolation> check_config(const SystemConfig& config);

}  // namespace fluidize::dem
