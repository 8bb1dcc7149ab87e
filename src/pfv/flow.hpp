// Pore-scale finite-volume (PFV) Stokes flow on the regular triangulation of a sphere packing
// (Chareyre et al. 2012, Transport in Porous Media 92:473; Catalano et al. 2014, IJNAMG 38:51).
//
// This header is the whole public face of the module: plain ids, Vec3 and arrays. CGAL and
// CHOLMOD live in the .cpp files only.
//
// Geometry. Box periodic in x (period_x) and z (period_z), or bounded on either axis by
// impermeable lateral walls (at x = 0 and x = period_x, z = 0 and z = period_z), rigid bottom wall
// at y = 0, free top at y = top (by default the top of the packing, max(y + r)). Every pore
// (tetrahedral cell of the regular triangulation with weights r^2, or the block between some
// spheres and one, two or three perpendicular box planes) has one pressure unknown; periodic
// copies are identified. Pores touching the top plane have p = 0 (excess pressure). The bottom is
// impermeable except for the injection aperture; no flux crosses a lateral wall.
//
// Equations. For every free pore i:  sum_j g_ij (p_i - p_j) = -dV_i/dt + Q_i,
//   g_ij = factor * A_f R_h^2 / (2 mu L)  (throat fluid area, hydraulic radius, length between
//   the weighted circumcentres), Q_i the share of the injected flux, dV_i/dt from the sphere
//   velocities (rate of the pore's total volume, see docs/pfv.md).
//
// Typical use by the coupling (one FlowSolver owned by the coupled simulation):
//
//   pfv::FlowSolver flow(params);                       // valid, empty (no mesh yet)
//   flow.remesh(centres, radii, box);                  // triangulate + geometry + factorize
//   flow.set_injection({pfv::Aperture::band, x0, 0, a, Q});
//   every DEM step:
//     flow.set_velocities(velocities);                 // dV/dt of every pore (O(cells))
//     flow.solve();                                    // back-substitution
//     flow.compute_forces();                           // forces()/torques() per sphere
//     double p_in = flow.inlet_pressure();
//   every N steps, or when the packing has deformed: flow.remesh(...) again.
//
// Sphere ids are the indices of the arrays passed to remesh(); every per-sphere output has that
// size. Spheres hidden by the regular triangulation (rare, only with large overlaps) get zero
// force. Not thread-safe for concurrent calls on one object; internally it may use OpenMP.
#pragma once

#include <cstddef>
#include <memory>
#include <span>
#include <vector>

#include "core/pore_network.hpp"
#include "core/vec3.hpp"
#include "pfv/params.hpp"
#include "pfv/types.hpp"

namespace fluidize {
class ThreadTeam;
}  // namespace fluidize

