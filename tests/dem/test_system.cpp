// Invariants of the DEM engine: periodic contacts equal the in-box pair, momentum conservation,
// neighbour list rebuilds keep the contact history, and the smoke deposition.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <utility>

#include "core/binary.hpp"
#include "core/constants.hpp"
#include "core/rng.hpp"
#include "core/team.hpp"
#include "dem/deposit.hpp"
#include "dem/system.hpp"
#include "measure/bed.hpp"
#include "io/scenario.hpp"

namespace fluidize::dem {
namespace {

// 300 spheres of 0.01 m at random in a box of period_x x period_z (walls at x = 0 and period_x
// when `walled`), filling `fraction` of the cloud's volume
Packing small_cloud(double period_x, double period_z, double fraction, bool walled) {
  DepositParams dp;
  dp.count = 300;
  dp.diameter = 0.01;
  dp.period_x = period_x;
  dp.period_z = period_z;
  dp.cloud_fraction = fraction;
  dp.system.boundaries.periodic_x = !walled;
  return random_cloud(dp);
}

SystemConfig no_gravity() {
  SystemConfig c;
  c.gravity = 0.0;
  c.boundaries.bottom = false;
  c.contact.friction_deg = 30.0;
  return c;
}

// Two overlapping spheres with given centre of the first and offset of the second; both have
// velocities and spins so that normal, tangential and twisting terms are all exercised.
System pair_at(const Vec3& a, const Vec3& offset) {
  Packing p;
  p.period_x = 0.2;
  p.period_z = 0.15;
  p.centers = {a, a + offset};
  p.radii = {0.005, 0.0052};
  System s(p, no_gravity());
  s.set_dt(0.2 * s.dt());
  s.velocities()[0] = {0.01, -0.02, 0.015};
  s.velocities()[1] = {-0.01, 0.01, -0.005};
  s.angular_velocities()[0] = {1.0, -2.0, 0.5};
  s.angular_velocities()[1] = {-0.5, 3.0, 1.0};
  return s;
}

void expect_same_history(System& inside, System& across, const std::string& what) {
  int in_contact = 0;
  for (int k = 0; k < 30; ++k) {
    inside.step();
    across.step();
    in_contact += inside.pair_contact_count() > 0 ? 1 : 0;
    EXPECT_EQ(inside.pair_contact_count(), across.pair_contact_count()) << what << ": same contacts";
    for (int i = 0; i < 2; ++i) {
      const Vec3 fa = inside.forces()[i], fb = across.forces()[i];
      const Vec3 ta = inside.torques()[i], tb = across.torques()[i];
      const double scale = norm(fa) + 1e-12, tscale = norm(ta) + 1e-15;
      EXPECT_NEAR(norm(fa - fb), 0.0, 1e-8 * scale) << what << ": contact force equals the in-box pair";
      EXPECT_NEAR(norm(ta - tb), 0.0, 1e-8 * tscale) << what << ": torque equals the in-box pair";
    }
  }
  EXPECT_GE(in_contact, 3) << what << ": the pair must stay in contact for a few steps";
}

TEST(DemPeriodic, ContactAcrossXEqualsInBoxPair) {
  const Vec3 off{0.0101, 0.001, 0.0005};
  System inside = pair_at({0.05, 0.05, 0.07}, off);
  System across = pair_at({0.2 - 0.004, 0.05, 0.07}, off);
  expect_same_history(inside, across, "x period");
}

TEST(DemPeriodic, ContactAcrossZEqualsInBoxPair) {
  const Vec3 off{0.0005, -0.001, 0.0101};
  System inside = pair_at({0.05, 0.05, 0.07}, off);
  System across = pair_at({0.05, 0.05, 0.15 - 0.003}, off);
  expect_same_history(inside, across, "z period");
}

TEST(DemPeriodic, ContactAcrossCornerEqualsInBoxPair) {
  const Vec3 off{0.007, 0.001, 0.007};
  System inside = pair_at({0.05, 0.05, 0.07}, off);
  System across = pair_at({0.2 - 0.002, 0.05, 0.15 - 0.003}, off);
  expect_same_history(inside, across, "x and z periods");
}

TEST(DemInvariants, MomentumConservedWithoutWallsAndGravity) {
  Packing p = small_cloud(0.1, 0.1, 0.3, false);
  SystemConfig c = no_gravity();
  c.contact.restitution = 0.7;
  System s(p, c);
  Rng rng(3);
  for (auto& v : s.velocities()) v = {rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5)};
  for (auto& w : s.angular_velocities()) w = {rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-50, 50)};
  auto momentum = [&] {
    Vec3 P{};
    double scale = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      P += s.masses()[i] * s.velocities()[i];
      scale += s.masses()[i] * norm(s.velocities()[i]);
    }
    return std::pair{P, scale};
  };
  const auto [p0, scale] = momentum();
  const double ke0 = s.kinetic_energy();
  s.run(3000);
  const auto [p1, unused] = momentum();
  EXPECT_GT(s.timings().rebuilds, 1) << "the Verlet list must have been rebuilt during the run";
  EXPECT_LT(s.kinetic_energy(), ke0) << "inelastic collisions dissipate energy";
  EXPECT_NEAR(norm(p1 - p0), 0.0, 1e-12 * scale) << "total momentum sum m v is conserved (Newton's third law)";
}

