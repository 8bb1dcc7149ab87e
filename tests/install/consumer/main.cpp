// Prints the installed fluidize's version and the closed-form inlet pressure of a band a* = 0.1,
// H/l = 0.6 at q*_k = 1 (a value of the library, so that linking is exercised).
#include <cstdio>

#include "analytic/band.hpp"
#include "core/version.hpp"
#include "coupling/schedule.hpp"

int main() {
  const auto b = fluidize::analytic::make_band(0.1, 0.6, 1.0);
  const auto levels = fluidize::coupling::ramp_levels(3.0, 1.0, false);
  std::printf("fluidize %s inlet_p_star %.6f levels %zu\n", fluidize::kVersion,
              fluidize::analytic::band_inlet_pressure(b), levels.size());
  return levels.size() == 3 ? 0 : 1;
}
