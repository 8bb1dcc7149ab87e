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

enum class PoreKind : std::uint8_t { interior = 0, bottom = 1, top = 2 };

struct Geometry {
  // pores
  std::vector<std::array<int, 4>> vertex;               ///< sphere ids (kBottom/kTop walls)
  std::vector<std::array<Vec3, 4>> volume_gradient;     ///< dV/dx_k (zero for walls)
  std::vector<Vec3> center;                             ///< weighted circumcentre
  std::vector<double> volume, fluid_volume;
  std::vector<PoreKind> kind;
  std::vector<std::array<Vec3, 3>> bottom_triangle;     ///< wall face (y = 0) of bottom pores
  std::vector<double> bottom_area;                      ///< its area (0 for other pores)
  // throats (each physical facet once, i < j as base pores)
  std::vector<std::array<int, 2>> throat_pore;
  std::vector<std::array<int, 3>> throat_sphere;        ///< facet spheres, -1 for a wall slot
  std::vector<std::array<Vec3, 3>> throat_force;        ///< force on sphere k per Pa of p_i - p_j
  std::vector<std::array<Vec3, 3>> throat_torque;       ///< torque per Pa of p_i - p_j
  std::vector<Vec3> throat_wall_force;                  ///< viscous share of the wall per Pa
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

/// Area of the triangle `tri` (points in the plane y = 0; x, z used) inside the aperture,
/// counting periodic images of the aperture (period lx along x, lz along z).
double aperture_area(const std::array<Vec3, 3>& tri, const Injection& inj, double lx, double lz);

/// Solid angle [sr] of the trihedron spanned by edge vectors a, b, c from a common apex
/// (Van Oosterom & Strackee 1983).
double solid_angle(const Vec3& a, const Vec3& b, const Vec3& c);

/// Weighted circumcentre (power centre) of four weighted points: equal power |x-p|^2 - w.
/// Returns false if the points are coplanar.
bool power_center(const std::array<Vec3, 4>& p, const std::array<double, 4>& w, Vec3& out);

/// Power centre of three weighted points constrained to the plane y = yw.
bool power_center_on_plane(const std::array<Vec3, 3>& p, const std::array<double, 3>& w,
                           double yw, Vec3& out);

/// Throat geometry of a polygonal facet (3 sphere centres, or 2 sphere centres and their
/// projections on a wall) between two pore centres.
struct ThroatGeometry {
  Vec3 area_vector;        ///< oriented like the caller's normal hint
  double area = 0;         ///< facet area
  std::array<double, 4> cross_section{};  ///< sphere cross-sections per polygon vertex
  double fluid_area = 0;   ///< area - sum cross sections (may be < 0 with overlaps)
  std::array<double, 4> solid_surface{};  ///< sphere surface inside the throat region
  double wall_surface = 0; ///< wall (plane) surface inside the throat region
  double fluid_volume = 0; ///< fluid volume of the throat region
  double hydraulic_radius = 0;
};
/// `pts`/`rad` of size 3 or 4 (rad <= 0 marks a wall projection point); `c1`, `c2` the pore
/// centres; `normal_hint` gives the orientation of area_vector.
ThroatGeometry throat_geometry(std::span<const Vec3> pts, std::span<const double> rad,
                               const Vec3& c1, const Vec3& c2, const Vec3& normal_hint);

}  // namespace fluidize::pfv::detail
