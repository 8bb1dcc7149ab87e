// The contact law of the paper (YADE's Cundall-Strack law with Coulomb friction) as plain
// functions: dem::System's sphere-sphere and sphere-wall loops both call contact_forces(), and
// tests/dem/test_contact.cpp checks them alone against closed forms.
//
// For a contact with unit normal n (from the body towards the other), overlap un, stiffness kn:
//   normal force      fn = kn un - cn vn     (cn = damping sqrt(m_eff kn); the viscous part only
//                                             when the restitution is below 1)
//   tangential force  fs: the stored force of the last step turned with the contact frame (the
//                     tilt of the normal, for a pair; the mean spin about the normal), kept in the
//                     tangent plane, incremented by ks vt dt, then capped at |fs| <= tan(phi) kn un.
// vn and vt are the normal and tangential parts of the relative velocity at the contact point.
// The order of the floating-point operations is part of the contract: the committed packings
// (studies/data/deposit_5000.csv) are reproduced bit for bit.
#pragma once

#include <cmath>

#include "core/vec3.hpp"

namespace fluidize::dem {

/// Normal stiffness of two spheres, kn = 2 E r1 r2 / (r1 + r2); `two_e` = 2 E, `rs` = r1 + r2.
[[gnu::always_inline]] inline double pair_stiffness(double two_e, double r1, double r2, double rs) {
  return two_e * r1 * r2 / rs;
}

/// Normal stiffness of a sphere on a plane (a sphere of infinite radius): kn = 2 E r.
[[gnu::always_inline]] inline double wall_stiffness(double two_e, double r) { return two_e * r; }

/// Viscous damping factor of a restitution e in (0, 1]: 2 beta with beta = -ln e / sqrt(pi^2 +
/// ln^2 e), so that cn = 2 beta sqrt(m_eff kn) makes a binary collision of the linear
/// spring-dashpot rebound with e. 0 for e = 1.
double damping_factor(double restitution);

/// The parameters of the law that do not change from contact to contact.
struct ContactLaw {
  double half_dt = 0.0;  ///< dt / 2 [s]
  double ks_dt = 0.0;    ///< (ks / kn) dt [s]
  double tan_phi = 0.0;  ///< Coulomb coefficient tan(phi)
  double damping = 0.0;  ///< damping_factor(restitution)
};

/// Forces of one contact this step.
struct ContactStep {
  Vec3 fs;          ///< tangential force on the body (stored for the next step) [N]
  double fn = 0.0;  ///< normal force magnitude, elastic + viscous [N]
};

/// Turns the stored tangential force `fs` with the contact frame: the tilt of the normal from
/// `n_old` to `n` (first order in the rotation).
[[gnu::always_inline]] inline Vec3 tilt_with_normal(Vec3 fs, const Vec3& n_old, const Vec3& n) {
  fs -= cross(fs, cross(n_old, n));
  return fs;
}

/// Turns `fs` about `n` by the angle (dt/2) (spin . n), `spin` the sum of the two bodies' spins
/// (the mean spin about the normal times dt), and takes it back into the tangent plane of `n`.
[[gnu::always_inline]] inline Vec3 twist_about_normal(Vec3 fs, const Vec3& n, const Vec3& spin, double half_dt) {
  const double twist = half_dt * dot(spin, n);
  fs -= cross(fs, twist * n);
  fs -= dot(fs, n) * n;
  return fs;
}

/// The law for one contact: `fs` the stored tangential force, `carried` true when the contact
/// existed at the last step (then fs is turned with the frame: tilt from `n_old` when `Tilt`,
/// twist about `n` by the summed `spin` of the bodies), `vrel` the relative velocity of the other
/// body's surface with respect to this one's at the contact point, `un` > 0 the overlap, `kn` the
/// stiffness, `m_eff` the effective mass (used when `Viscous`).
template <bool Viscous, bool Tilt>
[[gnu::always_inline]] inline ContactStep contact_forces(const ContactLaw& law, Vec3 fs, bool carried,
                                                         const Vec3& n_old, const Vec3& n, const Vec3& spin,
                                                         const Vec3& vrel, double un, double kn,
                                                         double m_eff) {
  const double vn = dot(vrel, n);
  const Vec3 vt = vrel - vn * n;
  if (carried) {
    if constexpr (Tilt) fs = tilt_with_normal(fs, n_old, n);
    fs = twist_about_normal(fs, n, spin, law.half_dt);
  }
  fs += (law.ks_dt * kn) * vt;
  const double fne = kn * un;
  const double cap = law.tan_phi * fne;
  const double fs2 = norm2(fs);
  if (fs2 > cap * cap) fs *= cap / std::sqrt(fs2);
  double fn = fne;
  if constexpr (Viscous) fn -= law.damping * std::sqrt(m_eff * kn) * vn;
  return {fs, fn};
}

}  // namespace fluidize::dem
