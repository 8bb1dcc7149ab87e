// Internal to the pfv module: the periodic pore mesh as plain arrays, produced by the CGAL
// triangulation (triangulation.cpp, the only file that includes CGAL) and consumed by the
// geometry and solver code (flow.cpp).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <vector>

#include "core/vec3.hpp"
#include "pfv/types.hpp"

namespace fluidize::pfv::detail {

inline constexpr int kBottom = -1;  ///< vertex id of the bottom wall (plane y = 0)
inline constexpr int kTop = -2;     ///< vertex id of the free-top plane (y = top)

/// Triangulator::build throws pfv::GhostBandTooNarrow (types.hpp) when the ghost band is too
/// narrow for the pores near the period boundaries; FlowSolver::remesh retries with a wider band.
using fluidize::pfv::GhostBandTooNarrow;

/// Base cells of the periodic regular triangulation. A cell is "base" when its lowest-id sphere
/// vertex is an original sphere (no periodic shift); every other copy of it is identified with it.
struct Mesh {
  std::vector<std::array<int, 4>> vertex;          ///< sphere id, or kBottom / kTop
  std::vector<std::array<std::int8_t, 4>> sx, sz;  ///< periodic shift of each vertex (periods)
  std::vector<std::array<int, 4>> neighbor;        ///< base cell across the facet opposite k
  /// Shift of that neighbour's actual copy relative to its base cell (periods).
  std::vector<std::array<std::int8_t, 4>> nsx, nsz;
  std::size_t vertices = 0;  ///< vertices of the triangulation (spheres + ghosts + 2 walls)
  std::size_t hidden = 0;    ///< inserted points hidden by the regular triangulation
  [[nodiscard]] std::size_t size() const { return vertex.size(); }
};

/// Owner of the CGAL triangulation of the last build (kept for is_valid()).
class Triangulator {
 public:
  Triangulator();
  ~Triangulator();
  Triangulator(Triangulator&&) noexcept;
  Triangulator& operator=(Triangulator&&) noexcept;

  /// Triangulates spheres (wrapped centres in [0, lx) x [0, lz)), their ghosts within `band` of
  /// the period boundaries, and two very large spheres standing for the planes y = 0 and
  /// y = top. Throws std::runtime_error if a base cell's neighbour has no base copy (band too
  /// narrow) or touches the infinite vertex.
  Mesh build(std::span<const Vec3> centers, std::span<const double> radii, double lx, double lz,
             double top, double band);
  [[nodiscard]] bool is_valid() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fluidize::pfv::detail