TEST(DemNeighbours, VerletListHoldsEveryPairWithinTheCutoffOnce) {
  // The list of a rebuild holds each pair (i, j) with |x_i - x_j| < r_i + r_j + skin (minimum
  // image on a periodic axis) exactly once: its length equals the brute-force O(N^2) count, for
  // boxes of 2, 3 and many cells across, periodic and walled, so the cell scan (runs of cells,
  // wrap at the period) neither misses a neighbour cell nor visits one twice.
  // cut-off 2 r_max + skin ~ 0.013 m: 2, 3 and 15 cells along x, 3 and 2 along z
  for (const auto& [period, period_z] : {std::pair{0.035, 0.045}, std::pair{0.045, 0.035}, std::pair{0.2, 0.045}}) {
    for (const bool walled : {false, true}) {
      const Packing p = small_cloud(period, period_z, 0.3, walled);
      SystemConfig c;
      c.skin = 0.3;
      c.boundaries.periodic_x = !walled;
      System s(p, c);
      const auto x = s.positions();
      const auto r = s.radii();
      double rmean = 0.0;
      for (const double ri : r) rmean += ri / static_cast<double>(r.size());
      const double skin = c.skin * 2.0 * rmean;
      std::size_t pairs = 0;
      for (std::size_t i = 0; i < s.size(); ++i)
        for (std::size_t j = i + 1; j < s.size(); ++j) {
          Vec3 d = x[j] - x[i];
          if (!walled) d.x -= s.period_x() * std::round(d.x / s.period_x());
          d.z -= s.period_z() * std::round(d.z / s.period_z());
          const double cut = r[i] + r[j] + skin;
          pairs += norm2(d) < cut * cut ? 1 : 0;
        }
      s.step();  // the first step builds the list on these positions
      EXPECT_GT(pairs, s.size()) << "the test needs a dense cloud";
      EXPECT_EQ(s.neighbour_entries(), pairs)
          << "list entries = pairs with |d| < ri + rj + skin, period_x = " << period << " m, period_z = " << period_z
          << " m, walled x: " << walled;
    }
  }
}

TEST(DemInvariants, ParallelStepMatchesSerial) {
  // Every particle sums its contact forces in one fixed order (partner contacts, own contacts,
  // walls), whatever thread computed them (the pair loop's chunks are shared by pairs of threads
  // from both ends, an odd last thread alone): 1, 2, 3 and 4 threads give the same trajectory bit for bit,
  // periodic and walled, through contacts forming, sliding and Verlet rebuilds.
  for (const bool walled : {false, true}) {
    DepositParams dp;
    dp.count = 400;
    dp.diameter = 0.01;
    dp.period_x = 0.08;
    dp.period_z = 0.08;
    dp.cloud_fraction = 0.25;
    dp.system.boundaries.periodic_x = !walled;
    Packing p = random_cloud(dp);
    SystemConfig c;
    c.local_damping = 0.2;
    c.boundaries.periodic_x = !walled;
    System a(p, c);
    a.run(3000);  // the cloud falls and first contacts form
    EXPECT_GT(a.pair_contact_count(), 0u) << "the test needs contacts";
    for (const int threads : {2, 3, 4}) {
      c.threads = threads;
      System b(p, c);
      b.run(3000);
      std::size_t differ = 0;
      for (std::size_t i = 0; i < a.size(); ++i)
        differ += a.positions()[i].x != b.positions()[i].x || a.positions()[i].y != b.positions()[i].y ||
                  a.positions()[i].z != b.positions()[i].z || a.angular_velocities()[i].x != b.angular_velocities()[i].x;
      EXPECT_EQ(differ, 0u) << threads << " threads give the serial trajectory bit for bit (walls: " << walled << ")";
      EXPECT_EQ(a.timings().rebuilds, b.timings().rebuilds) << "same Verlet rebuilds";
    }
  }
}

