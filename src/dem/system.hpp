// DEM engine: spheres with translation and rotation, the paper's contact law (YADE's
// Cundall-Strack), periodic x and z, a rigid frictional bottom plane, optional walls and lid.
//
// A System is built from a Packing and a SystemConfig and is ready to step. The caller (the
// deposition protocol, the fluid coupling, a test) drives it with step(); nothing here knows about
// fluid except the buoyant weight (density difference) and the external force hook.
//
// Conventions
//   * Units SI; gravity along -y; bottom plane y = 0; x in [0, period_x), z in [0, period_z)
//     (positions are wrapped after every step on periodic axes).
//   * Particle i keeps index i for the life of the System (the order of the Packing given at
//     construction); every array below is indexed that way.
//   * Leap-frog (YADE's scheme): step() computes forces at the current positions x(t), then
//     v(t+dt/2) = v(t-dt/2) + dt F/m, x(t+dt) = x(t) + dt v(t+dt/2); same for the spins.
//     velocities() therefore holds the mid-step velocities.
//   * Contact law, for each pair (i, j) with centre distance d < ri + rj (overlap un = ri+rj-d,
//     unit normal n from i to j):
//       kn = 2 E ri rj / (ri + rj),  ks = alpha kn,
//       normal force on i:   -(kn un + cn (-vn)) n   (cn from the restitution, 0 when e = 1),
//       tangential force fs: kept per contact; each step it is rotated with the contact frame
//         (tilt of n and the mean spin about n), incremented by ks vt dt (vt the tangential
//         relative velocity of j's surface w.r.t. i's at the contact point), then capped at
//         |fs| <= tan(phi) kn un (Coulomb),
//       torques:  Ti = ai n x fs,  Tj = aj n x fs,  with ai = ri - un/2, aj = rj - un/2.
//     A plane wall acts like a sphere of infinite radius: kn = 2 E r, same tangential law.
//   * Viscous normal damping: cn = 2 beta sqrt(m_eff kn), beta = -ln e / sqrt(pi^2 + ln^2 e), so
//     a binary collision of the linear spring-dashpot rebounds with the restitution e.
//   * Local (non-viscous, YADE-style) damping d, for deposition: each force and torque component
//     is multiplied by (1 - d sign(F_k v_k)) before integration.
//   * Gravity: weight (rho_s - rho_f) V g on each sphere; the inertia uses rho_s.
//   * External force and torque arrays are added to every particle at every step. They are NOT
//     cleared by step(): the caller sets them before each step (zero by default).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "core/constants.hpp"
#include "core/packing.hpp"
#include "core/vec3.hpp"

namespace fluidize {
class ByteWriter;
class ByteReader;
class ThreadTeam;
}  // namespace fluidize

namespace fluidize::dem {

/// Material and contact law (paper / YADE FrictMat + Cundall-Strack).
struct ContactParams {
  double young = 1e7;            ///< E [Pa], kn = 2 E r1 r2/(r1+r2); (0, inf)
  double stiffness_ratio = 0.5;  ///< alpha = ks/kn [-]; [0, 1e3]
  double friction_deg = 30.0;    ///< Coulomb friction angle phi [deg]; [0, 90)
  double restitution = 1.0;      ///< normal restitution e [-]; (0, 1]; 1 = no viscous damping
};

/// Box boundaries. A non-periodic horizontal axis has frictional plane walls at 0 and at the
/// period (then period_x / period_z of the packing is the box width / depth).
struct Boundaries {
  bool periodic_x = true;
  bool periodic_z = true;
  bool bottom = true;        ///< rigid frictional plane at y = 0
  bool lid = false;          ///< rigid frictional plane at y = lid_height (normal -y)
  double lid_height = 0.0;   ///< [m]
};

struct SystemConfig {
  double density = kPaperGrainDensity;  ///< solid density rho_s [kg/m^3]
  double fluid_density = 0.0;     ///< rho_f [kg/m^3]; weight (rho_s - rho_f) V g; 0 = dry
  double gravity = kGravity;      ///< |g| [m/s^2] along -y (0 = none)
  ContactParams contact;
  Boundaries boundaries;
  double dt_factor = 0.3;         ///< c in dt = c min_i sqrt(m_i / (E r_i)); (0, 1]
  double skin = 0.1;              ///< Verlet skin as a fraction of the mean diameter; (0, 2]
  double local_damping = 0.0;     ///< YADE-style local damping d; [0, 1)
  int threads = 1;                ///< threads of step() (a ThreadTeam of that size); >= 1
};

/// One contact of the current state (after the last step).
struct ContactForce {
  static constexpr std::int32_t kBottom = -1, kLid = -2, kWallX0 = -3, kWallX1 = -4,
                                kWallZ0 = -5, kWallZ1 = -6;
  std::int32_t i = 0;   ///< particle
  std::int32_t j = 0;   ///< other particle (j > i) or a wall code (< 0, see above)
  Vec3 force;           ///< force exerted ON i by j [N] (j receives -force)
  Vec3 normal;          ///< unit normal from i towards j (or towards the wall)
  Vec3 branch;          ///< centre of j's periodic image nearest i minus centre of i [m];
                        ///< for a wall: the vector from the centre to the plane, (r - un) n
  Vec3 point;           ///< contact point [m]: x_i + (ri - un/2) n for a pair, the foot on the
                        ///< plane for a wall (may lie outside the box across a period)
  double overlap = 0.0; ///< un [m]
  double fn = 0.0;      ///< normal force magnitude (elastic + viscous) [N]
};

/// Accumulated wall-clock seconds spent in each part of step().
struct StepTimings {
  double neighbour_s = 0.0;   ///< cell binning + Verlet list rebuilds
  double contacts_s = 0.0;    ///< contact forces (pairs and walls)
  double integration_s = 0.0; ///< force reduction + leap-frog update
  long rebuilds = 0;
  long steps = 0;
};

class System {
 public:
  /// Throws std::invalid_argument when the packing or the configuration is unusable (empty
  /// packing, radius <= 0, a period smaller than twice the neighbour cut-off, bad ranges).
  System(const Packing& packing, const SystemConfig& config);
  ~System();
  System(System&&) noexcept;
  System& operator=(System&&) noexcept;
  System(const System&) = delete;
  System& operator=(const System&) = delete;

