// Gravitational deposition: the protocol that builds the initial granular layer of the paper.
//
// A seeded random non-overlapping cloud of spheres (random sequential addition in a tall box) falls
// under the buoyant weight onto the bottom plane with a low deposition friction and YADE-style
// local damping, until the unbalanced-force ratio is below `unbalanced` and the kinetic energy is
// negligible (translational kinetic energy below `kinetic` times N <weight> <D>); then the contact friction is restored and the
// layer re-equilibrated with the same criteria. The scenario keys of the parameters below are in
// the tables cloud_table(), box_table() and deposit_table() (deposit_scenario.cpp), composed with
// the engine's tables (dem/params.hpp) into deposit_schema().
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "core/packing.hpp"
#include "core/params.hpp"
#include "dem/system.hpp"

namespace fluidize::dem {

struct DepositParams {
  // [particles]
  long count = 5000;             ///< number of spheres
  double diameter = 0.0166;      ///< mean diameter D [m]
  double spread = 0.02;          ///< diameters uniform in D (1 +- spread)
  std::uint64_t seed = 1;        ///< RNG seed of the cloud
  // [box]
  double period_x = 0.5312;      ///< l [m]
  double period_z = 0.1162;      ///< s [m]
  // [deposit]
  double friction_deg = 5.0;     ///< friction during the fall [deg]
  double local_damping = 0.2;    ///< YADE-style local damping during deposition
  double unbalanced = 0.01;      ///< equilibrium: unbalanced force ratio below this
  double kinetic = 1e-6;         ///< equilibrium: KE / (N <weight> D) below this
  double cloud_fraction = 0.2;   ///< solid fraction of the initial cloud
  double max_time = 20.0;        ///< simulated time limit per phase [s]
  long check_interval = 200;     ///< steps between equilibrium checks / series rows
  long vtk_interval = 0;         ///< steps between VTK snapshots (0 = none)
  bool vtk_ascii = false;        ///< deposit.vtk_format = "ascii" (default "binary")
  // Engine (material, contact law, boundaries, time step, threads).
  SystemConfig system;
};

/// [particles] count, diameter, spread, seed (the random cloud).
const ParamTable<DepositParams>& cloud_table();
/// [box] period_x, period_z, lid, lid_height (periodic_x, periodic_z: dem::walls_table()).
const ParamTable<DepositParams>& box_table();
/// [deposit] the protocol.
const ParamTable<DepositParams>& deposit_table();

/// Scenario schema of `fluidize deposit`: [particles] (cloud + grain density), [box], [fluid]
/// (density), [contact], [time], [neighbour], [deposit], [run].
Schema deposit_schema();

/// Reads the parameters from a scenario validated against deposit_schema(); rules involving
/// several keys (fluid density below solid density, periods larger than twice the neighbour
/// cut-off, lid above the cloud) throw InputError naming the file that set the key.
DepositParams deposit_params(const ParamSource& scenario);

/// One row of the deposition time series.
struct DepositSample {
  int phase = 0;            ///< 1 = fall with deposition friction, 2 = contact friction restored
  long step = 0;
  double time = 0.0;        ///< [s]
  double kinetic = 0.0;     ///< total kinetic energy [J]
  double kinetic_translation = 0.0;  ///< translational part [J] (used by the criterion)
  double unbalanced = 0.0;  ///< unbalanced force ratio (inf before the first contact -> large)
  double top = 0.0;         ///< highest sphere top [m]
  std::size_t contacts = 0; ///< particle-particle contacts
};

struct DepositResult {
  Packing packing;          ///< settled layer, sorted by cells, lifted by bottom_lift
  double bottom_lift = 0.0; ///< largest overlap with the bottom, added to every y [m]
  long steps = 0;
  double time = 0.0;        ///< simulated [s]
  double wall_s = 0.0;      ///< wall-clock [s]
  bool converged = false;   ///< both phases met the criteria before max_time
  double dt = 0.0;
  double unbalanced = 0.0;
  double kinetic = 0.0;
  double max_overlap = 0.0; ///< largest overlap / smaller radius
  double coordination = 0.0;  ///< 2 (pair contacts) / N
  StepTimings timings;
};

struct DepositObserver {
  std::function<void(const System&, const DepositSample&)> sample;   ///< every check_interval
  std::function<void(const System&, long step)> snapshot;           ///< every vtk_interval
};

/// Seeded random non-overlapping cloud above the bottom (throws std::runtime_error when the
/// cloud fraction is too high to place every sphere).
Packing random_cloud(const DepositParams& p);

/// Runs the protocol. Throws std::invalid_argument on unusable parameters.
DepositResult deposit(const DepositParams& p, const DepositObserver& observer = {});

/// Throws std::runtime_error naming the step and the keys involved when a position or the
/// kinetic energy is not finite (checked once per check interval / output row: cheap).
void check_finite(const System& system, double kinetic);

}  // namespace fluidize::dem
