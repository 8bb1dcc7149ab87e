// Internal to the pfv module: per-pore and per-throat geometry of a mesh, and the small
// geometric kernels it is made of (plain functions, unit-tested alone in tests/pfv).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/vec3.hpp"
#include "pfv/types.hpp"
#include "pfv/mesh.hpp"

namespace fluidize::pfv::detail {

/// interior: no bottom face and not on the free top; bottom: has a face on y = 0 (the injection
/// and the bottom force use those faces); top: touches the free-top plane (p = 0). Pores against
/// the lateral walls only are interior.
enum class PoreKind : std::uint8_t { interior = 0, bottom = 1, top = 2 };

/// A box plane: coordinate `axis` (0 x, 1 y, 2 z) equal to `pos`; the pores lie on the side
/// where sigma * (coordinate - pos) > 0.
struct Plane {
  int axis = 1;
  double pos = 0.0;
  double sigma = 1.0;
};
/// The six planes indexed by -id - 1 (kBottom, kTop, kWallX0, kWallX1, kWallZ0, kWallZ1).
std::array<Plane, kPlanes> box_planes(double lx, double lz, double top);
inline int plane_index(int id) { return -id - 1; }

/// The face of a pore on a bottom or lateral wall (faces on the free top are not kept).
struct WallFace {
  int pore = 0;
  int wall = 0;                 ///< plane id (kBottom, kWallX0, ...)
  double area = 0.0;            ///< [m^2]
  std::array<Vec3, 4> poly{};   ///< the face polygon in the plane (3 or 4 corners)
  int corners = 0;
};

struct Geometry {
  // pores
  std::vector<std::array<int, 4>> vertex;               ///< sphere ids or plane ids
  std::vector<std::array<Vec3, 4>> volume_gradient;     ///< dV/dx_k (zero for planes)
  std::vector<Vec3> center;                             ///< weighted circumcentre
  std::vector<std::array<Vec3, 4>> corner;              ///< tetrahedron corners (output; PoreNetwork)
  std::vector<double> volume, fluid_volume;
  std::vector<PoreKind> kind;
  std::vector<WallFace> wall_face;                      ///< in pore order
  // throats (each physical facet once, i < j as base pores)
  std::vector<std::array<int, 2>> throat_pore;
  std::vector<std::array<int, 3>> throat_sphere;        ///< facet spheres, -1 for a wall slot
  std::vector<std::array<Vec3, 3>> throat_force;        ///< force on sphere k per Pa of p_i - p_j
  std::vector<std::array<Vec3, 3>> throat_torque;       ///< torque per Pa of p_i - p_j
  /// Viscous share of up to two walls per Pa of p_i - p_j (the walls' plane ids in
  /// throat_wall, 0 for an empty slot).
  std::vector<std::array<Vec3, 2>> throat_wall_force;
  std::vector<std::array<std::int8_t, 2>> throat_wall;
  std::vector<double> conductance;                      ///< g (clamped) [m^3/(Pa s)]
  std::vector<double> area, fluid_area, hydraulic_radius, length;  ///< before clamping
  std::vector<std::uint8_t> throat_periodic;
  std::size_t clamped = 0;  ///< conductances changed by the clamp

  [[nodiscard]] std::size_t pores() const { return vertex.size(); }
  [[nodiscard]] std::size_t throats() const { return throat_pore.size(); }
};

Geometry build_geometry(const Mesh& mesh, std::span<const Vec3> centers,
                        std::span<const double> radii, double lx, double lz, double top,
                        const FlowParams& params);

/// Area of the convex polygon `poly` (points in the plane y = 0; x, z used) inside the aperture,
/// counting the periodic images of the aperture along the periodic axes (period lx along x, lz
/// along z).
double aperture_area(std::span<const Vec3> poly, const Injection& inj, double lx, double lz,
                     bool periodic_x = true, bool periodic_z = true);

/// Solid angle [sr] of the trihedron spanned by edge vectors a, b, c from a common apex
/// (Van Oosterom & Strackee 1983).
double solid_angle(const Vec3& a, const Vec3& b, const Vec3& c);

/// out[i] = atan2(y[i], x[i]) for i < n, a branch-free polynomial that vectorizes (within a few
/// ulp of std::atan2; the geometry's angles go through it, docs/benchmarks.md, issue 14).
void atan2_batch(const double* y, const double* x, double* out, std::size_t n);

/// Weighted circumcentre (power centre) of four weighted points: equal power |x-p|^2 - w.
/// Returns false if the points are coplanar.
bool power_center(const std::array<Vec3, 4>& p, const std::array<double, 4>& w, Vec3& out);

/// Power centre of three weighted points constrained to the plane y = yw.
bool power_center_on_plane(const std::array<Vec3, 3>& p, const std::array<double, 3>& w,
                           double yw, Vec3& out);

/// Power centre of n = 3, 2 or 1 weighted points constrained to 4 - n mutually perpendicular
/// box planes (coordinate planes[k].axis = planes[k].pos): equal power to every point. With one
/// point it is the box corner. Returns false if the points are degenerate in the free axes.
bool power_center_on_planes(std::span<const Vec3> p, std::span<const double> w,
                            std::span<const Plane> planes, Vec3& out);

/// Throat geometry of a polygonal facet (3 sphere centres, or 2 sphere centres and their
/// projections on a wall) between two pore centres.
struct ThroatGeometry {
  Vec3 area_vector;        ///< oriented like the caller's normal hint
  double area = 0;         ///< facet area
  std::array<double, 4> cross_section{};  ///< sphere cross-sections per polygon vertex
  double fluid_area = 0;   ///< area - sum cross sections (may be < 0 with overlaps)
  std::array<double, 4> solid_surface{};  ///< sphere surface inside the throat region
  double wall_surface = 0; ///< wall (plane) surface inside the throat region
  std::array<double, kPlanes> plane_surface{};  ///< the same per plane (index -id - 1)
  double fluid_volume = 0; ///< fluid volume of the throat region
  double hydraulic_radius = 0;
};
/// `pts`/`rad` of size 3 or 4 (rad <= 0 marks a wall projection point); `c1`, `c2` the pore
/// centres; `normal_hint` gives the orientation of area_vector. `on_plane` (empty, or one mask
/// per point: bit i set when the point lies on plane index i of `planes`) locates the pyramid
/// faces lying on a plane: an edge between two points on the same plane, with an apex on it.
ThroatGeometry throat_geometry(std::span<const Vec3> pts, std::span<const double> rad,
                               const Vec3& c1, const Vec3& c2, const Vec3& normal_hint,
                               std::span<const std::uint8_t> on_plane = {},
                               const std::array<Plane, kPlanes>* planes = nullptr);

}  // namespace fluidize::pfv::detail