/// The damped small cloud of the thread tests below and its serial trajectory over 3000 steps.
struct SerialCloud {
  Packing p = small_cloud(0.08, 0.08, 0.25, false);
  SystemConfig c = [] {
    SystemConfig k;
    k.local_damping = 0.2;
    return k;
  }();
  System serial{p, c};
  SerialCloud() { serial.run(3000); }
  /// Particles whose position differs from the serial run's, bit for bit.
  [[nodiscard]] std::size_t differ(const System& b) const {
    std::size_t n = 0;
    for (std::size_t i = 0; i < serial.size(); ++i)
      n += serial.positions()[i].x != b.positions()[i].x || serial.positions()[i].y != b.positions()[i].y ||
           serial.positions()[i].z != b.positions()[i].z;
    return n;
  }
};

TEST(DemInvariants, MovedSystemStepsOnWithItsThreads) {
  // The threads of a step belong to the System (created with it, joined when it is destroyed):
  // a System moved (constructed and assigned) halfway keeps stepping on them, and ends where the
  // serial one does, bit for bit; the System moved from and the one assigned over are destroyed
  // without a hang.
  SerialCloud cloud;
  ASSERT_GT(cloud.serial.pair_contact_count(), 0u) << "the test needs contacts";
  const Packing& p = cloud.p;
  SystemConfig c = cloud.c;
  c.threads = 2;
  System b(p, c);
  b.run(1000);
  System moved(std::move(b));
  moved.run(1000);
  System assigned(p, c);
  assigned.run(10);
  assigned = std::move(moved);
  assigned.run(1000);
  EXPECT_EQ(cloud.differ(assigned), 0u) << "a 2-thread System moved twice gives the serial trajectory bit for bit";
  EXPECT_EQ(assigned.steps(), 3000) << "steps carried through the moves";
}

TEST(DemInvariants, ThreeThreadsRunAloneForAWhileGiveTheSerialTrajectory) {
  // On a busy machine the step's team runs its jobs on the caller alone (core/team.hpp), each
  // step doing every thread's share in turn, list rebuilds included: the trajectory is the
  // serial one bit for bit, across the switches both ways.
  SerialCloud cloud;
  ASSERT_GT(cloud.serial.pair_contact_count(), 0u) << "the test needs contacts";
  SystemConfig c = cloud.c;
  c.threads = 3;
  System b(cloud.p, c);
  ASSERT_TRUE(b.team() != nullptr);
  b.team()->allow_alone(false);  // alone only where the test says (not when ctest -j loads the machine)
  b.run(1000);
  b.team()->run_alone_for(1000);  // the next 1000 jobs (steps and list rebuilds) alone
  b.run(1000);
  EXPECT_EQ(b.team()->jobs_alone(), 1000);
  EXPECT_FALSE(b.team()->alone());
  b.run(1000);
  EXPECT_EQ(cloud.differ(b), 0u) << "3 threads with 1000 steps alone give the serial trajectory bit for bit";
}

TEST(DemCheckpoint, LoadedStateStepsOnBitForBit) {
  // A System saved mid-fall (contacts sliding, a Verlet list with history, walls) and loaded into
  // a System built from the same packing and configuration must follow the original's trajectory
  // exactly through more contacts and rebuilds: the saved state is the whole dynamic state.
  for (const bool walled : {false, true}) {
    const Packing p = small_cloud(0.08, 0.08, 0.25, walled);
    SystemConfig c;
    c.local_damping = 0.2;
    c.boundaries.periodic_x = !walled;
    System a(p, c);
    a.run(2500);
    ASSERT_GT(a.pair_contact_count(), 0u) << "the test needs contact histories";
    for (std::size_t i = 0; i < a.size(); i += 7) a.external_forces()[i] = {1e-4, 2e-4, -1e-4};
    ByteWriter w;
    a.save_state(w);
    System b(p, c);
    ByteReader r(w.bytes());
    b.load_state(r);
    r.expect_end();
    const long rebuilds0 = a.timings().rebuilds;
    a.run(1500);
    b.run(1500);
    EXPECT_GT(a.timings().rebuilds, rebuilds0) << "the continuation must rebuild the Verlet list";
    std::size_t differ = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
      differ += a.positions()[i].x != b.positions()[i].x || a.positions()[i].y != b.positions()[i].y ||
                a.positions()[i].z != b.positions()[i].z || a.velocities()[i].y != b.velocities()[i].y ||
                a.angular_velocities()[i].x != b.angular_velocities()[i].x;
    EXPECT_EQ(differ, 0u) << "the loaded System steps on bit for bit (walls: " << walled << ")";
    EXPECT_EQ(a.steps(), b.steps()) << "step counter restored";
    EXPECT_EQ(a.time(), b.time()) << "time restored";

    // a state of another System is refused, not half loaded
    Packing q = p;
    q.centers.pop_back();
    q.radii.pop_back();
    System other(q, c);
    ByteReader r2(w.bytes());
    EXPECT_THROW(other.load_state(r2), std::runtime_error) << "a state of 300 particles into 299";
  }
}

