// Physical and mathematical constants (SI units).
#pragma once

namespace fluidize {

inline constexpr double kPi = 3.14159265358979323846;
/// Standard gravity [m/s^2]; gravity acts along -y.
inline constexpr double kGravity = 9.81;

}  // namespace fluidize
