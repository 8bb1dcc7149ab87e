#include "coupling/dimensionless.hpp"

#include <cmath>
#include <stdexcept>

#include "analytic/regime.hpp"
#include "core/constants.hpp"

namespace fluidize::coupling {

double sigma0(double porosity, double rho_s, double rho_f, double height) {
  return (1.0 - porosity) * (rho_s - rho_f) * kGravity * height;
}

double sigma0_from_weight(std::span<const double> radii, double rho_s, double rho_f,
                          double period_x, double period_z) {
  double v = 0.0;
  for (double r : radii) v += 4.0 / 3.0 * kPi * r * r * r;
  return (rho_s - rho_f) * kGravity * v / (period_x * period_z);
}

double kozeny_carman_kappa0(double porosity) {
  if (!(porosity > 0.0 && porosity < 1.0))
    throw std::invalid_argument("kozeny_carman_kappa0: porosity must be in (0, 1)");
  return analytic::kozeny_carman_kappa0(porosity);  // the analytic module's form, one definition
}

void Scales::check() const {
  for (double v : {sigma0, diameter, viscosity, depth, kc_factor})
    if (!(std::isfinite(v) && v > 0.0))
      throw std::invalid_argument("coupling::Scales: sigma0, diameter, viscosity, depth must be > 0");
}

double Scales::q_star(double Q) const {
  return (Q / depth) * viscosity / (diameter * diameter * sigma0);
}

double Scales::flux(double qs) const {
  return qs * diameter * diameter * sigma0 / viscosity * depth;
}

double Scales::qk_star(double Q, double porosity) const {
  return q_star(Q) / kozeny_carman_kappa0(porosity);
}

}  // namespace fluidize::coupling
