// Power (Laguerre) cells of a sphere packing, as the dual of the regular triangulation that the
// pore network is built on. Public header of the pfv module beside flow.hpp: plain arrays in and
// out, no CGAL type.
//
// The power cell of sphere i is the set of points x of the box whose power |x - c_i|^2 - r_i^2
// to sphere i is not larger than to any other sphere (periodic images included). Its faces lie in
// the radical planes of neighbouring spheres; for touching spheres that plane is the tangent
// plane at the contact, so the cells tile the box and each cell holds its sphere (up to the lens
// of an overlap).
//
// Boundaries. The box is periodic in x (period_x) and z (period_z), or walled on an axis with
// FlowBox::periodic_x/z = false (walls at 0 and the period); the bottom plane y = 0, the free-top
// plane y = top and the lateral walls clip the cells (a wall is a plane; the radical plane of a
// sphere and a wall is taken to be the wall plane itself, which is the limit of the huge wall
// spheres of the triangulation). With the default top = max(y + r) the cells of the surface grains reach up to
// the plane through the highest sphere top: they include the void between the bumps of the free
// surface, so their porosity is high by construction (the artifact the paper notes for its free
// surface fringe). The cells therefore tile [0, period_x) x [0, top] x [0, period_z) exactly.
//
// Volumes by a signed "flag" decomposition of every base tetrahedron: for each sphere vertex a,
// edge ab, face abc and tetrahedron T = abcd, the tetrahedron (a, m_ab, c_abc, p_T) is counted
// with the sign of the orientation of (a, b, c, d); m_ab is the point of the radical plane of a, b
// nearest a (on the line ab), c_abc the point of the face's dual line nearest a (the power centre
// of the face in its plane), p_T the power centre of T. A wall vertex stands for its plane (its
// dual sets are intersected with the plane) and enters orientations as the direction towards the
// wall. The signs make the decomposition exact also when a centre lies outside its own cell.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "core/vec3.hpp"
#include "pfv/types.hpp"

namespace fluidize::pfv {

struct PowerCells {
  std::vector<double> volume;  ///< cell volume per sphere [m^3]; 0 for a sphere hidden by the
                               ///< regular triangulation (empty cell)
  std::vector<Vec3> centroid;  ///< cell centroid per sphere [m], unwrapped near the sphere's
                               ///< wrapped centre (may lie outside [0, period) by < a diameter)
  std::size_t hidden = 0;      ///< spheres with an empty cell
  std::size_t skipped = 0;     ///< tetrahedra with two facing planes (bottom and top, or the two
                               ///< walls of an axis: a layer one sphere thick); not counted, so
                               ///< the tiling is then short
  double top = 0.0;            ///< height of the top plane used [m]
  double ghost_band = 0.0;     ///< initial ghost band, in max diameters (the argument, or wider
                               ///< after a retry at the widest band: wider_ghost_band)
  std::size_t points = 0;      ///< points triangulated: spheres, ghosts and the planes
  int ghost_passes = 0;        ///< insertions until every base cell was certified (1: the initial band sufficed)
  double ghost_band_max = 0.0; ///< widest ghost band of the final profile, in max diameters
  double triangulate_s = 0.0;  ///< wall seconds of the triangulation
  double cells_s = 0.0;        ///< wall seconds of the flag sums
};

/// Power cells of `centers` (wrapped or not on a periodic axis; strictly between the walls on a
/// walled one) with `radii` in `box` (FlowBox: periods or wall distances, top plane (<= 0: max(y + r)),
/// walled axes). `ghost_band` in max diameters as FlowParams::ghost_band; it is
/// widened by the policy of FlowSolver::remesh (wider_ghost_band, types.hpp) when the
/// triangulation reports it too narrow. Throws
/// std::invalid_argument on mismatched sizes, fewer than 4 spheres, a radius <= 0 or a bad box.
PowerCells power_cells(std::span<const Vec3> centers, std::span<const double> radii,
                       const FlowBox& box, double ghost_band = 2.5);

/// The top plane power_cells() uses: box.top when > 0, else max(y + r) over the spheres (before
/// any work: for the callers that need it while the cells are built).
double power_cells_top(std::span<const Vec3> centers, std::span<const double> radii, const FlowBox& box);

}  // namespace fluidize::pfv
