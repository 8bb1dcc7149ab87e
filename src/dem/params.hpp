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

/// Limits of what a run can do, checked before the work starts (check_run_size).
inline constexpr double kMaxSteps = 1e9;        ///< DEM steps of one verb
inline constexpr double kMaxLayerOverlap = 0.05;  ///< (rho_s - rho_f) g H / E: overlap under the weight
inline constexpr double kMaxBoxDiameters = 1000.0;  ///< box periods in mean diameters (as packings)
inline constexpr double kMaxCloudCells = 5e7;    ///< cells of one diameter in a deposit's cloud
inline constexpr double kMaxOutputFiles = 1e4;   ///< VTK files of one run
inline constexpr double kMaxSeriesRows = 2e7;    ///< rows of series.csv (a few GB)

/// The time step the engine will take for spheres whose smallest radius is `rmin`:
/// dt = time.dt_factor sqrt(m / (E r)) with m = rho_s 4/3 pi r^3 (System's estimate).
double estimated_time_step(const SystemConfig& config, double rmin);

/// Checks, before any work, that a run of `sim_time` seconds (set by `time_key`) on spheres of
/// smallest radius `rmin` and mean diameter `diameter`, in a layer about `height` high, is one
/// the engine can do: a finite time step, at most kMaxSteps steps, and an elastic overlap under
/// the layer's weight of at most kMaxLayerOverlap of a radius. The message names the key that
/// makes it impossible: the one of particles.density, particles.diameter, contact.young,
/// time.dt_factor (or `time_key`) farthest from its default in the offending direction.
/// `diameter_key` names where the diameter comes from (particles.diameter or a packing file).
void check_run_size(const ParamSource& scenario, const SystemConfig& config, double rmin, double diameter,
                    double height, double sim_time, const std::string& time_key,
                    const std::string& diameter_key = "particles.diameter");

/// The first field of a configuration filled in code outside its table's range, if any.
std::optional<ParamViolation> check_config(const SystemConfig& config);

}  // namespace fluidize::dem
