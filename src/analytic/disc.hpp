// 3D closed form beyond the paper: a walled box L x S x H (no-flux walls x = 0, L and z = 0, S,
// no-flux bottom except a disc orifice of diameter d centred at (L/2, 0, S/2) where the upward
// Darcy flux density is Q / (pi d^2 / 4); p = 0 on the free top y = H). Physical units (SI).
//
// Double cosine series (even modes only, by symmetry of the centred disc):
//   p = Q/(K L S) (H - y) + sum' Q/(K L S) * 2 J1(k R)/(k R) * cos(kx X) cos(kz Z)
//                                     * sinh(k (H - y)) / (k cosh(k H)),
// over the lattice kx = 2 pi i / L, kz = 2 pi j / S, (i, j) in Z^2 \ {0}, k = |(kx, kz)|,
// X = x - L/2, Z = z - S/2, R = d/2. On the axis the series converges slowly at y = 0 (terms
// ~ k^-5/2); axis values are therefore summed with a smooth spectral split: the high-k part is
// replaced by its integral (exact to exponentially small terms because the images of the disc
// are far away), whose bulk is the half-space disc field (w/K)(sqrt(R^2 + y^2) - y).
#pragma once

#include <vector>

#include "core/constants.hpp"

namespace fluidize::analytic {

/// Box, orifice and materials; `make_disc_setup` validates and derives K and sigma'_0.
struct DiscSetup {
  double L = 0.20;          ///< box width along x [m], > 0
  double S = 0.08;          ///< box depth along z [m], > 0
  double H = 0.12;          ///< layer height [m], > 0
  double d = 0.014;         ///< orifice diameter [m], in (0, min(L, S))
  double D = 0.005;         ///< bead diameter [m], > 0
  double porosity = 0.365;  ///< n [-], in (0, 1)
  double rho_s = kPaperGrainDensity;  ///< solid density [kg/m^3]
  double rho_f = kPaperFluidDensity;  ///< fluid density [kg/m^3], < rho_s
  double mu = kPaperViscosity;        ///< dynamic viscosity [Pa s], > 0
  double kappa0 = -1.0;     ///< K mu / D^2 [-]; < 0 means Kozeny-Carman n^3/(180 (1-n)^2)
  // Derived by make_disc_setup:
  double K = 0.0;       ///< hydraulic conductivity kappa0 D^2 / mu [m^2/(Pa s)]
  double sigma0 = 0.0;  ///< sigma'_0 = (1 - n)(rho_s - rho_f) g H [Pa]
};

/// Validates `s` (InputError naming the field, value and range) and fills K and sigma0.
DiscSetup make_disc_setup(DiscSetup s);

struct DiscThresholds {
  double cavity_Q;    ///< flow rate [m^3/s] at which sigma'* first reaches 0 (on the axis)
  double cavity_y;    ///< height [m] of that first point
  double chimney_Q;   ///< flow rate [m^3/s] at which the axis is fluidized inlet to surface
  double inlet_unit;  ///< p at the orifice centre per unit Q [Pa s/m^3]
};

/// The solution for one setup; the lattice of modes is built once at construction.
class DiscModel {
 public:
  explicit DiscModel(const DiscSetup& setup);  ///< validates via make_disc_setup
  [[nodiscard]] const DiscSetup& setup() const { return s_; }

  /// Excess pressure on the axis per unit flow rate, p(L/2, y, S/2) / Q [Pa s/m^3], y in [0, H].
  [[nodiscard]] double axis_unit(double y) const;
  /// -dp/dy at the surface on the axis per unit Q [Pa s/m^4].
  [[nodiscard]] double top_slope_unit() const;
  /// Excess pressure [Pa] at (x, y, z) for flow rate Q [m^3/s]; direct series (needs y > 0 off
  /// the axis; the axis uses axis_unit). Truncation below 1e-12 relative.
  [[nodiscard]] double pressure(double Q, double x, double y, double z) const;
  /// Thresholds along the axis (exact ratios of the linear-in-Q field).
  [[nodiscard]] DiscThresholds thresholds() const;
  /// Cavity height Hc [m] at flow rate Q (highest axis point connected to the orifice with
  /// sigma'* >= 0; 0 if the orifice centre is not fluidized, H at the chimney).
  [[nodiscard]] double cavity_height(double Q) const;

 private:
  struct Mode {
    double k, phi_over_k, window;
  };
  DiscSetup s_;
  double k1_, k2_;
  std::vector<Mode> modes_;  // lattice modes with k <= max(k2, 40/H)
  double window_integral_nodes_h_ = 0.0;
  std::vector<double> wk_nodes_, wk_weights_;  // quadrature of the windowed half-space integral
};

}  // namespace fluidize::analytic
