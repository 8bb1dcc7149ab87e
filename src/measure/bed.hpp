// Bulk measurements of a granular layer used by the coupled runs: the solid volume and porosity of
// a band-shaped region (the column above a band inlet), and the bed height. Plain functions over
// sphere centres and radii in the project's box (periodic in x and z, bottom at y = 0, y up).
//
// Porosity here is the volume definition n = 1 − V_solid / V_region with the exact part of each
// sphere that lies inside the region (not the per-particle Laguerre porosity, which needs the
// triangulation of the pfv module).
#pragma once

#include <span>

#include "core/vec3.hpp"

namespace fluidize::measure {

/// A region periodic in x, spanning the whole depth in z: |x − x0| ≤ width/2 (x taken modulo the
/// period), y_lo ≤ y ≤ y_hi.
struct BandRegion {
  double x0 = 0.0;     ///< band centre [m]
  double width = 0.0;  ///< band width [m], 0 < width ≤ period_x
  double y_lo = 0.0;   ///< bottom of the region [m]
  double y_hi = 0.0;   ///< top of the region [m], > y_lo
};

/// Volume of the part of the sphere (centre c, radius r) inside the slab x ∈ [xa, xb],
/// y ∈ [ya, yb] (all z). Closed form when the slab spans the sphere in x; otherwise Gauss–Legendre
/// quadrature in the polar angle, split where a slab edge is tangent to a slice (relative error
/// below 1e-9 in the tests against spherical caps).
double sphere_slab_volume(const Vec3& c, double r, double xa, double xb, double ya, double yb);

/// Solid volume inside `region` (periodic images in x counted). period_x > 0.
double band_solid_volume(std::span<const Vec3> centers, std::span<const double> radii,
                         double period_x, const BandRegion& region);

/// Porosity of `region` over the depth `period_z`: 1 − V_solid / (width · period_z · (y_hi − y_lo)).
double band_porosity(std::span<const Vec3> centers, std::span<const double> radii,
                     double period_x, double period_z, const BandRegion& region);

/// Bed height [m]: the box is split into columns of about `column` × `column` in x and z (at least
/// one per axis); in each column holding at least one centre, the top is the highest y + r of its
/// spheres; the height is the mean of those tops. Robust to a single ejected grain, unlike max(y+r).
double bed_height(std::span<const Vec3> centers, std::span<const double> radii, double period_x,
                  double period_z, double column);

/// Mean diameter 2 mean(r) [m] (0 for no sphere).
double mean_diameter(std::span<const double> radii);

/// Porosity of the horizontal slab y ∈ [y0, y1] over the whole box: 1 − (sphere volume inside
/// the slab, exact spherical caps) / (period_x · period_z · (y1 − y0)). NaN unless y1 > y0.
double slab_porosity(std::span<const Vec3> centers, std::span<const double> radii, double period_x,
                     double period_z, double y0, double y1);

/// Porosity of a layer excluding one mean diameter at the bottom and one below the surface, the
/// surface being bed_height() with columns of one mean diameter (the deposit's `porosity`).
double layer_porosity(std::span<const Vec3> centers, std::span<const double> radii,
                      double period_x, double period_z);

}  // namespace fluidize::measure
