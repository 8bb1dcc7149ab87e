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

// Vertex ids of the planes bounding the box (each a huge sphere in the triangulation; the same
// codes as dem::ContactForce's walls). The lateral walls exist only on non-periodic axes.
inline constexpr int kBottom = -1;  ///< bottom wall, plane y = 0
inline constexpr int kTop = -2;     ///< free-top plane y = top
inline constexpr int kWallX0 = -3;  ///< lateral wall x = 0
inline constexpr int kWallX1 = -4;  ///< lateral wall x = lx
inline constexpr int kWallZ0 = -5;  ///< lateral wall z = 0
inline constexpr int kWallZ1 = -6;  ///< lateral wall z = lz
inline constexpr int kPlanes = 6;   ///< number of plane ids; plane index = -id - 1

/// Triangulator::build throws pfv::GhostBandTooNarrow (types.hpp) when the ghost band is too
/// narrow for the pores near the period boundaries; FlowSolver::remesh retries with a wider band.
using fluidize::pfv::GhostBandTooNarrow;

/// Base cells of the periodic regular triangulation. A cell is "base" when its lowest-id sphere
/// vertex is an original sphere (no periodic shift); every other copy of it is identified with it.
struct Mesh {
  std::vector<std::array<int, 4>> vertex;          ///< sphere id, or a plane id (kBottom ...)
  std::vector<std::array<std::int8_t, 4>> sx, sz;  ///< periodic shift of each vertex (periods)
  /// Base cell across the facet opposite k; -1 when that facet has only plane vertices (a box
  /// edge or corner: no area, no throat).
  std::vector<std::array<int, 4>> neighbor;
  /// Shift of that neighbour's actual copy relative to its base cell (periods).
  std::vector<std::array<std::int8_t, 4>> nsx, nsz;
  std::size_t vertices = 0;  ///< vertices of the triangulation (spheres + ghosts + 2 walls)
  std::size_t hidden = 0;    ///< inserted points hidden by the regular triangulation
  std::size_t inserted = 0;  ///< points inserted (spheres, ghosts, planes)
  int passes = 0;            ///< insertions until every base cell was certified (1: the first band sufficed)
  double band_min = 0.0;     ///< narrowest and widest ghost band of the final profile [m]
  double band_max = 0.0;
  [[nodiscard]] std::size_t size() const { return vertex.size(); }
};

/// Owner of the CGAL triangulation of the last build (kept for is_valid()).
class Triangulator {
 public:
  Triangulator();
  ~Triangulator();
  Triangulator(Triangulator&&) noexcept;
  Triangulator& operator=(Triangulator&&) noexcept;

  /// Triangulates spheres (centres in [0, lx) x [0, lz), wrapped on the periodic axes), their
  /// ghosts within `band` [m] of the boundaries of the periodic axes at first, and very large
  /// spheres standing for the planes y = 0 and y = top and, on each non-periodic axis, for the
  /// walls at 0 and lx (lz). The band is then widened, slab by slab of height one max diameter,
  /// until every base cell's orthosphere (with a max radius of margin) lies inside the ghosted
  /// region and every neighbour has a base copy: the base cells are then exactly those of the
  /// infinite periodic triangulation (docs/pfv.md, "Ghost band"). Throws GhostBandTooNarrow when
  /// that needs more than kGhostBandMax max diameters.
  Mesh build(std::span<const Vec3> centers, std::span<const double> radii, double lx, double lz,
             bool periodic_x, bool periodic_z, double top, double band);
  [[nodiscard]] bool is_valid() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fluidize::pfv::detail
