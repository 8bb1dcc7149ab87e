// The paper's normalisation of a localized-injection run (DESIGN.md "dimensionless groups").
//
//   σ'0  = (1 − n)(ρs − ρf) g H   reference vertical effective stress at the bottom [Pa]
//   q    = Q / s                   discharge per unit depth [m²/s] (band over the whole depth s)
//   q*   = q μ / (D² σ'0)
//   p*   = P / σ'0                 P = excess pressure at the inlet (the PFV solves excess pressure)
//   K    = κ0(n) D² / μ            hydraulic conductivity [m²/(Pa·s)]
//   q*_k = q / (K σ'0) = q* / κ0(n)
//
// (1 − n) H is the solid volume per unit bottom area, so σ'0 is also the buoyant weight of the bed
// per unit bottom area: sigma0_from_weight() uses that form, which depends on no choice of the
// porosity region or of the height definition.
#pragma once

#include <span>

namespace fluidize::coupling {

/// σ'0 from porosity, densities and height: (1 − n)(ρs − ρf) g H [Pa].
double sigma0(double porosity, double rho_s, double rho_f, double height);

/// σ'0 from the bed itself: (ρs − ρf) g Σ V_i / (l s) [Pa], V_i = 4/3 π r_i³.
double sigma0_from_weight(std::span<const double> radii, double rho_s, double rho_f,
                          double period_x, double period_z);

/// Kozeny–Carman coefficient κ0(n) = n³ / (180 (1 − n)²), so that K = κ0 D²/μ. 0 < n < 1.
double kozeny_carman_kappa0(double porosity);

/// Reference scales of one run; all positive.
struct Scales {
  double sigma0 = 0.0;     ///< σ'0 [Pa]
  double diameter = 0.0;   ///< mean grain diameter D [m]
  double viscosity = 0.0;  ///< μ [Pa·s]
  double depth = 0.0;      ///< s, depth of the band inlet (box period in z) [m]
  /// Calibration of Kozeny–Carman on the pore model: κ0 of the PFV (uniform-flux permeability of
  /// the initial packing) divided by κ0_KC of the initial porosity above the inlet. 1 = plain KC.
  double kc_factor = 1.0;

  /// Throws std::invalid_argument unless every field is finite and > 0.
  void check() const;
  /// q* of a total flux Q [m³/s].
  [[nodiscard]] double q_star(double Q) const;
  /// Total flux Q [m³/s] of a q*.
  [[nodiscard]] double flux(double q_star) const;
  /// p* of an excess pressure P [Pa].
  [[nodiscard]] double p_star(double P) const { return P / sigma0; }
  /// q*_k of a total flux Q with κ0 from `porosity` through Kozeny–Carman.
  [[nodiscard]] double qk_star(double Q, double porosity) const;
  /// q*_k with κ0 = kc_factor · κ0_KC(porosity): the PFV's own permeability, followed in time
  /// through the Kozeny–Carman porosity dependence.
  [[nodiscard]] double qk_pfv_star(double Q, double porosity) const { return qk_star(Q, porosity) / kc_factor; }
};

}  // namespace fluidize::coupling
