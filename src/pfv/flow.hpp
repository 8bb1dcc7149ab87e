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

#include <array>
#include <cstddef>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/params.hpp"
#include "core/vec3.hpp"

namespace fluidize::pfv {

/// Linear solver for the pressure system.
enum class LinearSolver {
  cholmod,  ///< sparse Cholesky (CHOLMOD supernodal): factorize once per mesh, back-substitute
  pcg,      ///< Jacobi-preconditioned conjugate gradient, warm-started from the last pressure
};

/// Fill-reducing ordering of the CHOLMOD factorization.
enum class FillOrdering {
  metis,      ///< METIS nested dissection on the graph (best fill, slower analysis)
  geometric,  ///< nested dissection by coordinate bisection of the pore centres (fast analysis)
};

/// Parameters of the flow model (validated by the FlowSolver constructor; InputError otherwise).
struct FlowParams {
  double viscosity = 0.0183;         ///< mu [Pa s], > 0
  double permeability_factor = 1.0;  ///< multiplies every conductance [-], > 0
  /// Width of the band of periodic ghost copies on each side, in max sphere diameters [-],
  /// in [1, 10]. Too narrow a band is detected at remesh (GhostBandTooNarrow).
  double ghost_band = 2.5;
  /// Extra gap between the top of the packing (max y + r) and the free-top plane [m], >= 0.
  double top_gap = 0.0;
  /// Conductance clamp: every g is kept in [g_min_ratio, g_max_ratio] * mean(g) (YADE-like);
  /// lengths are at least 0.05 * mean facet radius; fluid area and hydraulic radius at least
  /// 1e-3 of the facet area and of the mean facet radius. See docs/pfv.md.
  double g_min_ratio = 1e-4;
  double g_max_ratio = 100.0;
  LinearSolver solver = LinearSolver::cholmod;
  FillOrdering ordering = FillOrdering::metis;
  double pcg_tolerance = 1e-10;  ///< relative residual of the PCG option, in (0, 1)
  int pcg_max_iterations = 20000;
  /// OpenMP threads of the geometry loops and of the back-substitution (which uses at most 2:
  /// the two halves of the elimination tree); 0 = the OpenMP default (OMP_NUM_THREADS). The
  /// results do not depend on it.
  int threads = 0;
};

/// The documented specs of FlowParams' numeric fields (section "flow": key, unit, default,
/// range, meaning), used by the constructor's validation and available to scenario schemas
/// and docs (schema_markdown).
ParamSection flow_param_section();

/// Box of the flow domain.
struct FlowBox {
  double period_x = 0.0;  ///< [m] > 0; x in [0, period_x): the period, or the wall distance
  double period_z = 0.0;  ///< [m] > 0; z in [0, period_z): the period, or the wall distance
  /// Height of the free top plane [m]. <= 0 means "max(y + r) + FlowParams::top_gap".
  double top = 0.0;
  /// Periodic along x; false: impermeable walls at x = 0 and x = period_x (every sphere centre
  /// strictly between them).
  bool periodic_x = true;
  bool periodic_z = true;  ///< the same along z
};

/// The walls that receive a fluid force (the lateral ones exist on non-periodic axes only).
enum class Wall { bottom, x0, x1, z0, z1 };

enum class Aperture {
  none,     ///< no injection (Q ignored)
  uniform,  ///< the whole bottom (permeability measurement)
  band,     ///< |x - x0| < width/2 over the whole depth (periodic in x)
  disc,     ///< (x - x0)^2 + (z - z0)^2 < (width/2)^2 (images across the periodic axes counted)
};

/// Injected flux through the bottom, distributed over the bottom pores in proportion to the
/// area of their bottom face inside the aperture.
struct Injection {
  Aperture shape = Aperture::none;
  double x0 = 0.0;     ///< aperture centre x [m]
  double z0 = 0.0;     ///< aperture centre z [m] (disc only)
  double width = 0.0;  ///< band width a, or disc diameter d [m]
  double flux = 0.0;   ///< total volume flux Q [m^3/s] (>= 0 upward into the bed)
};

/// FlowSolver::remesh throws this when the band of periodic ghost copies stays too narrow for the
/// pores near the period boundaries after its own retries (each 1.6x wider, three times): the
/// caller may widen FlowParams::ghost_band and remesh again.
struct GhostBandTooNarrow : std::runtime_error {
  using std::runtime_error::runtime_error;
};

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
  double factor_flops = 0.0;   ///< flops of the numeric factorization
};

