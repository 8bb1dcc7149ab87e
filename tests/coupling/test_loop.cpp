// The coupled loop against closed-form stand-ins for the DEM and the flow solver: a layer of
// spheres that translates at a constant velocity (or stays still) and a "Darcy resistor" flow
// whose inlet pressure is R Q, relaxing with a time constant. This checks the loop's own logic —
// schedule, level statistics, remesh triggers, fluid sub-stepping — independently of dem and pfv.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/binary.hpp"
#include "coupling/loop.hpp"

using namespace fluidize;
using namespace fluidize::coupling;

namespace {

class Ballistic final : public GranularModel {
 public:
  Ballistic(Vec3 v, double dt) : dt_(dt) {
    for (int i = 0; i < 40; ++i) {
      pos_.push_back({0.05 + 0.1 * (i % 10), 0.05 + 0.1 * (i / 10), 0.05});
      vel_.push_back(v);
      rad_.push_back(0.05);
    }
  }
  std::size_t size() const override { return pos_.size(); }
  double time_step() const override { return dt_; }
  double period_x() const override { return 1.0; }
  double period_z() const override { return 0.1; }
  std::span<const Vec3> positions() const override { return pos_; }
  std::span<const Vec3> velocities() const override { return vel_; }
  std::span<const double> radii() const override { return rad_; }
  void set_external(std::span<const Vec3> f, std::span<const Vec3>) override { last_force_ = f[0]; ++sets_; }
  void step() override {
    for (std::size_t i = 0; i < pos_.size(); ++i) {
      pos_[i] += vel_[i] * dt_;
      pos_[i].x -= std::floor(pos_[i].x);  // wrap into [0, 1)
      pos_[i].z -= 0.1 * std::floor(pos_[i].z / 0.1);
    }
  }
  double kinetic_energy() const override { return 0.0; }
  // checkpoints: the positions are the whole state (the velocities never change)
  void save_state(ByteWriter& w) const override { w.put_vector(pos_); }
  void load_state(ByteReader& r) override { r.get_vector(pos_); }
  Vec3 last_force_;
  int sets_ = 0;

 private:
  double dt_;
  std::vector<Vec3> pos_, vel_;
  std::vector<double> rad_;
};

class Resistor final : public FlowModel {
 public:
  Resistor(double R, double tau) : R_(R), tau_(tau) {}
  void remesh(std::span<const Vec3>, std::span<const double>) override {
    ++remeshes;
    solves_at_remesh_ = solves;
  }
  void set_injection(double Q) override { Q_ = Q; }
  double solve(std::span<const Vec3>, std::span<const Vec3> vel) override {
    ++solves;
    seen_velocity = vel[0];
    // Relaxation towards R Q with time constant tau per solve-call time (dt_solve given).
    p_ = tau_ > 0 ? p_ + (R_ * Q_ - p_) * (1 - std::exp(-dt_solve / tau_)) : R_ * Q_;
    return p_;
  }
  void forces(std::vector<Vec3>& f, std::vector<Vec3>& t) override {
    for (auto& v : f) v = Vec3{0, p_ * 1e-3, 0};
    for (auto& v : t) v = Vec3{};
    if (poison_after >= 0 && solves > poison_after) t[7].z = poison;  // one bad component
  }
  double mass_residual() const override { return 1e-14; }
  std::size_t cells() const override { return 1; }
  void write_network_vtk(const std::filesystem::path&, const std::filesystem::path&, bool) const override {}
  [[nodiscard]] bool solved_since_remesh() const { return solves_at_remesh_ < solves; }
  int remeshes = 0, solves = 0;
  Vec3 seen_velocity;
  double dt_solve = 0.0;
  int poison_after = -1;  ///< from this many solves on, one torque component is `poison`
  double poison = 0.0;

