// A packing: sphere centres and radii in a box periodic in x and z (or bounded by walls on either
// axis), bottom at y = 0, y up.
// This is the value every stage after deposition reads (file format: io/packing_file.hpp).
#pragma once

#include <vector>

#include "core/vec3.hpp"

namespace fluidize {

struct Packing {
  double period_x = 0.0;  ///< box width l along x [m]; x in [0, period_x)
  double period_z = 0.0;  ///< box depth s along z [m]; z in [0, period_z)
  /// false: the box has walls at x = 0 and x = period_x (the layer was made between them)
  bool periodic_x = true;
  bool periodic_z = true;  ///< false: walls at z = 0 and z = period_z
  std::vector<Vec3> centers;   ///< [m]
  std::vector<double> radii;   ///< [m]

  [[nodiscard]] std::size_t size() const { return centers.size(); }
};

}  // namespace fluidize
