// A pore network as flat arrays: what the pore-flow model (pfv::FlowSolver::network) gives for
// output and measurement, and what io::write_network_vtp writes. Plain data, SI units.
#pragma once

#include <array>
#include <vector>

#include "core/vec3.hpp"

namespace fluidize {

struct PoreNetwork {
  std::vector<Vec3> pore_center;       ///< weighted circumcentre (on the plane for wall pores) [m]
  std::vector<double> pore_volume;     ///< total volume [m^3]
  std::vector<double> pore_fluid_volume;  ///< fluid part of it [m^3]
  std::vector<double> pore_pressure;   ///< excess pressure [Pa]
  std::vector<int> pore_kind;          ///< 0 interior, 1 bottom, 2 top (p = 0)
  /// The four corners of each pore's tetrahedron [m]: the sphere centres (periodic copies where
  /// the pore crosses a period), and for a box plane the projection of the pore centre on it.
  std::vector<std::array<Vec3, 4>> pore_corner;
  std::vector<std::array<int, 2>> throat_pores;  ///< pore ids (i, j); j may be a periodic image
  std::vector<double> throat_conductance;        ///< g [m^3/(Pa s)]
  std::vector<double> throat_flux;               ///< g (p_i - p_j) [m^3/s], i -> j
  std::vector<bool> throat_periodic;             ///< true if i and j are drawn across a period
  double top = 0.0;                              ///< height of the free-top plane [m]
};

}  // namespace fluidize