 private:
  double R_, tau_, Q_ = 0.0, p_ = 0.0;
  int solves_at_remesh_ = 0;
};

struct Collect final : LoopObserver {
  std::vector<LevelRecord> levels;
  std::vector<SeriesRecord> series;
  void on_series(const SeriesRecord& r) override { series.push_back(r); }
  void on_level(const LevelRecord& r, const GranularModel&, const FlowModel&, std::span<const Vec3>) override {
    levels.push_back(r);
  }
};

LoopSettings settings(std::vector<double> q) {
  LoopSettings s;
  s.scales = Scales{1000.0, 0.1, 1e-3, 0.1};
  for (double qs : q) s.levels_Q.push_back(s.scales.flux(qs));
  s.hold.mode = HoldSpec::Mode::Duration;
  s.hold.duration = 0.01;
  s.hold.window = 0.005;
  s.remesh_interval = 30;
  s.remesh_displacement = 0.0;
  s.inlet_x0 = 0.5;
  s.region_width = 0.2;
  s.height_column = 0.2;
  s.series_interval = 10;
  return s;
}

}  // namespace

TEST(InjectionLoop, LinearResistorGivesExactPStarAndLevelRecords) {
  const double dt = 1e-4, R = 2e5;  // p = R Q
  Ballistic g({0, 0, 0}, dt);
  Resistor f(R, 0.0);
  auto s = settings({1e-3, 2e-3, 1e-3, 0.0});
  InjectionLoop loop(s, g, f);
  Collect obs;
  const auto sum = loop.run(obs);
  ASSERT_EQ(obs.levels.size(), 4u);
  for (const auto& r : obs.levels) {
    EXPECT_NEAR(r.p_star, R * r.Q / 1000.0, 1e-12) << "p* = R Q / sigma'0 for a linear resistor";
    EXPECT_NEAR(r.p_star_std, 0.0, 1e-12) << "constant signal";
    EXPECT_NEAR(r.q_star, s.scales.q_star(r.Q), 1e-15);
    EXPECT_EQ(r.steady, true) << "constant pressure is steady";
  }
  EXPECT_EQ(obs.levels[0].direction, 1);
  EXPECT_EQ(obs.levels[1].direction, 1);
  EXPECT_EQ(obs.levels[2].direction, -1);
  EXPECT_EQ(obs.levels[3].direction, -1);
  EXPECT_NEAR(obs.levels[3].sim_time_s, 4 * 0.01, 2 * dt) << "4 levels of 0.01 s";
  // Porosity of a still layer: 40 spheres of r = 0.05 in 1 x 0.1 x (height) — the band 0.2 wide
  // holds 8 spheres (x = 0.45, 0.55 in each of 4 rows), so n = 1 - 8 V / (0.2 0.1 (H - 0)).
  const double V = 4.0 / 3.0 * 3.14159265358979323846 * 0.05 * 0.05 * 0.05;
  EXPECT_NEAR(obs.levels[0].height, 0.4, 1e-12) << "mean column top";
  EXPECT_NEAR(obs.levels[0].porosity, 1 - 8 * V / (0.2 * 0.1 * 0.4), 1e-9) << "n = 1 - V_s / V_band";
  const long steps = sum.timings.steps;
  EXPECT_EQ(sum.timings.remeshes, 1 + steps / 30) << "initial remesh + one per interval";
  EXPECT_EQ(sum.timings.solves, steps) << "fluid every step";
  EXPECT_EQ(obs.series.size(), static_cast<std::size_t>(steps / 10)) << "series every 10 steps";
  EXPECT_NEAR(g.last_force_.y, R * s.levels_Q.back() * 1e-3, 1e-12) << "fluid force handed to the DEM";
}

