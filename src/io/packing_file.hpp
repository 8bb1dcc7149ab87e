// Packing files.
//
// fluidize packing v1 (what `fluidize deposit` writes and every later command reads):
//
//   # fluidize packing v1 period_x=<l> period_z=<s> [walls=x|z|xz]
//   x,y,z,radius
//   <x>,<y>,<z>,<r>          one row per sphere, metres, bottom at y = 0, y up (y >= 0.99 r:
//                            the elastic overlap of a settled layer with the bottom is allowed),
//   ...                      x in [0, l), z in [0, s)
//
// `walls=` (absent for the periodic box) names the axes bounded by walls at 0 and at the period
// instead of being periodic (Packing::periodic_x / periodic_z). Other lines starting with '#' are
// comments. Files written by other tools can be imported:
// YADE's text export (`x y z r` per line, whitespace separated, '#' comments; YADE usually has z
// up) with read_xyzr_text(), given the vertical axis and the periods.
#pragma once

#include <filesystem>
#include <string>

#include "core/packing.hpp"

namespace fluidize::io {

/// Reads a fluidize v1 packing. Throws InputError naming the file, line and value on bad input
/// (missing header, non-numeric or non-finite value, radius <= 0, period <= 0, sphere outside
/// the period or sunk into the bottom by more than 1 % of its radius).
Packing read_packing(const std::filesystem::path& path);

/// Limits of a packing a run can use (validate_packing): radii, their spread, the box and layer
/// size in mean diameters, the thickest empty slab under a sphere, and the overlap of two spheres
/// (a settled layer overlaps by ~0.1 % of a radius; a duplicated sphere by 200 %).
inline constexpr double kMinRadius = 1e-6, kMaxRadius = 10.0;  // m
inline constexpr double kMaxRadiusRatio = 10.0;
inline constexpr double kMaxSizeInDiameters = 1000.0;
inline constexpr double kMaxGapInDiameters = 10.0;
inline constexpr double kMaxOverlap = 0.05;  // fraction of the smaller radius

/// Checks a packing read from `file` (both readers call it): finite values, radii in
/// [kMinRadius, kMaxRadius] within a factor kMaxRadiusRatio, periods above twice the largest
/// diameter and below kMaxSizeInDiameters mean diameters, no sphere higher than that nor above an
/// empty slab of kMaxGapInDiameters, overlaps at most kMaxOverlap of the smaller radius. Throws
/// InputError naming the file, the sphere (1-based) and the rule.
void validate_packing(const Packing& p, const std::string& file);

/// Writes a fluidize v1 packing atomically (17 significant digits).
void write_packing(const std::filesystem::path& path, const Packing& packing);

/// Imports an `x y z r` text file. `up_axis` is 'x', 'y' or 'z' (the file's vertical axis); the
/// two other axes become fluidize's x and z in cyclic order (z up: file x -> x, file y -> z).
/// Coordinates are shifted so the lowest sphere bottom is at y = `bottom_gap` and wrapped into
/// [0, period). Periods <= 0 mean "use the horizontal extent of the centres plus one mean
/// diameter" (for walled packings, stated in the summary of the command that imports).
Packing read_xyzr_text(const std::filesystem::path& path, char up_axis, double period_x,
                       double period_z, double bottom_gap = 0.0);

/// Writes `x y z r` lines with z up (YADE's convention: file x = x, file y = z, file z = y;
/// 17 significant digits, atomically). The box is not in the file: read_xyzr_text(path, 'z', l, s)
/// reads it back (shifted so that the lowest sphere touches y = 0).
void write_xyzr_text(const std::filesystem::path& path, const Packing& packing);

}  // namespace fluidize::io