namespace fluidize::pfv {

using fluidize::PoreNetwork;

/// The walls that receive a fluid force (the lateral ones exist on non-periodic axes only).
enum class Wall { bottom, x0, x1, z0, z1 };

/// Wall-clock seconds of the phases of the last remesh / last step calls.
struct FlowTimings {
  double triangulate_s = 0.0;  ///< ghosts + CGAL insertion + periodic identification
  double geometry_s = 0.0;     ///< volumes, throat geometry, conductances, force vectors
  double factorize_s = 0.0;    ///< matrix assembly + CHOLMOD analyse + factorize
  double rates_s = 0.0;        ///< last set_velocities
  double solve_s = 0.0;        ///< last solve
  double forces_s = 0.0;        ///< last compute_forces
  /// Process CPU seconds of the same phases (all threads summed): on a loaded machine this is
  /// closer to the single-thread time of an idle one than the wall time.
  double triangulate_cpu_s = 0.0, geometry_cpu_s = 0.0, factorize_cpu_s = 0.0;
  double rates_cpu_s = 0.0, solve_cpu_s = 0.0, forces_cpu_s = 0.0;
  double analyse_cpu_s = 0.0;  ///< part of factorize_cpu_s spent in the symbolic analysis
  double factor_nnz = 0.0;     ///< nonzeros of the Cholesky factor
  bool ordering_reused = false;  ///< the last remesh kept the previous mesh's ordering
  double pores_kept = 0.0;     ///< fraction of the free pores found in the previous mesh
  double factor_flops = 0.0;   ///< flops of the numeric factorization
  int solve_iterations = 0;    ///< CG iterations of the last solve (0 for a direct one)
};

/// Mass balance of the last solve [m^3/s]: injected = outflow_top + sum dV/dt (to round-off).
struct MassBalance {
  double injected = 0.0;       ///< sum Q_i
  double outflow_top = 0.0;    ///< sum of throat fluxes into p = 0 pores
  double volume_rate = 0.0;    ///< sum dV_i/dt over free pores
  double max_residual = 0.0;   ///< max_i |sum_j g_ij (p_i - p_j) + dV_i/dt - Q_i|
};

/// A pore mesh built by FlowSolver::build() and not yet in use: the triangulation, pore
/// geometry, conductances, force operator and factor of one set of positions. Move-only; empty
/// once committed (FlowSolver::commit) or default-constructed.
class FlowMesh {
 public:
  FlowMesh();
  ~FlowMesh();
  FlowMesh(FlowMesh&&) noexcept;
  FlowMesh& operator=(FlowMesh&&) noexcept;
  [[nodiscard]] bool empty() const { return !state_; }
  /// Wall and CPU seconds of its triangulation, geometry and factorization, its factor's size
  /// and what the ordering reuse did (the remesh fields of FlowTimings).
  [[nodiscard]] const FlowTimings& timings() const;

 private:
  friend class FlowSolver;
  struct State;
  std::unique_ptr<State> state_;
};

class FlowSolver {
 public:
  /// Throws InputError if a parameter is out of range.
  explicit FlowSolver(const FlowParams& params);
  ~FlowSolver();
  FlowSolver(FlowSolver&&) noexcept;
  FlowSolver& operator=(FlowSolver&&) noexcept;
  FlowSolver(const FlowSolver&) = delete;
  FlowSolver& operator=(const FlowSolver&) = delete;

  /// Builds the pore network from the current positions (wrapped into the period or not) and
  /// radii: ghosts, regular triangulation, identification, geometry, conductances, matrix and
  /// factorization. Resets volume rates to zero and keeps the injection. Throws
  /// std::invalid_argument on mismatched sizes or a bad box.
  /// Ghost band: the triangulation certifies every base pore (its conflict ball inside the
  /// ghosts) and raises the band locally, per slab, where one is not (docs/pfv.md, "Ghost band").
  /// Only when a pore would need more than 40 max diameters is the whole band widened 1.5x and
  /// the triangulation rebuilt (ghost_widenings counts those retries); GhostBandTooNarrow when 40
  /// diameters are still too narrow.
  void remesh(std::span<const Vec3> centers, std::span<const double> radii, const FlowBox& box);
  /// remesh() in two parts: build() does all the work of a remesh into a FlowMesh and changes
  /// nothing here; commit() puts that mesh in use (a cheap swap: the per-pore arrays are reset
  /// and the injection redistributed, as remesh does). remesh(c, r, b) is commit(build(c, r, b)),
  /// bit for bit. What build() makes is a function of its arguments, of params() (the ghost band
  /// as widened so far) and of the current mesh's factor ordering (FlowParams::ordering_reuse),
  /// or of a restore_ordering() not yet committed. `geometry_threads` > 0 caps the OpenMP
  /// threads of the geometry and of the numeric factorization (the result does not depend on
  /// it); the factor keeps params().threads for its solves.
  /// Thread safety: build() only reads this object's parameters and the current factor's
  /// ordering memory, so it may run on another thread while this thread calls set_velocities(),
  /// solve(), compute_forces(), set_injection() and the const accessors; not concurrently with
  /// remesh(), commit(), restore_ghost_band(), restore_ordering() or moving this object. Commit
  /// a mesh only to the solver that built it, before any other remesh or commit.
  [[nodiscard]] FlowMesh build(std::span<const Vec3> centers, std::span<const double> radii,
                               const FlowBox& box, int geometry_threads = 0) const;
  void commit(FlowMesh mesh);
  /// The parameters in use (ghost_band as widened by remesh).
  [[nodiscard]] const FlowParams& params() const;
  /// The ghost band used now [max diameters] (FlowParams::ghost_band, or wider after a widening).
  [[nodiscard]] double ghost_band() const;
  /// Times remesh() had to widen the ghost band so far.
  [[nodiscard]] int ghost_widenings() const;

