// Per-particle fields of a packing: porosity from the particle's power (Laguerre) cell, and the
// Love–Weber effective stress from the contact forces.
//
// Porosity n_i = 1 − V_sphere,i / V_cell,i with the power cells of pfv/tessellation.hpp (the dual
// of the regular triangulation the pore model is built on; periodic in x and z, clipped by the
// bottom y = 0 and by the free-top plane — see that header for how the surface cells are bounded).
//
// Effective stress (Love–Weber), compressive positive:
//   M_i = − Σ_c sym(f_c ⊗ (x_c − x_i))   [N·m],   σ'_i = M_i / V_cell,i   [Pa],
// over the contacts c of particle i (other particles and walls), f_c the contact force ON i, x_c
// the contact point (minimum image across the periods). Only contact forces enter: the fluid
// forces are not intergranular. For a grain pressed on all sides f_c points towards its centre,
// so σ'_yy > 0 in a layer under its own weight. The tensor is symmetrised (its antisymmetric part
// is the net contact torque on the grain, zero at rest). Σ_i M_i / V_box is the mean
// intergranular stress of the box, so coarse-graining M (coarse.hpp) is consistent with the
// particle values.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/vec3.hpp"

namespace fluidize::measure {

/// Symmetric 3x3 tensor.
struct Sym3 {
  double xx = 0.0, yy = 0.0, zz = 0.0, xy = 0.0, xz = 0.0, yz = 0.0;
  Sym3& operator+=(const Sym3& o) {
    xx += o.xx; yy += o.yy; zz += o.zz; xy += o.xy; xz += o.xz; yz += o.yz;
    return *this;
  }
  [[nodiscard]] Sym3 scaled(double s) const { return {xx * s, yy * s, zz * s, xy * s, xz * s, yz * s}; }
};

/// Contacts as plain arrays (the snapshot's form; dem::System::contacts() gives the same data).
/// j < 0 is a wall (only i receives the force).
struct ContactArrays {
  std::span<const std::int32_t> i, j;
  std::span<const Vec3> force;  ///< force ON i [N]
  std::span<const Vec3> point;  ///< contact point [m]
};

/// Stress moment M_i = −Σ_c sym(f ⊗ (x_c − x_i)) of every particle [N m] (compressive positive).
/// The levers take the minimum image along a period > 0; a period <= 0 marks a walled axis.
/// Throws std::invalid_argument on inconsistent sizes or a particle index out of range.
std::vector<Sym3> stress_moments(std::span<const Vec3> positions, const ContactArrays& contacts,
                                 double period_x, double period_z);

/// The stress moments spread along the branches, for coarse-graining (Weinhart et al. 2012
/// spread each contact's f ⊗ l along its branch; here each half-branch from a centre to the
/// contact point is lumped at its midpoint, the one-point rule of that line integral):
/// point k = x_i + (x_c − x_i)/2 carries −sym(f_i ⊗ (x_c − x_i)). Σ_k moment_k = Σ_i M_i.
struct BranchMoments {
  std::vector<Vec3> point;
  std::vector<Sym3> moment;
};
BranchMoments branch_moments(std::span<const Vec3> positions, const ContactArrays& contacts,
                             double period_x, double period_z);

struct ParticleFields {
  std::vector<double> cell_volume;  ///< power cell volume [m^3] (0 for a hidden sphere)
  std::vector<Vec3> cell_centroid;  ///< [m]
  std::vector<double> porosity;     ///< 1 − V_sphere / V_cell (0 for a hidden sphere)
  std::vector<Sym3> moment;         ///< M_i [N m]
  std::vector<Sym3> stress;         ///< σ'_i = M_i / V_cell [Pa] (0 for a hidden sphere)
  std::size_t hidden = 0;           ///< spheres with an empty cell
  double top = 0.0;                 ///< top plane of the cells [m]
  double cells_s = 0.0;             ///< wall seconds: triangulation + cells
  double stress_s = 0.0;            ///< wall seconds: stress moments
};

/// Power cells, porosity and Love–Weber stress of every particle. `top` <= 0 means max(y + r);
/// `ghost_band` as pfv::FlowParams::ghost_band; a non-periodic axis has walls at 0 and its period.
ParticleFields particle_fields(std::span<const Vec3> positions, std::span<const double> radii,
                               const ContactArrays& contacts, double period_x, double period_z,
                               double top, double ghost_band = 2.5, bool periodic_x = true,
                               bool periodic_z = true);

/// Volume-weighted Laguerre porosity of the particles whose centre lies in the band
/// |x − x0| ≤ width/2 (periodic in x; period_x <= 0: no image), y_lo ≤ y ≤ y_hi:
/// 1 − Σ V_sphere / Σ V_cell.
/// NaN when no particle is selected.
double cell_porosity_in_band(std::span<const Vec3> positions, std::span<const double> radii,
                             std::span<const double> cell_volume, double period_x, double x0,
                             double width, double y_lo, double y_hi);

}  // namespace fluidize::measure
