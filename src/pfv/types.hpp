// The plain types shared by the pfv module's public header (flow.hpp) and its internal files
// (mesh, geometry, solver): parameters, inlet, the typed remesh error.
#pragma once

#include <stdexcept>

#include "core/constants.hpp"

namespace fluidize::pfv {

/// Linear solver for the pressure system.
enum class LinearSolver {
  cholmod,  ///< sparse Cholesky (CHOLMOD supernodal): factorize once per mesh, back-substitute
  pcg,      ///< Jacobi-preconditioned conjugate gradient, warm-started from the last pressure
};

/// Precision of the factor used by the CHOLMOD solver's solves. The factorization is always in
/// double; `single` keeps a float copy of it (the double values freed) and solves by conjugate
/// gradient in double preconditioned by that copy, warm-started from the last pressure, to
/// FlowParams::solve_tolerance (docs/pfv.md).
enum class FactorPrecision {
  double_,  ///< back-substitution with the double factor (the reference)
  single,   ///< float factor as the preconditioner of a double CG (half the bytes per pass)
};

/// Fill-reducing ordering of the CHOLMOD factorization.
enum class FillOrdering {
  metis,      ///< METIS nested dissection on the graph (best fill, slower analysis)
  geometric,  ///< nested dissection by coordinate bisection of the pore centres (fast analysis)
  amd,        ///< CHOLMOD's approximate minimum degree (measured against METIS in docs/pfv.md)
};

/// Widest periodic ghost band [max sphere diameters]: the top of FlowParams::ghost_band's range and
/// of the profile the triangulation widens to (docs/pfv.md, "Ghost band").
inline constexpr double kGhostBandMax = 40.0;

/// The retry of FlowSolver::remesh and power_cells when the triangulation throws
/// GhostBandTooNarrow (a pore wider than kGhostBandMax): the starting band is widened by this
/// factor, up to kGhostBandMax, before the error is passed on.
inline constexpr double kGhostBandGrowth = 1.5;

/// The next, wider band after `band` [max diameters], or 0 when `band` is already the widest.
inline double wider_ghost_band(double band) {
  if (band >= kGhostBandMax) return 0.0;
  const double next = band * kGhostBandGrowth;
  return next < kGhostBandMax ? next : kGhostBandMax;
}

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

/// Parameters of the flow model. Keys, units and ranges: pfv/params.hpp (fluid_table() for the
/// scenario keys, model_table() for the others); the FlowSolver constructor validates against
/// them (InputError otherwise).
struct FlowParams {
  double viscosity = kPaperViscosity;  ///< mu [Pa s]
  double permeability_factor = 1.0;    ///< multiplies every conductance [-]
  /// Starting width of the band of periodic ghost copies on each side, in max sphere diameters
  /// [-]. The triangulation widens it, slab by slab, wherever a base pore's orthosphere reaches
  /// further (docs/pfv.md, "Ghost band"), so the mesh does not depend on it; it only sets the
  /// work: 2.5 is what the paper layer (deposit_5000) needs, inserted in one pass.
  double ghost_band = 2.5;
  /// Extra gap between the top of the packing (max y + r) and the free-top plane [m].
  double top_gap = 0.0;
  /// Conductance clamp: every g is kept in [g_min_ratio, g_max_ratio] * mean(g) (YADE-like);
  /// lengths are at least 0.05 * mean facet radius; fluid area and hydraulic radius at least
  /// 1e-3 of the facet area and of the mean facet radius. See docs/pfv.md.
  double g_min_ratio = 1e-4;
  double g_max_ratio = 100.0;
  LinearSolver solver = LinearSolver::cholmod;
  FillOrdering ordering = FillOrdering::metis;
  /// Ordering kept across remeshes: the pores of the new mesh that existed in the last one
  /// (same four vertices) keep their place in the last factor's order, each new pore joins the
  /// lowest part of the last elimination tree that its neighbours allow (mapped_order,
  /// src/pfv/ordering.hpp), and the ordering above runs again only when that factor's fill
  /// exceeds the last fresh ordering's fill per unknown by more than this fraction [-]; 0 orders
  /// afresh at every remesh. Any ordering gives the same solution up to round-off; it changes
  /// only the fill and the time. Default 0.2, a calibration on the paper cycle's 216 meshes
  /// (docs/pfv.md, "Ordering kept across remeshes"): METIS + analysis 0.095 s CPU against the
  /// extra fill's cost until the next remesh (~190 solves at 0.9 ms per 2.33 M entries of L, one
  /// factorization at 0.037 s per 0.69 Gflop); 0.2 and 0.25 cost least (12.3 and 12.1 s per
  /// cycle against 18.9 s at 0.05), 0.2 with less fill (+7.5 % against +10 % on average).
  double ordering_reuse = 0.2;
  FactorPrecision factor_precision = FactorPrecision::single;
  /// FactorPrecision::single: a solve stops when ||b - A p||_2 <= tol ||b||_2 and the global mass
  /// balance |sum_i (b - A p)_i| <= min(tol, 1e-6) max(|sum Q_i|, |sum dV_i/dt|, 1e-4 ||b||_2).
  double solve_tolerance = 1e-5;
  double pcg_tolerance = 1e-10;  ///< relative residual of the PCG option
  int pcg_max_iterations = 20000;
  /// OpenMP threads of the geometry loops and of the back-substitution (which uses at most 2:
  /// the two halves of the elimination tree); 0 = the OpenMP default (OMP_NUM_THREADS). The
  /// results do not depend on it.
  int threads = 0;
};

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

/// The triangulation throws this when a pore near the period boundaries would need ghosts beyond
/// the widest band (kGhostBandMax max diameters: a very sparse packing); FlowSolver::remesh
/// retries from wider starting bands and passes it on when the widest one also fails.
struct GhostBandTooNarrow : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace fluidize::pfv