  /// The last solve's state, for checkpoints: pore volume rates and pressures (per pore), fluid
  /// force and torque per sphere. restore_solution() puts them back on the same mesh (the one the
  /// same remesh() rebuilt); std::runtime_error when the sizes are not those of this mesh.
  /// `product`: the single-precision solve's carried A p (per pore; empty for none) and the bound
  /// of its drift (docs/pfv.md), which the next solve starts from instead of a new matrix
  /// product: a checkpoint holds them so that a resumed run repeats the uninterrupted one.
  struct Solution {
    std::vector<double> rate, pressure;
    std::vector<Vec3> force, torque;
    std::vector<double> product;
    double product_drift = 0.0;
  };
  [[nodiscard]] Solution solution() const;
  void restore_solution(Solution s);
  /// Puts back the ghost band and widening count of a checkpoint, before its remesh().
  void restore_ghost_band(double band, int widenings);
  /// The factor's permutation and the last fresh ordering's fill per unknown
  /// (FlowParams::ordering_reuse), for checkpoints; restore_ordering() before the checkpoint's
  /// remesh() makes that remesh factor with that permutation, as the saved run did.
  struct OrderingState {
    std::vector<int> permutation;
    double fresh_fill = 0.0;
  };
  [[nodiscard]] OrderingState ordering_state() const;
  void restore_ordering(OrderingState s);

  /// The team of threads of set_velocities(), solve() and compute_forces() (they use two of its
  /// threads; core/team.hpp). A coupled run hands the DEM's team here, so that one helper per
  /// core serves every parallel part of the step; without one, a solver with params().threads
  /// > 1 makes its own team of two at its first use. The results do not depend on the team.
  /// Only the thread that calls those three may run the team (build() on another thread never
  /// uses it).
  void share_team(std::shared_ptr<ThreadTeam> team);

  /// Sets the injection (may be called before or after remesh; redistributes Q over pores).
  void set_injection(const Injection& injection);

  /// Pore volume rates from the sphere velocities [m/s] (size = number of spheres), using the
  /// geometry of the last remesh. Zero velocities give a steady (frozen packing) solve.
  void set_velocities(std::span<const Vec3> velocities);
  /// Sets every pore volume rate to zero (frozen packing).
  void clear_volume_rates();

  /// Solves for the pore pressures; returns them (size = pores()).
  const std::vector<double>& solve();

  /// The pore pressures of the last solve [Pa] (size = pores(); reallocated by remesh()).
  [[nodiscard]] const std::vector<double>& pressures() const;

  /// Flux-weighted mean pressure of the injection pores after the last solve [Pa]
  /// (for Aperture::uniform: the bottom pressure that drives the flux).
  [[nodiscard]] double inlet_pressure() const;

  /// Fluid force and torque on every sphere, and force on every wall, from the last solve.
  void compute_forces();
  [[nodiscard]] const std::vector<Vec3>& forces() const;   ///< [N], per sphere
  [[nodiscard]] const std::vector<Vec3>& torques() const;  ///< [N m], per sphere
  [[nodiscard]] Vec3 bottom_wall_force() const;            ///< [N], = wall_force(Wall::bottom)
  /// [N] fluid force on a wall: the pressure on its faces plus the viscous share of the throats
  /// along it (zero for the walls of a periodic axis).
  [[nodiscard]] Vec3 wall_force(Wall wall) const;

