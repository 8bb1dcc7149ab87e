// Small layers for the measure tests: the smoke packing settled by the DEM under its buoyant
// weight (576 spheres, about 0.2 s), and the contact arrays of a System.
#pragma once

#include <filesystem>
#include <vector>

#include "core/packing.hpp"
#include "dem/system.hpp"
#include "io/packing_file.hpp"
#include "measure/particles.hpp"

namespace fluidize::measure::testing {

inline constexpr double kRhoS = 2230.0, kRhoF = 850.0, kG = 9.81;

inline Packing smoke_packing() {
  return io::read_packing(std::filesystem::path(FLUIDIZE_SOURCE_DIR) / "studies/inject/smoke_packing.csv");
}

inline dem::SystemConfig settle_config() {
  dem::SystemConfig sc;
  sc.density = kRhoS;
  sc.fluid_density = kRhoF;
  sc.gravity = kG;
  sc.contact.friction_deg = 30.0;
  sc.local_damping = 0.2;  // fast relaxation to rest; the statics does not depend on it
  return sc;
}

/// Contacts of a System as the arrays a snapshot holds.
struct Contacts {
  std::vector<std::int32_t> i, j;
  std::vector<Vec3> force, branch, point;
  explicit Contacts(const dem::System& sys) {
    for (const auto& c : sys.contacts()) {
      i.push_back(c.i);
      j.push_back(c.j);
      force.push_back(c.force);
      branch.push_back(c.branch);
      point.push_back(c.point);
    }
  }
  [[nodiscard]] ContactArrays view() const { return {i, j, force, point}; }
};

}  // namespace fluidize::measure::testing