TEST(InjectionLoop, FluidSubsteppingPassesMeanVelocitiesAndHoldsForces) {
  const double dt = 1e-4;
  const Vec3 v{3.0, -0.5, 0.7};  // crosses the x and z periods during the run
  Ballistic g(v, dt);
  Resistor f(1e5, 0.0);
  auto s = settings({1e-3});
  s.fluid_interval = 4;
  s.remesh_interval = 1000;
  InjectionLoop loop(s, g, f);
  Collect obs;
  const auto sum = loop.run(obs);
  EXPECT_NEAR(f.seen_velocity.x, v.x, 1e-9) << "mean velocity = displacement / (k dt), wrapped in x";
  EXPECT_NEAR(f.seen_velocity.y, v.y, 1e-9);
  EXPECT_NEAR(f.seen_velocity.z, v.z, 1e-9) << "wrapped in z";
  EXPECT_NEAR(static_cast<double>(sum.timings.solves), std::ceil(static_cast<double>(sum.timings.steps) / 4.0), 2.0)
      << "one solve per 4 steps";
  EXPECT_EQ(g.sets_, sum.timings.solves) << "forces handed over once per solve";
}

TEST(InjectionLoop, DisplacementTriggerRemeshes) {
  const double dt = 1e-4;
  Ballistic g({1.0, 0, 0}, dt);  // 1e-4 m per step
  Resistor f(1e5, 0.0);
  auto s = settings({1e-3});
  s.remesh_interval = 0;
  s.remesh_displacement = 0.0025;  // every 25 steps (strictly more than 0.0025 m: 26th step)
  InjectionLoop loop(s, g, f);
  Collect obs;
  const auto sum = loop.run(obs);
  EXPECT_NEAR(static_cast<double>(sum.timings.remeshes - 1), static_cast<double>(sum.timings.steps) / 26.0, 1.0)
      << "remesh when the displacement since the last remesh exceeds the threshold";
}

TEST(InjectionLoop, SteadyModeWaitsForRelaxation) {
  const double dt = 1e-4, tau = 0.005;
  Ballistic g({0, 0, 0}, dt);
  Resistor f(1e5, tau);
  f.dt_solve = dt;
  auto s = settings({1e-3});
  s.hold.mode = HoldSpec::Mode::Steady;
  s.hold.window = 0.005;
  s.hold.tolerance = 1e-4;
  s.hold.min_duration = 0.0;
  s.hold.max_duration = 1.0;
  InjectionLoop loop(s, g, f);
  Collect obs;
  (void)loop.run(obs);
  ASSERT_EQ(obs.levels.size(), 1u);
  const double p_inf = 1e5 * s.levels_Q[0] / 1000.0;
  EXPECT_TRUE(obs.levels[0].steady);
  EXPECT_NEAR(obs.levels[0].p_star, p_inf, 2e-3 * p_inf) << "relaxed to R Q within the tolerance";
  EXPECT_GT(obs.levels[0].sim_time_s, 5 * tau) << "not ended before the relaxation";
}

TEST(InjectionLoop, ProgressFollowsLevelsThatEndBeforeTheirCap) {
  // Six levels of a constant resistor held "until steady": each ends after min_duration +
  // about a window (0.02 s = 200 steps), a tenth of its 0.2 s cap. The reported fraction (in
  // levels, what the ETA extrapolates) must follow the steps actually done, not assume full caps.
  const double dt = 1e-4;
  Ballistic g({0, 0, 0}, dt);
  Resistor f(1e5, 0.0);
  auto s = settings({1e-3, 2e-3, 3e-3, 4e-3, 5e-3, 6e-3});
  s.hold.mode = HoldSpec::Mode::Steady;
  s.hold.window = 0.005;
  s.hold.tolerance = 1e-4;
  s.hold.min_duration = 0.015;
  s.hold.max_duration = 0.2;
  struct Watch final : LoopObserver {
    std::vector<ProgressInfo> reports;
    void on_progress(const ProgressInfo& p) override { reports.push_back(p); }
  } obs;
  InjectionLoop loop(s, g, f);
  const auto sum = loop.run(obs);
  ASSERT_GT(obs.reports.size(), 6u);
  const double total = static_cast<double>(sum.timings.steps);
  ASSERT_LT(sum.sim_time_s, 0.25 * 6 * s.hold.max_duration) << "levels ended well before their cap";
  for (std::size_t i = 0; i < obs.reports.size(); ++i) {
    const ProgressInfo& p = obs.reports[i];
    // the progress line shows floor(fraction) levels done: the running level must not count
    EXPECT_GE(p.fraction, p.level) << "report " << i << ": the levels before the running one are done";
    EXPECT_LT(p.fraction, p.level + 1) << "report " << i << ": the running level " << p.level << " is not done";
    if (p.level == 0) continue;  // before any level has ended, the cap is all there is
    const double steps_done = 100.0 * static_cast<double>(i + 1);  // a report every 100 steps
    const double actual = 6.0 * steps_done / total;
    EXPECT_NEAR(p.fraction, actual, 0.5)
        << "fraction in levels = 6 x steps done / all steps, within half a level (report " << i << ")";
    if (i > 0) {
      EXPECT_GE(p.fraction, obs.reports[i - 1].fraction - 0.25) << "no large step back";
    }
  }
}