  /// Mass balance of the last solve, with the largest per-pore continuity residual (one pass
  /// over every throat).
  [[nodiscard]] MassBalance mass_balance() const;
  /// The same without the per-pore residual (max_residual = 0): only the throats into the p = 0
  /// pores are visited, cheap enough to check every solve.
  [[nodiscard]] MassBalance global_balance() const;
  [[nodiscard]] PoreNetwork network() const;
  [[nodiscard]] const FlowTimings& timings() const;

  [[nodiscard]] std::size_t pores() const;    ///< base pores (free + p = 0)
  [[nodiscard]] std::size_t free_pores() const;  ///< unknowns of the linear system
  [[nodiscard]] std::size_t throats() const;
  [[nodiscard]] double top() const;           ///< height of the top plane used [m]
  /// Porosity of the domain from the pores: sum fluid volume / sum volume.
  [[nodiscard]] double porosity() const;
  /// Total pore volume (equals period_x * period_z * top, walls or not) [m^3].
  [[nodiscard]] double total_volume() const;
  /// Runs CGAL's is_valid() on the last triangulation (slow; for tests).
  [[nodiscard]] bool triangulation_valid() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Result of a permeability measurement (uniform injection through the whole bottom).
struct PermeabilityResult {
  double K = 0.0;          ///< hydraulic conductivity K = q H / Δp [m^2/(Pa s)]
  double kappa0 = 0.0;     ///< K mu / D^2 (D = mean diameter) [-]
  double diameter = 0.0;   ///< mean sphere diameter D [m]
  double porosity = 0.0;   ///< from the pores
  double K_kozeny_carman = 0.0;  ///< Kozeny–Carman D^2 n^3 / (180 mu (1 - n)^2) of that porosity
  double inlet_pressure = 0.0;   ///< Δp [Pa]
  double flux = 0.0;       ///< imposed total flux Q [m^3/s]
  double height = 0.0;     ///< top plane height H [m]
  /// Bulk values from a linear fit of the pore pressure p(y) over 0.2 H < y < 0.7 H (away from
  /// the wall and the loose top layer): K_bulk = q / |dp/dy|, and the height where the fit
  /// reaches p = 0 (the equivalent free-surface height of a homogeneous layer). Only with
  /// `bulk_fit`: a layer with fewer than two pore heights in that range (one sphere thick, e.g.
  /// coplanar spheres) or with a pressure not falling upwards has no bulk value (both stay 0).
  bool bulk_fit = false;
  double K_bulk = 0.0;
  double height_equivalent = 0.0;
  /// Largest per-pore continuity residual of the solve, over the imposed flux [-].
  double mass_residual = 0.0;
  std::size_t cells = 0, free_cells = 0, throats = 0;
  FlowTimings timings;
};

/// Imposes a uniform upward flux through the whole bottom of the packing meshed last in `flow`
/// (its current mesh: no new triangulation), solves, and returns K (Darcy: Q/(l s) = K Δp / H)
/// with the comparisons above. `radii` are those given to the last remesh. `flow` keeps the
/// uniform injection and its solution (for network()).
PermeabilityResult measure_permeability(FlowSolver& flow, std::span<const double> radii,
                                        double period_x, double period_z);

/// Same on a frozen packing: builds a FlowSolver, meshes it once and measures. The box's periodic
/// flags are used; its `top` is ignored (the top of the packing).
PermeabilityResult measure_permeability(std::span<const Vec3> centers,
                                        std::span<const double> radii, const FlowBox& box,
                                        const FlowParams& params);
/// The same in the periodic box period_x x period_z.
PermeabilityResult measure_permeability(std::span<const Vec3> centers,
                                        std::span<const double> radii, double period_x,
                                        double period_z, const FlowParams& params);

}  // namespace fluidize::pfv
