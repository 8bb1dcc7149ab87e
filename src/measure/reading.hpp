// The paper's reading of a level: fluidized zone, cavity height, regime, bubbling; and the cheap
// column measure that `inject` records in series.csv to see bubbles rise.
//
// Fluidized zone (the paper's criterion, section "Numerical simulations"): a grid cell is fluidized
// where the coarse-grained vertical effective stress has dropped below `threshold` (paper: 0.1)
// times its value in the static state at the start of the run, σ'_yy < threshold σ'_yy,0, at the
// same place. Near the free surface σ'_yy,0 itself goes to zero and the ratio means nothing, so
// rows above H − margin (H the level's bed height) are not evaluated.
// Cavity height H_c: the highest cell centre of the fluidized cells connected (4-neighbour,
// periodic in x unless the grid is walled) to a fluidized cell of the bottom row inside the aperture.
// Chimney: the paper's statement "σ'* < 0.1 in every point located vertically between the free
// surface and the inlet", with σ'* = σ'_yy / σ'0 normalised by the bottom reference σ'0 (which
// also holds in the surface layer of a static bed, where the ratio to σ'_yy,0 means nothing):
// the cells that are fluidized or have σ'_yy < threshold σ'0 connect the inlet's fluidized
// cells to the top row of the bed (the last row with its centre below H). Then H_c = H.
// Regime: static/expansion (no fluidized cell at the inlet, H_c = 0), cavity (0 < H_c < H),
// chimney (H_c = H).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/vec3.hpp"
#include "measure/coarse.hpp"

namespace fluidize::measure {

enum class Regime : int { static_expansion = 0, cavity = 1, chimney = 2 };
const char* regime_name(Regime r);

struct ZoneParams {
  double threshold = 0.1;  ///< fluidized where σ'_yy / σ'_yy,0 < threshold
  double margin = 0.0;     ///< rows with centre above H − margin are not evaluated [m]
  double x0 = 0.0;         ///< aperture centre [m]
  double width = 0.0;      ///< aperture width (band) or diameter (disc) [m]
  double height = 0.0;     ///< bed height H of the level [m]
  double sigma0 = 0.0;     ///< σ'0 [Pa] of the chimney criterion (0: no chimney test)
};

struct FluidizedZone {
  std::vector<std::uint8_t> fluidized;  ///< per cell: 1 fluidized, 0 not, 2 not evaluated
  std::vector<std::uint8_t> connected;  ///< per cell: 1 in the zone connected to the inlet
  std::vector<std::uint8_t> chimney;    ///< per cell: 1 on the chimney test's zone from the inlet
  std::vector<double> ratio;            ///< σ'_yy / σ'_yy,0 per cell (0 where σ'_yy,0 <= 0)
  double cavity_height = 0.0;           ///< H_c [m]
  double cavity_ratio = 0.0;            ///< H_c / H
  Regime regime = Regime::static_expansion;
  int evaluated_rows = 0;               ///< rows below H − margin
  double fluidized_fraction = 0.0;      ///< share of the evaluated cells that are fluidized
};

/// `sigma_yy` on `grid`; `sigma_yy0` on `grid0` (the start of the run; same columns and row
/// height, possibly fewer rows: cells above its rows are not evaluated). Throws
/// std::invalid_argument when the grids do not share columns and rows or the sizes disagree.
FluidizedZone fluidized_zone(const GridSpec& grid, std::span<const double> sigma_yy,
                             const GridSpec& grid0, std::span<const double> sigma_yy0,
                             const ZoneParams& params);

/// The experiment's criterion (Philippe & Badiane 2013 see the cavity as the region where the
/// grains move): a cell is moving where the time-averaged grain speed map exceeds `threshold`
/// [m/s]; the cavity is the moving zone connected (4-neighbour, periodic in x unless walled) to a
/// moving cell inside the aperture in the rows with centre below `seed_height` (the bottom row at
/// least), over the rows of the bed (centre below H). The seeds reach above the bottom row because
/// the DEM bottom is solid over the orifice too: the grains resting on it are held by its
/// friction and move slowly (0.3-4 mm/s measured in the upscaled run's chimney levels) under
/// grains carried at 10-240 mm/s one diameter higher. Its
/// height is the highest connected cell centre; when it reaches the top row of the bed it is a
/// chimney and H_c = H. A static layer (every speed below the threshold) has H_c = 0.
struct MotionParams {
  double threshold = 0.0;  ///< least time-averaged speed of a moving cell [m/s]
  double x0 = 0.0;         ///< aperture centre [m]
  double width = 0.0;      ///< aperture width or diameter [m]
  double height = 0.0;     ///< bed height H [m]
  double seed_height = 0.0;  ///< the zone must reach a cell of the aperture below this [m]
};
struct MotionZone {
  std::vector<std::uint8_t> moving;     ///< per cell: 1 moving (bed rows only)
  std::vector<std::uint8_t> connected;  ///< per cell: 1 in the moving zone connected to the inlet
  double cavity_height = 0.0;           ///< H_c [m]
  double cavity_ratio = 0.0;            ///< H_c / H
  Regime regime = Regime::static_expansion;
};
/// Throws std::invalid_argument when `speed` does not hold one value per cell.
MotionZone moving_zone(const GridSpec& grid, std::span<const double> speed, const MotionParams& params);

/// Porosity profile of the column above the inlet (band |x − x0| ≤ width/2, whole depth), in
/// slabs of height `bin` from y_lo up to y_hi (exact sphere volumes in each slab), and its largest
/// value: the high-porosity region whose rise marks bubbling.
struct ColumnPeak {
  double height = 0.0;    ///< centre of the slab of largest porosity [m]
  double porosity = 0.0;  ///< its porosity
};
ColumnPeak column_porosity_peak(std::span<const Vec3> centers, std::span<const double> radii,
                                double period_x, double period_z, double x0, double width,
                                double y_lo, double y_hi, double bin, bool periodic_x = true);

/// Bubbling within a level, from the series of the column peak height (time order): a "rise" is
/// a run of samples along which the peak climbs by at least `rise` [m] without falling back by
/// more than `slack` [m]; a chimney level bubbles when it shows at least `min_rises` rises and its
/// inlet pressure fluctuates: the standard deviation of p* over the second half of the level's
/// series samples (level_fluctuation) is at least `min_p_std`.
struct BubbleParams {
  double rise = 0.0;       ///< [m]
  double slack = 0.0;      ///< [m]
  int min_rises = 1;
  double min_p_std = 0.0;  ///< in units of σ'0
};
int count_rises(std::span<const double> heights, double rise, double slack);
/// Standard deviation of the second half of `values` (0 for fewer than 2 values there).
double level_fluctuation(std::span<const double> values);
bool is_bubbling(Regime regime, int rises, double p_fluctuation, const BubbleParams& p);

}  // namespace fluidize::measure
