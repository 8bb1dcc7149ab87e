// Closed-form excess pore pressure above a band aperture (the paper's 2D-invariant case).
//
// Problem (DESIGN.md "Analytic"): Laplace equation for the excess pressure p in a layer of width
// l (period l: no-flux side walls at x = ±l/2 are mirror planes) and height H; no flux through
// the bottom y = 0 except the band |x| < a/2 where the upward Darcy flux density is q/a; p = 0 on
// the free top y = H. Darcy: v = -K grad p, K = kappa0 D^2 / mu [m^2/(Pa s)].
//
// Normalised variables (paper eqs. 4-8):
//   x* = x / l  in [-1/2, 1/2], the BAND CENTRE IS x* = 0, the band is |x*| < a*/2;
//   y* = y / H  in [0, 1], y* = 0 is the bottom (inlet), y* = 1 the free surface;
//   a* = a / l  in (0, 1];  aspect = H / l > 0;  q*_k = q / (K sigma'_0) >= 0;
//   p* = p / sigma'_0,  sigma'_0 = (1 - n)(gamma_s - gamma_w) H.
// The field is periodic in x* with period 1 and even in x*; values outside [-1/2, 1/2] are the
// periodic continuation.
//
// Result (mass-conserving constant q/(pi K) for a source on the no-flux wall; the paper prints
// q/(2 pi K), which carries only half of q into the layer, see docs/analytic.md):
//   p*/q*_k = (H/l)(1 - y*) + sum_{n>=1} sin(pi n a*)/(pi^2 n^2 a*) cos(2 pi n x*)
//                                         * sinh(2 pi n (H/l)(1 - y*)) / cosh(2 pi n H/l).
// Both methods below evaluate this function to ~1e-12 relative away from the band edges
// (x* = ±a*/2 at y* = 0); they are EXACT solutions of the problem up to that round-off/truncation.
#pragma once

#include <vector>

namespace fluidize::analytic {

/// How p* is evaluated. Both are exact to the stated truncation tolerance.
enum class Method {
  fourier,  ///< cosine eigen-series in x, cosh/sinh in y, Euler-transformed tail near y* = 0
  images,   ///< paper's image sources: closed-form periodic sum ln|2 sin(pi z / l)| integrated
            ///< over the aperture (dilogarithm), alternating rows summed with an error bound
};

/// Dimensionless inputs of the band problem. Construct with make_band(); the constructor
/// validates (throws InputError naming the field and its range).
struct Band {
  double aperture;  ///< a* = a / l [-], in (0, 1]
  double aspect;    ///< H / l [-], in [0.02, 50]
  double qk;        ///< q*_k = q / (K sigma'_0) [-], >= 0
};

/// Validates and returns the inputs (InputError on a* outside (0,1], aspect outside [0.02, 50],
/// q*_k < 0 or any NaN). `where` prefixes the message (e.g. "option").
Band make_band(double aperture, double aspect, double qk, const char* where = "band");

/// Normalised excess pressure p*(x*, y*) (see the convention above). Exact (both methods).
/// y* outside [0, 1] (beyond a 1 % margin above the surface) throws InputError.
double band_pressure(const Band& b, double x_star, double y_star, Method m = Method::fourier);

/// Normalised vertical effective stress sigma'* = (y* - 1) + p*  (paper eq. 10; fluidized >= 0).
double band_sigma(const Band& b, double x_star, double y_star, Method m = Method::fourier);

/// Inlet pressure: the flux-weighted mean of p* over the aperture at y* = 0, i.e.
/// (1/a*) * integral_{-a*/2}^{a*/2} p*(x*, 0) dx* (the flux density is uniform on the band).
/// Exact series (1/n^3 with an Euler-Maclaurin tail), ~1e-12 relative.
double band_inlet_pressure(const Band& b);

/// p* at the band centre on the bottom, p*(0, 0). Exact.
double band_centre_pressure(const Band& b);

/// p* of a line source of the same discharge concentrated at x* = 0, y* = 0 (the a* -> 0 limit);
/// singular (logarithmic) at the source. Exact (image rows with the closed-form periodic sum).
double point_source_pressure(double aspect, double qk, double x_star, double y_star);

/// p* on the tensor grid xs (x*) times ys (y*); result[j * xs.size() + i] = p*(xs[i], ys[j]).
/// Faster than point-by-point calls (separable evaluation for the Fourier method).
std::vector<double> band_pressure_grid(const Band& b, const std::vector<double>& xs,
                                       const std::vector<double>& ys, Method m = Method::fourier);

/// Normalised vertical Darcy flux v_y / (q/l) ... returned as the flux through the free surface
/// per unit depth divided by q, integrated exactly mode by mode: 1 for a mass-conserving field.
/// `nx` midpoint nodes are used to integrate -K dp/dy over y* = 1 numerically (a test of the
/// evaluated field, not of the formula).
double band_top_flux_ratio(const Band& b, int nx, Method m = Method::fourier);

}  // namespace fluidize::analytic
