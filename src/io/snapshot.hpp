// Level-end snapshots of an injection run: what `fluidize measure` needs to read a level again
// (particles, contacts with their forces, pores with their pressures, box, scales, inlet).
//
// File format "fluidize-snapshot", version 1 (extension .snap), readable from Python with numpy
// alone (tools/plot/snapshot.py):
//
//   bytes 0-7    magic "FLZSNAP\n"
//   bytes 8-15   H, unsigned 64-bit little-endian: length of the JSON header in bytes (a multiple
//                of 8, padded with spaces)
//   bytes 16-    the JSON header (UTF-8):
//                  {"format": "fluidize-snapshot", "version": 1,
//                   "meta": {<scalars below, by field name>},
//                   "arrays": {<name>: {"dtype": "<f8" | "<i4", "shape": [n] | [n, 3],
//                                       "offset": <bytes from the start of the data block>}}}
//   bytes 16+H-  the data block: every array little-endian, row-major (C order), 8-byte aligned.
//
// Arrays (N spheres, M contacts, P pores; SI units):
//   position [N,3] m (wrapped into the periods), radius [N] m, velocity [N,3] m/s (mid-step),
//   mean_velocity [N,3] m/s and mean_speed [N] m/s (exponential moving averages over
//   velocity_window_s), mean_moment_diag / mean_moment_off [N,3] N m (the same average of the
//   particle's contact stress moment M = -sum sym(f x (x_c - x_i)): xx, yy, zz / xy, xz, yz),
//   fluid_force [N,3] N;
//   contact_i, contact_j [M] (j >= 0 another sphere with j > i; j < 0 a wall: -1 bottom, -2 lid,
//   -3/-4 walls x = 0 / x = l, -5/-6 walls z = 0 / z = s), contact_force [M,3] N (force ON i),
//   contact_branch [M,3] m (centre of j's image nearest i minus centre of i; for a wall, from the
//   centre to the plane), contact_point [M,3] m;
//   pore_center [P,3] m, pore_volume [P] m^3, pore_pressure [P] Pa (excess pressure),
//   pore_kind [P] (0 interior, 1 bottom, 2 free top with p = 0).
// Written atomically (temporary name, then rename); a reader checks the magic, the version, every
// meta key and every array's dtype and size, and names the file and the field on failure.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace fluidize::io {

inline constexpr int kSnapshotVersion = 1;

struct Snapshot {
  // --- the level -------------------------------------------------------------------------------
  int level = -1;            ///< level index; -1 = start of the run (after the settle, Q = 0)
  int direction = 0;         ///< +1 up, -1 down, 0 flat (as levels.csv)
  double time_s = 0.0;       ///< simulated time [s]
  double q_star = 0.0, Q = 0.0;         ///< flux of the level (q*, m^3/s)
  double p_star = 0.0, p_inlet_pa = 0.0;  ///< level mean inlet pressure (last window)
  double p_star_std = 0.0;              ///< its standard deviation over the window, / sigma'0
  double qk_star = 0.0, qk_pfv_star = 0.0;  ///< q*_k with Kozeny-Carman K and with the PFV K
  double porosity = 0.0;     ///< slab porosity of the band above the inlet (levels.csv)
  double height = 0.0;       ///< bed height (mean of column tops) [m]
  // --- box -------------------------------------------------------------------------------------
  double period_x = 0.0, period_z = 0.0;  ///< l, s [m]: the periods, or the wall distances
  bool periodic_x = true, periodic_z = true;  ///< false: walls at 0 and the period (meta, optional:
                                              ///< absent means periodic)
  double top = 0.0;          ///< free-top plane of the pore model [m]
  // --- scales and materials --------------------------------------------------------------------
  double sigma0 = 0.0;       ///< sigma'0 = buoyant weight per bottom area [Pa]
  double diameter = 0.0;     ///< mean diameter D [m]
  double viscosity = 0.0;    ///< mu [Pa s]
  double density = 0.0, fluid_density = 0.0, gravity = 0.0;  ///< rho_s, rho_f [kg/m^3], g [m/s^2]
  double kappa0_pfv = 0.0;   ///< K mu / D^2 of the initial layer by the pore model [-]
  // --- inlet -----------------------------------------------------------------------------------
  std::string shape = "band";  ///< band | disc
  double x0 = 0.0, z0 = 0.0;   ///< inlet centre [m]
  double width = 0.0;          ///< band width a or disc diameter d [m]
  double velocity_window_s = 0.0;  ///< time constant of mean_velocity / mean_speed [s]
  /// The band above the inlet of the levels.csv porosity: width, and the layers left out at the
  /// bottom and below the bed top [m].
  double region_width = 0.0, exclude_bottom = 0.0, exclude_top = 0.0;
  // --- particles -------------------------------------------------------------------------------
  std::vector<Vec3> position, velocity, mean_velocity, fluid_force;
  std::vector<Vec3> mean_moment_diag, mean_moment_off;
  std::vector<double> radius, mean_speed;
  // --- contacts --------------------------------------------------------------------------------
  std::vector<std::int32_t> contact_i, contact_j;
  std::vector<Vec3> contact_force, contact_branch, contact_point;
  // --- pores -----------------------------------------------------------------------------------
  std::vector<Vec3> pore_center;
  std::vector<double> pore_volume, pore_pressure;
  std::vector<std::int32_t> pore_kind;

  [[nodiscard]] std::size_t spheres() const { return position.size(); }
  [[nodiscard]] std::size_t contacts() const { return contact_i.size(); }
  [[nodiscard]] std::size_t pores() const { return pore_center.size(); }
};

/// Writes `s` atomically. Throws std::runtime_error on inconsistent array sizes, a non-finite
/// value or an I/O error.
void write_snapshot(const std::filesystem::path& path, const Snapshot& s);

/// Reads a snapshot. Throws InputError naming the file and what is wrong (not a snapshot, other
/// version, missing key, bad array).
Snapshot read_snapshot(const std::filesystem::path& path);

}  // namespace fluidize::io