/// Mass balance of the last solve [m^3/s]: injected = outflow_top + sum dV/dt (to round-off).
struct MassBalance {
  double injected = 0.0;       ///< sum Q_i
  double outflow_top = 0.0;    ///< sum of throat fluxes into p = 0 pores
  double volume_rate = 0.0;    ///< sum dV_i/dt over free pores
  double max_residual = 0.0;   ///< max_i |sum_j g_ij (p_i - p_j) + dV_i/dt - Q_i|
};

/// The pore network for output (VTK) and measurement: pores and throats in flat arrays.
struct PoreNetwork {
  std::vector<Vec3> pore_center;       ///< weighted circumcentre (on the plane for wall pores)
  std::vector<double> pore_volume;     ///< total volume [m^3]
  std::vector<double> pore_fluid_volume;
  std::vector<double> pore_pressure;   ///< [Pa]
  std::vector<int> pore_kind;          ///< 0 interior, 1 bottom, 2 top (p = 0)
  std::vector<std::array<int, 2>> throat_pores;  ///< pore ids (i, j); j may be a periodic image
  std::vector<double> throat_conductance;        ///< g [m^3/(Pa s)]
  std::vector<double> throat_flux;               ///< g (p_i - p_j) [m^3/s], i -> j
  std::vector<bool> throat_periodic;             ///< true if i and j are drawn across a period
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
  void remesh(std::span<const Vec3> centers, std::span<const double> radii, const FlowBox& box);

  /// Sets the injection (may be called before or after remesh; redistributes Q over pores).
  void set_injection(const Injection& injection);

  /// Pore volume rates from the sphere velocities [m/s] (size = number of spheres), using the
  /// geometry of the last remesh. Zero velocities give a steady (frozen packing) solve.
  void set_velocities(std::span<const Vec3> velocities);
  /// Sets every pore volume rate to zero (frozen packing).
  void clear_volume_rates();

  /// Solves for the pore pressures; returns them (size = pores()).
  const std::vector<double>& solve();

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
  double porosity = 0.0;   ///< from the pores
  double inlet_pressure = 0.0;  ///< Δp [Pa]
  double height = 0.0;     ///< top plane height H [m]
  /// Bulk values from a linear fit of the pore pressure p(y) over 0.2 H < y < 0.7 H (away from
  /// the wall and the loose top layer): K_bulk = q / |dp/dy|, and the height where the fit
  /// reaches p = 0 (the equivalent free-surface height of a homogeneous layer).
  double K_bulk = 0.0;
  double height_equivalent = 0.0;
  std::size_t cells = 0, throats = 0;
  FlowTimings timings;
};

/// Imposes a uniform upward flux through the whole bottom of a frozen packing, solves, and
/// returns K (Darcy: Q/(l s) = K Δp / H). The box's periodic flags are used; its `top` is
/// ignored (the top of the packing).
PermeabilityResult measure_permeability(std::span<const Vec3> centers,
                                        std::span<const double> radii, const FlowBox& box,
                                        const FlowParams& params);
/// The same in the periodic box period_x x period_z.
PermeabilityResult measure_permeability(std::span<const Vec3> centers,
                                        std::span<const double> radii, double period_x,
                                        double period_z, const FlowParams& params);

}  // namespace fluidize::pfv