  // --- time stepping -------------------------------------------------------------------------
  void step();
  void run(long steps) { for (long s = 0; s < steps; ++s) step(); }
  [[nodiscard]] double dt() const;
  void set_dt(double dt);                 ///< override the critical-step estimate
  [[nodiscard]] double critical_dt_estimate() const;  ///< min sqrt(m / (E r)) (c = 1)
  [[nodiscard]] double time() const;
  [[nodiscard]] long steps() const;

  // --- state (index = packing order) ----------------------------------------------------------
  [[nodiscard]] std::size_t size() const;
  [[nodiscard]] double period_x() const;
  [[nodiscard]] double period_z() const;
  [[nodiscard]] std::span<const Vec3> positions() const;
  [[nodiscard]] std::span<Vec3> velocities();           ///< mid-step, writable
  [[nodiscard]] std::span<const Vec3> velocities() const;
  [[nodiscard]] std::span<Vec3> angular_velocities();   ///< writable
  [[nodiscard]] std::span<const Vec3> angular_velocities() const;
  [[nodiscard]] std::span<const double> radii() const;
  [[nodiscard]] std::span<const double> masses() const;
  /// Total force used in the last step (contacts + weight + external, before local damping).
  [[nodiscard]] std::span<const Vec3> forces() const;
  [[nodiscard]] std::span<const Vec3> torques() const;
  /// Moves a particle (tests, set-up). Forces a neighbour-list rebuild; keeps contact history.
  void set_position(std::size_t i, const Vec3& p);
  /// Current centres and radii as a Packing (positions wrapped into the periods).
  [[nodiscard]] Packing packing() const;

  // --- coupling hook --------------------------------------------------------------------------
  /// Added to each particle every step; the caller fills them (persist between steps).
  [[nodiscard]] std::span<Vec3> external_forces();
  [[nodiscard]] std::span<Vec3> external_torques();
  /// The team of threads step() runs on (null for one thread). The fluid of a coupled run is
  /// handed the same team, so that its parallel parts and the DEM's keep one helper per core
  /// awake between them (core/team.hpp); only the thread that steps this System may run it.
  [[nodiscard]] std::shared_ptr<ThreadTeam> team() const;

  /// Kinematic constraints: a particle with fixed translation (rotation) keeps its velocity
  /// (spin) whatever the forces; its position still advances with that velocity.
  void set_fixed(std::size_t i, bool translation, bool rotation);

  // --- parameters that a protocol may change between steps -----------------------------------
  void set_friction_deg(double phi_deg);
  void set_local_damping(double d);
  void set_gravity(double g);
  [[nodiscard]] const SystemConfig& config() const;

  // --- checkpoints ----------------------------------------------------------------------------
  /// Writes the dynamic state (positions, velocities, spins, external forces, the neighbour list
  /// with its contact histories, the wall histories, time, steps). A System built from the same
  /// packing and configuration that loads it steps on bit for bit as this one, whatever its
  /// thread count.
  void save_state(ByteWriter& w) const;
  /// Throws std::runtime_error when the state is not one of a System like this one (particle
  /// count, walls, array sizes).
  void load_state(ByteReader& r);

  // --- measurements ---------------------------------------------------------------------------
  /// sum 1/2 m v^2 + 1/2 I w^2 [J] (mid-step velocities).
  [[nodiscard]] double kinetic_energy() const;
  /// sum 1/2 m v^2 [J] only (a sphere may spin for ever about a contact normal: the contact law
  /// has no twisting resistance, so equilibrium tests use this one).
  [[nodiscard]] double translational_kinetic_energy() const;
  /// YADE's unbalanced force: mean |total force| over free particles / mean |contact force|
  /// over contacts (infinity when there is no contact).
  [[nodiscard]] double unbalanced_force() const;
  /// All contacts in force after the last step (pairs and walls). `out` is cleared and reused.
  void contacts(std::vector<ContactForce>& out) const;
  [[nodiscard]] std::vector<ContactForce> contacts() const;
  /// Number of contacts (pairs + walls) of each particle after the last step.
  [[nodiscard]] std::vector<int> contact_counts() const;
  /// Particle-particle contacts after the last step.
  [[nodiscard]] std::size_t pair_contact_count() const;
  /// Largest overlap over all contacts, as a fraction of the smaller radius of the pair.
  [[nodiscard]] double max_relative_overlap() const;
  [[nodiscard]] const StepTimings& timings() const;
  void reset_timings();
  /// Entries of the Verlet list (pairs within the cut-off at the last rebuild).
  [[nodiscard]] std::size_t neighbour_entries() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Reorders a packing's spheres by cells of size `cell` (cell index with y slowest, then z, x
/// fastest) so that neighbours are close in memory; call before building a System for speed.
void sort_spatially(Packing& packing, double cell);

}  // namespace fluidize::dem