TEST(DemDeposit, SmokeReachesEquilibriumDenseAndWithoutLargeOverlap) {
  const io::Scenario sc(std::string(FLUIDIZE_SOURCE_DIR) + "/studies/deposit/smoke.toml", deposit_schema());
  const DepositParams p = deposit_params(sc);
  const DepositResult r = deposit(p);
  EXPECT_TRUE(r.converged) << "smoke deposition meets unbalanced < " << p.unbalanced << " within max_time";
  EXPECT_LT(r.unbalanced, p.unbalanced) << "unbalanced force ratio at the end";
  EXPECT_LT(r.max_overlap, 0.01) << "no overlap above 1 % of a radius";
  const double n = measure::layer_porosity(r.packing.centers, r.packing.radii, r.packing.period_x, r.packing.period_z);
  EXPECT_GT(n, 0.35) << "porosity band of a dense random packing of a small periodic box [0.35, 0.39]";
  EXPECT_LT(n, 0.39) << "porosity band of a dense random packing of a small periodic box [0.35, 0.39]";
  EXPECT_GT(r.coordination, 4.0) << "a settled frictional packing has coordination > 4";
  for (std::size_t i = 0; i < r.packing.size(); ++i)
    ASSERT_GE(r.packing.centers[i].y, r.packing.radii[i] * 0.99) << "no sphere sinks into the bottom";
}

TEST(DemDeposit, WalledScenariosAndTheirPackingsNameTheWalls) {
  const std::string root = FLUIDIZE_SOURCE_DIR;
  for (const char* f : {"/studies/deposit/walled_1000.toml", "/studies/experiment/deposit_smoke.toml",
                        "/studies/experiment/deposit_upscaled.toml", "/studies/experiment/deposit_real.toml"}) {
    const DepositParams p = deposit_params(io::Scenario(root + f, deposit_schema()));
    EXPECT_FALSE(p.system.boundaries.periodic_x || p.system.boundaries.periodic_z) << f << ": walls in x and z";
  }
  // the walls travel with the packing: the cloud, the system's packing and the spatial sort keep them
  DepositParams p = deposit_params(io::Scenario(root + "/studies/experiment/deposit_smoke.toml", deposit_schema()));
  p.count = 20;
  const Packing cloud = random_cloud(p);
  EXPECT_FALSE(cloud.periodic_x || cloud.periodic_z) << "random cloud in the walled box";
  const System sys(cloud, p.system);
  Packing out = sys.packing();
  EXPECT_FALSE(out.periodic_x || out.periodic_z) << "System::packing() names the walls";
  sort_spatially(out, p.diameter);
  EXPECT_FALSE(out.periodic_x || out.periodic_z) << "sort_spatially keeps the walls";
}

TEST(DemDeposit, SlabPorosityOfOneSphereIsExact) {
  Packing p;
  p.period_x = 0.1;
  p.period_z = 0.1;
  p.centers = {{0.05, 0.05, 0.05}};
  p.radii = {0.01};
  const double vs = 4.0 / 3.0 * kPi * 1e-6;
  EXPECT_NEAR(measure::slab_porosity(p.centers, p.radii, p.period_x, p.period_z, 0.0, 0.1), 1.0 - vs / 1e-3, 1e-14) << "whole sphere in the slab";
  EXPECT_NEAR(measure::slab_porosity(p.centers, p.radii, p.period_x, p.period_z, 0.05, 0.1), 1.0 - 0.5 * vs / 5e-4, 1e-14) << "half sphere (cap formula)";
}

TEST(DemScenario, DocsScenarioMdMatchesSchema) {
  std::ifstream f(std::string(FLUIDIZE_SOURCE_DIR) + "/docs/scenario.md");
  ASSERT_TRUE(f.good()) << "docs/scenario.md must exist";
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string md = schema_markdown(deposit_schema());
  EXPECT_NE(ss.str().find(md), std::string::npos)
      << "docs/scenario.md must contain the generated deposit schema (run fluidize deposit --help-scenario)";
}

TEST(DemScenario, CrossKeyRulesNameFileAndKey) {
  try {
    const auto sc = io::Scenario::from_string("[fluid]\ndensity = 3000.0\n", "bad.toml", deposit_schema());
    (void)deposit_params(sc);
    FAIL() << "fluid density above solid density must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.toml: fluid.density = 3000"), std::string::npos) << e.what();
  }
  try {
    const auto sc = io::Scenario::from_string("[box]\nperiod_z = 0.03\n", "bad.toml", deposit_schema());
    (void)deposit_params(sc);
    FAIL() << "a period below twice the cut-off must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("box.period_z"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace fluidize::dem