TEST(InjectionLoop, LevelOutputsFollowASolveEvenAfterARemeshAtTheLevelEnd) {
  // 100 steps per level and a remesh every 100 steps: every level ends on a remesh. The level's
  // outputs (the pore network VTK of the flow model) must not come from an unsolved mesh.
  const double dt = 1e-4;
  Ballistic g({0, 0, 0}, dt);
  Resistor f(1e5, 0.0);
  auto s = settings({1e-3, 2e-3, 3e-3});
  s.remesh_interval = 100;
  struct Watch final : LoopObserver {
    std::vector<bool> solved;
    void on_level(const LevelRecord&, const GranularModel&, const FlowModel& fm, std::span<const Vec3>) override {
      solved.push_back(dynamic_cast<const Resistor&>(fm).solved_since_remesh());
    }
  } obs;
  InjectionLoop loop(s, g, f);
  const auto sum = loop.run(obs);
  ASSERT_EQ(obs.solved.size(), 3u);
  EXPECT_EQ(sum.timings.remeshes, 1 + sum.timings.steps / 100) << "a remesh at every level end";
  for (std::size_t i = 0; i < obs.solved.size(); ++i)
    EXPECT_TRUE(obs.solved[i]) << "level " << i << ": the flow was solved on the mesh its outputs show";
}

namespace {

// A flow model that records when the loop starts and finishes each remesh and on which positions.
class LaggedFlow final : public FlowModel {
 public:
  explicit LaggedFlow(const long* steps) : steps_(steps) {}
  void remesh(std::span<const Vec3> p, std::span<const double>) override {
    ++inline_remeshes;
    mesh_x = p[0].x;
  }
  void start_remesh(std::span<const Vec3> p, std::span<const double>) override {
    EXPECT_FALSE(in_build) << "one remesh in progress at a time";
    in_build = true;
    start_step.push_back(*steps_);
    build_x = p[0].x;
  }
  void finish_remesh(std::span<const Vec3> p, std::span<const double>) override {
    EXPECT_TRUE(in_build) << "finish after a start";
    EXPECT_EQ(p[0].x, build_x) << "the mesh put in use is the one of the start's positions";
    in_build = false;
    finish_step.push_back(*steps_);
    finish_x.push_back(build_x);
    mesh_x = build_x;
  }
  void save_state(ByteWriter&) const override {}
  void load_state(ByteReader&, std::span<const Vec3> p, std::span<const double> r) override { remesh(p, r); }
  void set_injection(double Q) override { Q_ = Q; }
  double solve(std::span<const Vec3>, std::span<const Vec3>) override { return 1e5 * Q_; }
  void forces(std::vector<Vec3>& f, std::vector<Vec3>& t) override {
    for (auto& v : f) v = Vec3{};
    for (auto& v : t) v = Vec3{};
  }
  double mass_residual() const override { return 0.0; }
  std::size_t cells() const override { return 1; }
  void write_network_vtk(const std::filesystem::path&, const std::filesystem::path&, bool) const override {}
  int inline_remeshes = 0;
  bool in_build = false;
  double mesh_x = -1.0, build_x = -1.0;
  std::vector<long> start_step, finish_step;
  std::vector<double> finish_x;

