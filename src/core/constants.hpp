// Physical and mathematical constants (SI units).
#pragma once

namespace fluidize {

inline constexpr double kPi = 3.14159265358979323846;
/// Standard gravity [m/s^2]; gravity acts along -y.
inline constexpr double kGravity = 9.81;

// The paper's reference materials (DESIGN.md "Reference particle configuration"), the defaults
// of the modules that need them.
inline constexpr double kPaperGrainDensity = 2230.0;  ///< rho_s [kg/m^3]
inline constexpr double kPaperFluidDensity = 850.0;   ///< rho_f [kg/m^3]
inline constexpr double kPaperViscosity = 0.0183;     ///< mu [Pa s]

}  // namespace fluidize
