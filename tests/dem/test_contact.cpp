// Closed forms of the DEM contact law (Cundall-Strack as in the paper): first the plain kernel of
// dem/contact.hpp alone (stiffness, Hooke, Coulomb cap, spring reversal, frame rotation, viscous
// damping and its restitution), then the same law through dem::System (elastic collision,
// restitution, Coulomb sliding, rolling, tangential spring reversal on a wall).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/constants.hpp"
#include "dem/contact.hpp"
#include "dem/system.hpp"

namespace fluidize::dem {
namespace {

// --- the kernel alone -------------------------------------------------------------------------

constexpr Vec3 kNy{0, 1, 0};  // normal along +y (towards the other body)

TEST(ContactKernel, StiffnessOfPairAndWall) {
  const double two_e = 2e7;
  EXPECT_NEAR(pair_stiffness(two_e, 0.005, 0.005, 0.01), 1e7 * 0.005, 1e-9) << "equal radii: kn = E r";
  EXPECT_NEAR(pair_stiffness(two_e, 0.004, 0.006, 0.01), 2e7 * 0.004 * 0.006 / 0.01, 1e-9)
      << "kn = 2 E r1 r2 / (r1 + r2)";
  EXPECT_NEAR(wall_stiffness(two_e, 0.005), 2e7 * 0.005, 1e-9) << "a plane is a sphere of infinite radius: kn = 2 E r";
}

TEST(ContactKernel, HookeNormalForceAndNoShearWithoutSliding) {
  const ContactLaw law{1e-5, 1e-5, std::tan(30.0 * kPi / 180.0), 0.0};
  const double kn = 5e4, un = 2e-5;
  const ContactStep c = contact_forces<false, true>(law, Vec3{}, false, kNy, kNy, Vec3{}, Vec3{}, un, kn, 1.0);
  EXPECT_NEAR(c.fn, kn * un, 1e-12 * kn * un) << "Hooke normal force kn un";
  EXPECT_EQ(norm(c.fs), 0.0) << "no relative tangential motion, no tangential force";
}

TEST(ContactKernel, ElasticIncrementThenCoulombCap) {
  const double dt = 1e-5, alpha = 0.5, kn = 5e4, un = 2e-5, tan_phi = std::tan(20.0 * kPi / 180.0);
  const ContactLaw law{0.5 * dt, alpha * dt, tan_phi, 0.0};
  const Vec3 vslow{1e-4, 0, 0};
  const ContactStep a = contact_forces<false, true>(law, Vec3{}, false, kNy, kNy, Vec3{}, vslow, un, kn, 1.0);
  EXPECT_NEAR(a.fs.x, alpha * kn * 1e-4 * dt, 1e-15) << "elastic increment ks vt dt";
  const Vec3 vfast{10.0, 0, 3.0};
  const ContactStep b = contact_forces<false, true>(law, Vec3{}, false, kNy, kNy, Vec3{}, vfast, un, kn, 1.0);
  EXPECT_NEAR(norm(b.fs), tan_phi * kn * un, 1e-12 * kn * un) << "Coulomb cap |fs| = tan(phi) kn un";
  EXPECT_NEAR(b.fs.z / b.fs.x, 0.3, 1e-12) << "the capped force keeps the direction of the slip";
  const ContactStep n = contact_forces<false, true>(law, Vec3{}, false, kNy, kNy, Vec3{}, Vec3{0, 1.0, 0}, un, kn, 1.0);
  EXPECT_EQ(norm(n.fs), 0.0) << "normal relative velocity adds no tangential force";
}

TEST(ContactKernel, TangentialSpringReversesUnderCyclicShear) {
  // Imposed tangential velocity +v, then -v: elastic branch, plateau, unloading with the elastic
  // slope, opposite plateau (the frame does not move: spins zero, normal fixed).
  const double dt = 1e-5, alpha = 0.5, kn = 5e4, un = 1e-5, tan_phi = std::tan(20.0 * kPi / 180.0);
  const ContactLaw law{0.5 * dt, alpha * dt, tan_phi, 0.0};
  const double cap = tan_phi * kn * un, ks = alpha * kn, v = 1e-3, du = v * dt;
  const long slip = static_cast<long>(cap / (ks * du));
  Vec3 fs{};
  auto run = [&](double vx, long steps) {
    for (long k = 0; k < steps; ++k)
      fs = contact_forces<false, true>(law, fs, true, kNy, kNy, Vec3{}, Vec3{vx, 0, 0}, un, kn, 1.0).fs;
  };
  run(v, slip / 2);
  EXPECT_NEAR(fs.x, ks * du * static_cast<double>(slip / 2), 1e-9 * cap) << "elastic branch fs = ks u";
  run(v, slip);
  EXPECT_NEAR(fs.x, cap, 1e-9 * cap) << "Coulomb plateau |fs| = tan(phi) kn un";
  run(-v, slip / 2);
  EXPECT_NEAR(fs.x, cap - ks * du * static_cast<double>(slip / 2), 1e-9 * cap) << "unloading with the elastic slope";
  run(-v, 2 * slip);
  EXPECT_NEAR(fs.x, -cap, 1e-9 * cap) << "opposite plateau after a reversal of 2 cap/ks";
}

TEST(ContactKernel, StoredForceTurnsWithTheContactFrame) {
  const Vec3 fs0{1.0, 0, 0};
  // twist: spin about the normal turns fs by (dt/2)(spin . n) (first order)
  const double half_dt = 1e-5, spin = 2.0;
  const Vec3 t = twist_about_normal(fs0, Vec3{0, 0, 1}, Vec3{0, 0, spin}, half_dt);
  EXPECT_NEAR(t.y, half_dt * spin, 1e-15) << "turned by the angle (dt/2) spin about n";
  EXPECT_NEAR(t.x, 1.0, 1e-15) << "length kept to first order";
  // tilt: the normal turns by theta about z from +y; fs (along x, tangent) follows the tangent plane
  const double theta = 1e-4;
  const Vec3 n1{-std::sin(theta), std::cos(theta), 0};
  const Vec3 r = tilt_with_normal(fs0, kNy, n1);
  EXPECT_NEAR(dot(r, n1), 0.0, 2 * theta * theta) << "tilted force in the new tangent plane to second order";
  EXPECT_NEAR(norm(r), 1.0, 2 * theta * theta) << "length kept to second order";
  EXPECT_NEAR(dot(twist_about_normal(Vec3{1, 0.3, 0}, kNy, Vec3{}, half_dt), kNy), 0.0, 1e-15)
      << "projection back into the tangent plane";
}

TEST(ContactKernel, ViscousDampingGivesTheRestitution) {
  EXPECT_EQ(damping_factor(1.0), 0.0) << "e = 1: no viscous damping";
  for (double e : {0.3, 0.5, 0.9}) {
    const double beta = 0.5 * damping_factor(e);
    // the linear spring-dashpot rebounds with e = exp(-pi beta / sqrt(1 - beta^2))
    EXPECT_NEAR(std::exp(-kPi * beta / std::sqrt(1.0 - beta * beta)), e, 1e-12)
        << "damping factor 2 beta of restitution " << e;
  }
  const double kn = 5e4, un = 2e-5, m = 1e-3, vn = -0.01, d = damping_factor(0.5);
  const ContactLaw law{1e-5, 1e-5, 0.5, d};
  const ContactStep c = contact_forces<true, true>(law, Vec3{}, false, kNy, kNy, Vec3{}, Vec3{0, vn, 0}, un, kn, m);
  EXPECT_NEAR(c.fn, kn * un - d * std::sqrt(m * kn) * vn, 1e-12) << "fn = kn un - cn vn, cn = 2 beta sqrt(m kn)";
}

// --- the law through dem::System ----------------------------------------------------------------

constexpr double kR = 0.005;
constexpr double kRho = 2230.0;
constexpr double kE = 1e7;

double mass(double r) { return kRho * 4.0 / 3.0 * kPi * r * r * r; }

SystemConfig free_config() {
  SystemConfig c;
  c.density = kRho;
  c.gravity = 0.0;
  c.boundaries.bottom = false;
  c.contact.young = kE;
  return c;
}

Packing two_spheres(double gap) {
  Packing p;
  p.period_x = 0.2;
  p.period_z = 0.2;
  p.centers = {{0.1 - kR - 0.5 * gap, 0.1, 0.1}, {0.1 + kR + 0.5 * gap, 0.1, 0.1}};
  p.radii = {kR, kR};
  return p;
}

// Head-on collision of two equal spheres at +-v; returns the largest overlap, fills the final speeds.
double collide(System& s, double v, double& v0_after, double& v1_after) {
  s.velocities()[0] = {v, 0, 0};
  s.velocities()[1] = {-v, 0, 0};
  double max_overlap = 0.0;
  bool touched = false;
  for (int k = 0; k < 200000; ++k) {
    s.step();
    const auto x = s.positions();
    const double overlap = 2 * kR - std::abs(x[1].x - x[0].x);
    max_overlap = std::max(max_overlap, overlap);
    if (overlap > 0) touched = true;
    if (touched && overlap < -1e-4) break;
  }
  v0_after = s.velocities()[0].x;
  v1_after = s.velocities()[1].x;
  return max_overlap;
}

TEST(DemContact, ElasticCollisionConservesEnergyAndMatchesSpringOverlap) {
  System s(two_spheres(1e-4), free_config());
  s.set_dt(s.dt() / 20.0);
  const double v = 0.1;
  const double ke0 = 2 * 0.5 * mass(kR) * v * v;
  double a = 0, b = 0;
  const double dmax = collide(s, v, a, b);
  const double kn = 2 * kE * kR * kR / (2 * kR);  // 2 E r1 r2/(r1+r2)
  const double meff = 0.5 * mass(kR);
  const double expected = 2 * v * std::sqrt(meff / kn);  // v_rel sqrt(m_eff/kn)
  EXPECT_NEAR(dmax, expected, 1e-3 * expected) << "max overlap of the linear spring v_rel sqrt(m_eff/kn)";
  EXPECT_NEAR(s.kinetic_energy(), ke0, 1e-3 * ke0) << "elastic collision conserves kinetic energy";
  EXPECT_NEAR(a, -v, 1e-3 * v) << "equal masses exchange velocities";
  EXPECT_NEAR(b, v, 1e-3 * v) << "equal masses exchange velocities";
}

TEST(DemContact, RestitutionSetsReboundSpeedRatio) {
  for (double e : {0.3, 0.5, 0.9}) {
    SystemConfig c = free_config();
    c.contact.restitution = e;
    System s(two_spheres(1e-4), c);
    s.set_dt(s.dt() / 20.0);
    double a = 0, b = 0;
    collide(s, 0.1, a, b);
    EXPECT_NEAR((b - a) / (2 * 0.1), e, 5e-3) << "rebound ratio of the spring-dashpot equals e = " << e;
  }
}

// A sphere on the bottom plane; y at the static overlap of its weight.
Packing sphere_on_plane(double overlap) {
  Packing p;
  p.period_x = 0.3;
  p.period_z = 0.1;
  p.centers = {{0.05, kR - overlap, 0.05}};
  p.radii = {kR};
  return p;
}

TEST(DemContact, SlidingSphereStopsAtCoulombDistance) {
  SystemConfig c;
  c.density = kRho;
  c.contact.young = kE;
  c.contact.friction_deg = 30.0;
  const double kn = 2 * kE * kR;  // plane = sphere of infinite radius
  const double g = c.gravity;
  System s(sphere_on_plane(mass(kR) * g / kn), c);
  s.set_fixed(0, false, true);  // no rotation: pure sliding
  const double v0 = 0.5;
  s.velocities()[0] = {v0, 0, 0};
  const double x0 = s.positions()[0].x;
  for (int k = 0; k < 100000 && s.velocities()[0].x > 0; ++k) s.step();
  const double mu = std::tan(30.0 * kPi / 180.0);
  const double expected = v0 * v0 / (2 * mu * g);  // v0^2 / (2 mu g)
  EXPECT_NEAR(s.positions()[0].x - x0, expected, 2e-3 * expected) << "Coulomb stopping distance v0^2/(2 tan(phi) g)";
}

TEST(DemContact, SlidingSphereEndsRollingAtFiveSevenths) {
  SystemConfig c;
  c.density = kRho;
  c.contact.young = kE;
  c.contact.friction_deg = 30.0;
  const double kn = 2 * kE * kR;
  System s(sphere_on_plane(mass(kR) * c.gravity / kn), c);
  const double v0 = 0.5;
  s.velocities()[0] = {v0, 0, 0};
  s.run(20000);  // sliding lasts 2 v0 / (7 mu g) ~ 0.025 s; 20000 steps ~ 0.3 s
  // The undamped tangential spring keeps oscillating (period ~ 0.5 ms) after the slip ends:
  // compare means over many periods.
  double v = 0.0, wr = 0.0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    s.step();
    v += s.velocities()[0].x / n;
    wr += s.angular_velocities()[0].z * kR / n;
  }
  EXPECT_NEAR(v, 5.0 / 7.0 * v0, 2e-3 * v0) << "slip ends at v = 5/7 v0 (solid sphere)";
  EXPECT_NEAR(wr, -5.0 / 7.0 * v0, 2e-3 * v0) << "rolling without slip: w r = -v";
}

TEST(DemContact, TangentialSpringReversesUnderCyclicShear) {
  SystemConfig c = free_config();
  c.boundaries.bottom = true;
  c.contact.friction_deg = 20.0;
  c.contact.stiffness_ratio = 0.5;
  const double un = 1e-5;
  System s(sphere_on_plane(un), c);
  s.set_fixed(0, true, true);  // kinematic: imposed velocity, no spin
  const double kn = 2 * kE * kR, ks = 0.5 * kn;
  const double cap = std::tan(20.0 * kPi / 180.0) * kn * un;
  const double v = 1e-3;
  const double du = v * s.dt();
  auto fx = [&] {
    const auto cs = s.contacts();
    EXPECT_EQ(cs.size(), 1u) << "one wall contact";
    return cs.empty() ? 0.0 : cs[0].force.x;
  };
  const long slip = static_cast<long>(cap / (ks * du));  // steps until Coulomb
  s.velocities()[0] = {v, 0, 0};
  s.run(slip / 2);
  EXPECT_NEAR(fx(), -ks * du * static_cast<double>(slip / 2), 1e-9 * cap) << "elastic branch fs = -ks u";
  s.run(slip);
  EXPECT_NEAR(fx(), -cap, 1e-9 * cap) << "Coulomb plateau |fs| = tan(phi) kn un";
  s.velocities()[0] = {-v, 0, 0};
  s.run(slip / 2);
  EXPECT_NEAR(fx(), -cap + ks * du * static_cast<double>(slip / 2), 1e-9 * cap)
      << "reversal unloads with the elastic slope: fs = -cap + ks du";
  s.run(2 * slip);
  EXPECT_NEAR(fx(), cap, 1e-9 * cap) << "opposite Coulomb plateau after a reversal of 2 cap/ks";
  const auto cs = s.contacts();
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_NEAR(cs[0].force.y, kn * un, 1e-9 * kn * un) << "Hooke normal force kn un";
}

}  // namespace
}  // namespace fluidize::dem
