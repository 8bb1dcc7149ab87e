#include "pfv/params.hpp"

namespace fluidize::pfv {

const ParamTable<FlowParams>& fluid_table() {
  static const auto t =
      ParamTable<FlowParams>("fluid", "Pore fluid and pore-flow model.")
          .real("viscosity", &FlowParams::viscosity, "Pa s", positive(), "dynamic viscosity mu")
          .real("permeability_factor", &FlowParams::permeability_factor, "-", positive(),
                "factor on every throat conductance")
          .choice("solver", &FlowParams::solver, {{"cholmod", LinearSolver::cholmod}, {"pcg", LinearSolver::pcg}},
                  "pressure solver: Cholesky once per remesh + back-substitution, or warm-started PCG")
          .choice("factor_precision", &FlowParams::factor_precision,
                  {{"double", FactorPrecision::double_}, {"single", FactorPrecision::single}},
                  "cholmod: solve with the double factor, or with a float copy as the preconditioner of a "
                  "double conjugate gradient warm-started from the last pressure")
          .real("solve_tolerance", &FlowParams::solve_tolerance, "-", closed(1e-14, 1e-4),
                "factor_precision = single: a solve stops at the relative residual norm(b - A p) / norm(b) <= this "
                "and the global mass balance within this fraction (at most 1e-6) of the injected flux or volume rate")
          .real("pcg_tolerance", &FlowParams::pcg_tolerance, "-", open(0, 1), "pcg: relative residual")
          .real("ghost_band", &FlowParams::ghost_band, "D", closed(1, kGhostBandMax),
                "periodic ghost band of the pore model per side, in max diameters (widened at a remesh "
                "when too narrow, up to 40)");
  return t;
}

const ParamTable<FlowParams>& model_table() {
  static const auto t =
      ParamTable<FlowParams>("pfv", "Pore-flow model settings not read from scenarios.")
          .real("top_gap", &FlowParams::top_gap, "m", non_negative(),
                "gap between the packing top max(y + r) and the p = 0 plane")
          .real("g_min_ratio", &FlowParams::g_min_ratio, "-", open_closed(0, 1),
                "lower conductance clamp, times the mean conductance")
          .real("g_max_ratio", &FlowParams::g_max_ratio, "-", closed_open(1, std::numeric_limits<double>::infinity()),
                "upper conductance clamp, times the mean conductance")
          .choice("ordering", &FlowParams::ordering,
                  {{"metis", FillOrdering::metis}, {"geometric", FillOrdering::geometric}, {"amd", FillOrdering::amd}},
                  "fill-reducing ordering of the Cholesky factor")
          .real("ordering_reuse", &FlowParams::ordering_reuse, "-", closed(0, 1),
                "keep the last mesh's ordering for the pores that persist unless the fill grows by more "
                "than this fraction over the last fresh ordering (0: order afresh at every remesh)")
          .integer("pcg_max_iterations", &FlowParams::pcg_max_iterations, closed(1, 1e9),
                   "iteration cap of the PCG option")
          .integer("threads", &FlowParams::threads, closed(0, 256), "threads: OpenMP for the geometry and factorization, a thread team (two used) for the rates, solve and forces (0: OMP_NUM_THREADS)");
  return t;
}

std::optional<ParamViolation> check_params(const FlowParams& p) {
  if (auto v = fluid_table().check(p)) return v;
  return model_table().check(p);
}

}  // namespace fluidize::pfv