 private:
  const long* steps_;
  double Q_ = 0.0;
};

}  // namespace

TEST(InjectionLoop, BackgroundRemeshIsUsedExactlyLagStepsAfterItsStart) {
  const double dt = 1e-4;
  Ballistic g({1.0, 0, 0}, dt);
  auto s = settings({1e-3, 2e-3});
  s.remesh_interval = 30;
  s.remesh_lag = 10;
  long steps = 0;  // the loop's step count, as the observer saw it after the last step
  LaggedFlow f(&steps);
  InjectionLoop loop(s, g, f);
  struct Count final : LoopObserver {
    long* steps = nullptr;
    const InjectionLoop* loop = nullptr;
    bool checkpoint_due() override {
      *steps = loop->timings().steps;  // asked after every step
      return false;
    }
  } obs;
  obs.steps = &steps;
  obs.loop = &loop;
  const auto sum = loop.run(obs);
  EXPECT_EQ(f.inline_remeshes, 1) << "only the first remesh (begin) is in line";
  ASSERT_GE(f.start_step.size(), 5u) << "200 steps, a remesh due every 30";
  ASSERT_GE(f.finish_step.size(), f.start_step.size() - 1);
  for (std::size_t i = 0; i < f.finish_step.size(); ++i)
    EXPECT_EQ(f.finish_step[i] - f.start_step[i], 10) << "new mesh in use exactly remesh_lag steps after its start (" << i << ")";
  for (std::size_t i = 1; i < f.start_step.size(); ++i)
    EXPECT_EQ(f.start_step[i] - f.start_step[i - 1], 30) << "the count trigger counts from the start of the last remesh";
  EXPECT_EQ(sum.timings.remeshes, 1 + static_cast<long>(f.finish_step.size())) << "remeshes counted when put in use";
  EXPECT_THROW(
      {
        auto bad = settings({1e-3});
        bad.remesh_lag = 30;
        InjectionLoop l2(bad, g, f);
      },
      std::invalid_argument)
      << "a lag of remesh_interval steps or more is refused";
}

// A checkpoint written while a mesh is in build (background lag) holds its positions and the
// steps left: the resumed loop starts that build again and puts it in use at the same step, on the
// same positions, as the uninterrupted loop.
TEST(InjectionLoop, CheckpointWithAMeshInBuildResumesAtTheSameSteps) {
  const double dt = 1e-4;
  auto s = settings({1e-3, 2e-3});
  s.remesh_interval = 30;
  s.remesh_lag = 10;
  struct Saver final : LoopObserver {
    long* steps = nullptr;
    const InjectionLoop* loop = nullptr;
    long save_at = -1;
    std::string bytes;
    bool checkpoint_due() override {
      *steps = loop->timings().steps;
      return *steps == save_at;
    }
    void on_checkpoint(const InjectionLoop& l, bool level_end) override {
      if (level_end || !bytes.empty()) return;
      ByteWriter w;
      l.save(w);
      bytes = w.bytes();
    }
  };
  long steps_a = 0, steps_b = 0;
  Ballistic ga({1.0, 0.0, 0.0}, dt), gb({1.0, 0.0, 0.0}, dt);
  LaggedFlow fa(&steps_a), fb(&steps_b);
  InjectionLoop a(s, ga, fa);
  Saver oa;
  oa.steps = &steps_a;
  oa.loop = &a;
  oa.save_at = 35;  // the first build starts after step 30 and is used after step 40
  const auto sa = a.run(oa);
  ASSERT_FALSE(oa.bytes.empty()) << "a checkpoint at step 35";
  ASSERT_GE(fa.start_step.size(), 2u);
  ASSERT_EQ(fa.start_step[0], 29) << "the first build starts after step 30 (the stand-in sees the count of the step before)";

  InjectionLoop b(s, gb, fb);
  ByteReader r(oa.bytes);
  b.load(r);
  EXPECT_TRUE(fb.in_build) << "the resumed loop builds the mesh that was in build again";
  EXPECT_EQ(fb.build_x, fa.finish_x[0]) << "... on the positions of its start";
  Saver ob;
  ob.steps = &steps_b;
  ob.loop = &b;
  steps_b = 35;
  const auto sb = b.run(ob);
  ASSERT_EQ(fb.finish_x.size(), fa.finish_x.size()) << "the same remeshes put in use";
  for (std::size_t i = 0; i < fa.finish_x.size(); ++i) {
    EXPECT_EQ(fb.finish_step[i], fa.finish_step[i]) << "put in use at the same step (" << i << ")";
    EXPECT_EQ(fb.finish_x[i], fa.finish_x[i]) << "on the same positions (" << i << ")";
  }
  EXPECT_EQ(sb.timings.remeshes, sa.timings.remeshes);
  EXPECT_EQ(sb.timings.steps, sa.timings.steps);
  EXPECT_EQ(gb.positions()[0].x, ga.positions()[0].x) << "the same final state";
}

