// Fluidization thresholds, cavity height and the a*-q* regime diagram of the band model.
//
// The field is linear in the flux: p* = q*_k f(x*, y*) with f the unit field (q*_k = 1). The bed
// is fluidized where sigma'* = (y* - 1) + q*_k f >= 0, i.e. where q*_k >= g(x*, y*) with
// g = (1 - y*) / f. The least g is reached on the axis x* = 0 (f is largest there for every y*;
// tests/analytic checks it on a grid), so along the axis:
//   cavity onset  q*_k = min_{y* in [0,1]} g(0, y*)   (first point to reach sigma'* = 0),
//   chimney       q*_k = max_{y* in [0,1]} g(0, y*)   (the whole axis from inlet to surface is
//                                                       fluidized: the zone joins both),
// with g(0, 1) = 1 / (-df/dy*)(0, 1) the limit at the surface. These are exact ratios of the
// closed form, found by a dense scan refined by golden-section search (no bisection in q).
#pragma once

#include <vector>

#include "analytic/band.hpp"

namespace fluidize::analytic {

/// Kozeny-Carman dimensionless permeability kappa0 = n^3 / (180 (1 - n)^2), K = kappa0 D^2 / mu.
double kozeny_carman_kappa0(double porosity);

struct BandThresholds {
  double cavity_qk;   ///< q*_k at which sigma'* first reaches 0 somewhere in the layer
  double cavity_y;    ///< y* of that first point (0 = at the inlet)
  double chimney_qk;  ///< q*_k at which the fluidized zone joins the inlet to the surface
};

/// Thresholds for aperture a* in (0, 1] and aspect H/l (validated as in make_band).
BandThresholds band_thresholds(double aperture, double aspect);

/// Unit-flux axis field f(0, y*) = p*(0, y*) / q*_k and the surface slope -df/dy*(0, 1).
double band_axis_unit(double aperture, double aspect, double y_star);
double band_top_slope_unit(double aperture, double aspect);

/// Cavity height Hc/H at q*_k: the highest y* such that sigma'*(0, y') >= 0 for all y' in
/// [0, y*] (0 when the inlet is not fluidized, 1 at and above the chimney threshold).
double band_cavity_height(const Band& b);

/// One row of the regime diagram.
struct RegimeRow {
  double aperture;     ///< a*
  double cavity_qk;    ///< onset of fluidization (static/expansion below)
  double chimney_qk;   ///< chimney (cavity regime between the two)
  double cavity_y;     ///< y* where the fluidized zone appears first
};

/// Regime boundaries for each aperture in `apertures` at aspect H/l.
std::vector<RegimeRow> regime_diagram(const std::vector<double>& apertures, double aspect);

/// `count` apertures spread from a_min to 1 (geometric, so narrow apertures are resolved).
std::vector<double> diagram_apertures(int count, double a_min = 0.02);

}  // namespace fluidize::analytic