// A non-finite fluid force or torque stops the run with a message at the step it appears, for a
// NaN, an infinity of either sign, and not for the largest finite value.
TEST(InjectionLoop, NonFiniteFluidForceStopsTheRun) {
  const double dt = 1e-4;
  for (const double bad : {std::nan(""), HUGE_VAL, -HUGE_VAL, std::numeric_limits<double>::max()}) {
    Ballistic g({0, 0, 0}, dt);
    Resistor f(2e5, 0.0);
    f.poison_after = 5;
    f.poison = bad;
    InjectionLoop loop(settings({1e-3}), g, f);
    Collect obs;
    if (std::isfinite(bad)) {
      EXPECT_NO_THROW(loop.run(obs)) << "a finite torque component " << bad << " is not an error";
      continue;
    }
    try {
      loop.run(obs);
      ADD_FAILURE() << "a torque component " << bad << " must stop the run";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("non-finite fluid force"), std::string::npos) << e.what();
    }
    EXPECT_EQ(f.solves, 6) << "stopped at the first solve that gave it";
  }
}

// The remesh trigger's displacement: the largest minimum-image distance between two sets of
// positions, against the distance over the images k l, k = -2..2, taken directly; for wrapped
// positions (the loop's case, |d| < l) and for unwrapped ones (the general path), periodic x and
// z or a walled z (period 0).
TEST(InjectionLoop, MaxDisplacementIsTheLargestMinimumImageDistance) {
  std::uint64_t state = 99;
  auto uniform = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  const double lx = 1.3, lz = 0.4;
  for (const bool wrapped : {true, false})
    for (const double pz : {lz, 0.0}) {
      std::vector<Vec3> a, b;
      double expect = 0.0;
      for (int i = 0; i < 500; ++i) {
        const double s = wrapped ? 1.0 : 3.0;
        a.push_back({s * lx * uniform(), uniform(), s * lz * uniform()});
        b.push_back({s * lx * uniform(), uniform(), s * lz * uniform()});
        double best = HUGE_VAL;
        for (int kx = -3; kx <= 3; ++kx)
          for (int kz = -3; kz <= 3; ++kz) {
            if (pz == 0.0 && kz != 0) continue;
            const Vec3 d{a.back().x - b.back().x + kx * lx, a.back().y - b.back().y, a.back().z - b.back().z + kz * pz};
            best = std::min(best, std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z));
          }
        expect = std::max(expect, best);
      }
      EXPECT_NEAR(max_displacement(a, b, lx, pz), expect, 1e-14)
          << "max over spheres of min over images |a - b + k l| (wrapped " << wrapped << ", period z " << pz << ")";
    }
}
