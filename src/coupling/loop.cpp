#include "coupling/loop.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>

#include "core/binary.hpp"
#include "core/error.hpp"
#include "measure/bed.hpp"

namespace fluidize::coupling {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// minimum image along a periodic axis; a period <= 0 marks a walled axis (no image)
double wrap_delta(double d, double period) {
  return period > 0.0 ? d - period * std::floor(d / period + 0.5) : d;
}

// true when every component is finite. The comparisons are independent (no chain of sums, as
// the check once was: 30,000 dependent additions, ~40 us a solve), so GCC vectorises the loop.
bool all_finite(std::span<const Vec3> a) {
  constexpr double kMax = std::numeric_limits<double>::max();
  int bad = 0;
  for (const Vec3& v : a)
    bad |= static_cast<int>(!(std::abs(v.x) <= kMax)) | static_cast<int>(!(std::abs(v.y) <= kMax)) |
           static_cast<int>(!(std::abs(v.z) <= kMax));
  return bad == 0;
}

}  // namespace

void LoopSettings::check() const {
  scales.check();
  hold.check();
  if (levels_Q.empty()) throw std::invalid_argument("LoopSettings: no levels");
  for (double q : levels_Q)
    if (!(std::isfinite(q) && q >= 0.0)) throw std::invalid_argument("LoopSettings: level flux must be >= 0");
  if (remesh_interval < 0 || remesh_displacement < 0.0 || remesh_min_displacement < 0.0 ||
      (remesh_interval == 0 && remesh_displacement == 0.0))
    throw std::invalid_argument("LoopSettings: need a remesh trigger");
  if (remesh_lag < 0 || (remesh_interval > 0 && remesh_lag >= remesh_interval))
    throw std::invalid_argument("LoopSettings: remesh_lag must be >= 0 and < remesh_interval");
  if (fluid_interval < 1 || series_interval < 1) throw std::invalid_argument("LoopSettings: intervals must be >= 1");
  if (!(region_width > 0.0) || !(height_column > 0.0))
    throw std::invalid_argument("LoopSettings: region_width and height_column must be > 0");
}

double max_displacement(std::span<const Vec3> a, std::span<const Vec3> b, double period_x,
                        double period_z) {
  // Called every step (the remesh trigger). Positions are wrapped into [0, l) on a periodic
  // axis, so |d| < l there and the minimum image's length is min(|d|, l - |d|): exact (Sterbenz),
  // the same lengths as wrap_delta's, with no floor per axis, so the loop vectorises. Any
  // |d| >= l (positions not wrapped) takes wrap_delta instead, below.
  const double lx = period_x > 0.0 ? period_x : HUGE_VAL, lz = period_z > 0.0 ? period_z : HUGE_VAL;
  double m2 = 0.0;
  int far = 0;
  const std::size_t n = std::min(a.size(), b.size());
  for (std::size_t i = 0; i < n; ++i) {
    const double ax = std::abs(a[i].x - b[i].x), az = std::abs(a[i].z - b[i].z), dy = a[i].y - b[i].y;
    far |= static_cast<int>(ax >= lx) | static_cast<int>(az >= lz);
    const double dx = std::min(ax, lx - ax), dz = std::min(az, lz - az);
    m2 = std::max(m2, dx * dx + dy * dy + dz * dz);
  }
  if (far != 0) {
    m2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 d{wrap_delta(a[i].x - b[i].x, period_x), a[i].y - b[i].y, wrap_delta(a[i].z - b[i].z, period_z)};
      m2 = std::max(m2, norm2(d));
    }
  }
  return std::sqrt(m2);
}

BedState measure_bed(const LoopSettings& s, const GranularModel& g) {
  BedState b;
  const auto pos = g.positions();
  const auto rad = g.radii();
  b.height = measure::bed_height(pos, rad, g.period_x(), g.period_z(), s.height_column);
  measure::BandRegion r;
  r.x0 = s.inlet_x0;
  r.width = std::min(s.region_width, g.period_x());
  r.y_lo = s.exclude_bottom;
  r.y_hi = b.height - s.exclude_top;
  if (!(r.y_hi > r.y_lo + 1e-12)) r.y_hi = r.y_lo + std::max(1e-9, b.height - r.y_lo);
  b.porosity = measure::band_porosity(pos, rad, g.period_x(), g.period_z(), r);
  return b;
}

InjectionLoop::InjectionLoop(LoopSettings settings, GranularModel& granular, FlowModel& flow)
    : s_(std::move(settings)),
      g_(granular),
      f_(flow),
      image_x_(granular.periodic_x() ? granular.period_x() : 0.0),
      image_z_(granular.periodic_z() ? granular.period_z() : 0.0) {
  s_.check();
  const std::size_t n = g_.size();
  force_.assign(n, Vec3{});
  torque_.assign(n, Vec3{});
  mean_vel_.assign(n, Vec3{});
}

void InjectionLoop::remesh() {
  const auto t0 = Clock::now();
  f_.remesh(g_.positions(), g_.radii());
  t_.remesh_s += seconds_since(t0);
  ++t_.remeshes;
  since_mesh_ = 0;
  const auto pos = g_.positions();
  at_remesh_.assign(pos.begin(), pos.end());
  since_remesh_ = 0;
}

void InjectionLoop::start_remesh() {
  const auto t0 = Clock::now();
  const auto pos = g_.positions();
  at_build_.assign(pos.begin(), pos.end());
  f_.start_remesh(at_build_, g_.radii());
  pending_ = true;
  pending_left_ = s_.remesh_lag;
  since_remesh_ = 0;
  t_.remesh_s += seconds_since(t0);
}

void InjectionLoop::finish_remesh() {
  const auto t0 = Clock::now();
  f_.finish_remesh(at_build_, g_.radii());  // waits for the build if it is not done
  t_.remesh_s += seconds_since(t0);
  ++t_.remeshes;
  since_mesh_ = 0;
  at_remesh_.swap(at_build_);
  at_build_.clear();
  pending_ = false;
}

// Remesh policy: count or displacement, whichever first.
void InjectionLoop::remesh_policy() {
  const auto t0 = Clock::now();
  bool due = s_.remesh_interval > 0 && since_remesh_ >= s_.remesh_interval;
  const bool floor = due && s_.remesh_min_displacement > 0.0;
  if (floor || (!due && s_.remesh_displacement > 0.0)) {
    const double moved = max_displacement(g_.positions(), at_remesh_, image_x_, image_z_);
    // the count trigger only once some grain has moved past the floor (checked again each step)
    if (floor) {
      due = moved > s_.remesh_min_displacement;
      if (!due && since_remesh_ == s_.remesh_interval) ++t_.remeshes_deferred;
    }
    if (!due && s_.remesh_displacement > 0.0) due = moved > s_.remesh_displacement;
  }
  t_.other_s += seconds_since(t0);
  if (due) {
    if (s_.remesh_lag > 0) {
      start_remesh();
    } else {
      remesh();
      since_solve_ = 0;  // solve on the new mesh at the next step
    }
  }
}

void InjectionLoop::do_step(double Q, int level, LoopObserver& obs, double& p_inlet) {
  const double dt = g_.time_step();
  const double coupled0 = t_.dem_s + t_.solve_s + t_.forces_s;
  const bool steady = since_mesh_ >= 2;
  // 1–2: fluid, every fluid_interval steps (and always first after a remesh).
  if (since_solve_ == 0 || since_solve_ >= s_.fluid_interval) {
    auto t0 = Clock::now();
    std::span<const Vec3> vel = g_.velocities();
    const auto pos = g_.positions();
    if (s_.fluid_interval > 1 && at_solve_.size() == pos.size() && since_solve_ > 0) {
      const double elapsed = static_cast<double>(since_solve_) * dt;
      for (std::size_t i = 0; i < pos.size(); ++i)
        mean_vel_[i] = Vec3{wrap_delta(pos[i].x - at_solve_[i].x, image_x_),
                            pos[i].y - at_solve_[i].y,
                            wrap_delta(pos[i].z - at_solve_[i].z, image_z_)} / elapsed;
      vel = mean_vel_;
    }
    p_inlet = f_.solve(pos, vel);
    if (!std::isfinite(p_inlet))
      throw std::runtime_error(fmt::format("inject: non-finite inlet pressure at t = {:g} s (level {})", sim_time_, level));
    max_residual_ = std::max(max_residual_, f_.mass_residual());
    t_.solve_s += seconds_since(t0);  // the mass check counts as part of the solve
    t0 = Clock::now();
    f_.forces(force_, torque_);
    if (!all_finite(force_) || !all_finite(torque_))
      throw std::runtime_error(fmt::format("inject: non-finite fluid force at t = {:g} s (level {})", sim_time_, level));
    g_.set_external(force_, torque_);
    t_.forces_s += seconds_since(t0);
    ++t_.solves;
    if (s_.fluid_interval > 1) at_solve_.assign(pos.begin(), pos.end());
    since_solve_ = 0;
  }
  // 3: DEM step.
  auto t0 = Clock::now();
  g_.step();
  t_.dem_s += seconds_since(t0);
  {
    if (level >= 0 && static_cast<std::size_t>(level) >= level_t_.size())
      level_t_.resize(static_cast<std::size_t>(level) + 1);
    if (level >= 0) {
      LevelTiming& lt = level_t_[static_cast<std::size_t>(level)];
      const double c = t_.dem_s + t_.solve_s + t_.forces_s - coupled0;
      ++lt.steps;
      lt.coupled_s += c;
      if (steady) {
        ++lt.steady_steps;
        lt.steady_coupled_s += c;
      }
      if (since_mesh_ == 0) {
        ++lt.first_steps;
        lt.first_coupled_s += c;
      }
    }
  }
  ++since_mesh_;
  ++since_solve_;
  ++since_remesh_;
  ++t_.steps;
  sim_time_ += dt;
  // A mesh in build is put in use after its lag; no trigger meanwhile.
  if (pending_) {
    if (--pending_left_ == 0) {
      finish_remesh();
      since_solve_ = 0;  // solve on the new mesh at the next step
    }
  } else {
    remesh_policy();
  }
  if (t_.steps % s_.series_interval == 0) {
    t0 = Clock::now();
    SeriesRecord r;
    r.time_s = sim_time_;
    r.level = level;
    r.Q = Q;
    r.q_star = s_.scales.q_star(Q);
    r.p_inlet_pa = p_inlet;
    r.p_star = s_.scales.p_star(p_inlet);
    r.kinetic_energy_j = g_.kinetic_energy();
    // the DEM state, checked once per series row (cheap): a NaN must stop the run with a message,
    // not reach a measure or a file
    bool finite = std::isfinite(r.kinetic_energy_j);
    for (const Vec3& x : g_.positions()) finite = finite && std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z);
    if (!finite)
      throw std::runtime_error(fmt::format("inject: the particle state became non-finite at t = {} s (level {}, "
                                           "step {}, dt = {} s)", format_number(sim_time_), level, t_.steps,
                                           format_number(dt)));
    r.height = measure::bed_height(g_.positions(), g_.radii(), g_.period_x(), g_.period_z(), s_.height_column);
    obs.on_series(r);
    t_.other_s += seconds_since(t0);
  }
}

void InjectionLoop::begin(LoopObserver& obs) {
  if (begun_) throw std::logic_error("InjectionLoop::begin: called twice");
  begun_ = true;
  if (!restored_) {
    start_ = Clock::now();
    remesh();
    t_.remesh_start_s = t_.remesh_s;
    since_solve_ = 0;
    p_inlet_ = 0.0;
    // Zero-flux settling before the first level (series level = -1).
    f_.set_injection(0.0);
    current_Q_ = 0.0;
  }
  if (!started_) settle(obs);
}

void InjectionLoop::settle(LoopObserver& obs) {
  const double dt = g_.time_step();
  const double settle_n = std::floor(s_.settle / dt + 0.5);
  if (!(settle_n < 1e15))  // the inject verb refuses this before the run (check_run_size)
    throw std::invalid_argument("InjectionLoop: settle time / dt is not a step count");
  const auto settle_steps = static_cast<long>(settle_n);
  while (settle_done_ < settle_steps) {
    do_step(0.0, -1, obs, p_inlet_);
    ++settle_done_;
    if (obs.checkpoint_due()) obs.on_checkpoint(*this, false);
  }
  const BedState initial = measure_bed(s_, g_);
  started_ = true;
  obs.on_start(g_, f_);
  sum_.initial_porosity = initial.porosity;
  sum_.initial_height = initial.height;
}

void InjectionLoop::step(double Q, LoopObserver& obs) {
  if (!begun_) throw std::logic_error("InjectionLoop::step: begin() first");
  if (Q != current_Q_) {
    f_.set_injection(Q);
    since_solve_ = 0;  // the new flux takes effect at once
    current_Q_ = Q;
  }
  do_step(Q, level_, obs, p_inlet_);
}

LevelRecord InjectionLoop::hold_level(double Q, LoopObserver& obs) {
  if (!begun_) throw std::logic_error("InjectionLoop::hold_level: begin() first");
  const double dt = g_.time_step();
  const int lev = level_;
  const int nlev = std::max(static_cast<int>(s_.levels_Q.size()), lev + 1);
  // Progress in simulated time: a level held "until steady" often ends before its cap, so the
  // remaining levels are expected to last the mean share of the cap the finished ones used (the
  // full cap before any has finished).
  const double cap = s_.hold.mode == HoldSpec::Mode::Duration ? s_.hold.duration : s_.hold.max_duration;
  if (in_level_) {  // resumed inside this level (load): its clock and step count are back
    if (Q != level_Q_) throw std::logic_error("InjectionLoop::hold_level: the resumed level has another flux");
  } else {
    f_.set_injection(Q);
    current_Q_ = Q;
    since_solve_ = 0;  // the new flux takes effect at once
    clock_.emplace(s_.hold, s_.scales.sigma0);
    level_k_ = 0;
    level_Q_ = Q;
    in_level_ = true;
  }
  LevelClock& clock = *clock_;
  const long steps0 = t_.steps;
  const auto wall0 = Clock::now();
  long& k = level_k_;  // steps in this level; time = k dt without accumulated round-off
  while (!clock.done()) {
    const bool solving = since_solve_ == 0 || since_solve_ >= s_.fluid_interval;
    do_step(Q, lev, obs, p_inlet_);
    const double t = static_cast<double>(++k) * dt;
    if (solving) clock.add(t, p_inlet_);
    if (t_.steps % 100 == 0) {
      ProgressInfo pi;
      pi.level = lev;
      pi.levels = nlev;
      const double tl = clock.time(), rem = std::max(0.0, cap - tl);
      const double expect = lev > 0 ? cap * share_used_ / lev : cap;
      const double left = std::max(0.0, std::min(rem, expect - tl)) + (nlev - lev - 1) * expect;
      const double done = sim_done_ + tl;
      // the estimate, kept within the running level: `lev` levels are done, not lev + 1
      const double est = done + left > 0 ? nlev * done / (done + left) : lev;
      pi.fraction = std::clamp(est, static_cast<double>(lev), std::nextafter(lev + 1.0, 0.0));
      pi.q_star = s_.scales.q_star(Q);
      pi.p_star = s_.scales.p_star(p_inlet_);
      const double w = seconds_since(wall0);
      pi.steps_per_s = w > 0 ? static_cast<double>(t_.steps - steps0) / w : 0.0;
      pi.sim_time_s = sim_time_;
      obs.on_progress(pi);
    }
    if (!clock.done() && obs.checkpoint_due()) obs.on_checkpoint(*this, false);
  }
  if (since_solve_ == 0) {
    // A remesh at the level's last step leaves the new mesh without pressures: solve it now so
    // that the level's outputs (pore network VTK) hold them. The next step solves the same
    // positions and velocities again, so the run itself is unchanged.
    const auto ts = Clock::now();
    if (!std::isfinite(f_.solve(g_.positions(), g_.velocities())))
      throw std::runtime_error(fmt::format("inject: non-finite inlet pressure at t = {:g} s (level {})", sim_time_, lev));
    t_.solve_s += seconds_since(ts);  // timed with the solves, not counted as a step's solve
  }
  {
    const double tl = static_cast<double>(k) * dt;
    sim_done_ += tl;
    share_used_ += cap > 0 ? std::min(1.0, tl / cap) : 1.0;
  }
  const auto t0 = Clock::now();
  const BedState bed = measure_bed(s_, g_);
  t_.other_s += seconds_since(t0);
  const WindowStats w = clock.level_stats();
  LevelRecord r;
  r.q_star = s_.scales.q_star(Q);
  r.Q = Q;
  r.p_inlet_pa = w.mean;
  r.p_star = s_.scales.p_star(w.mean);
  r.p_star_std = w.std / s_.scales.sigma0;
  r.p_star_sem = std::isfinite(w.sem) ? w.sem / s_.scales.sigma0 : 0.0;
  r.oscillation_period_s = w.period;
  r.extended = w.extended;
  r.porosity = bed.porosity;
  r.height = bed.height;
  r.qk_star = s_.scales.qk_star(Q, bed.porosity);
  r.qk_pfv_star = s_.scales.qk_pfv_star(Q, bed.porosity);
  r.steady = clock.steady();
  r.sim_time_s = sim_time_;
  r.wall_time_s = seconds_since(start_);
  r.level = lev;
  r.direction = level_direction(previous_Q_, Q);
  r.steps = t_.steps;
  previous_Q_ = Q;
  ++level_;
  in_level_ = false;
  clock_.reset();
  sum_.levels.push_back(r);
  obs.on_level(r, g_, f_, force_);
  obs.on_checkpoint(*this, true);
  return r;
}

RunSummary InjectionLoop::summary() {
  const BedState fin = measure_bed(s_, g_);
  sum_.final_porosity = fin.porosity;
  sum_.final_height = fin.height;
  sum_.max_mass_residual = max_residual_;
  sum_.sim_time_s = sim_time_;
  t_.total_s = seconds_since(start_);
  sum_.timings = t_;
  sum_.level_timings = level_t_;
  return sum_;
}

RunSummary InjectionLoop::run(LoopObserver& obs) {
  begin(obs);
  while (static_cast<std::size_t>(level_) < s_.levels_Q.size()) hold_level(s_.levels_Q[static_cast<std::size_t>(level_)], obs);
  return summary();
}

namespace {
constexpr std::uint32_t kLoopStateTag = 0x4c4f4f50;  // "LOOP"
}

void InjectionLoop::save(ByteWriter& w) const {
  w.put(kLoopStateTag);
  w.put<std::uint64_t>(s_.levels_Q.size());
  w.put<std::uint8_t>(started_ ? 1 : 0);
  w.put<std::int64_t>(settle_done_);
  w.put(p_inlet_);
  w.put(current_Q_);
  w.put(previous_Q_);
  w.put<std::int32_t>(level_);
  w.put(sim_done_);
  w.put(share_used_);
  w.put(seconds_since(start_));  // wall time so far (the resumed run's wall clock goes on from it)
  w.put_vector(sum_.levels);
  w.put(sum_.initial_porosity);
  w.put(sum_.initial_height);
  for (const auto* a : {&force_, &torque_, &at_remesh_, &at_solve_, &mean_vel_}) w.put_vector(*a);
  w.put<std::int64_t>(since_remesh_);
  w.put<std::int64_t>(since_solve_);
  w.put(sim_time_);
  w.put(t_);
  w.put(max_residual_);
  w.put<std::uint8_t>(in_level_ ? 1 : 0);
  if (in_level_) {
    w.put<std::int64_t>(level_k_);
    w.put(level_Q_);
    clock_->save(w);
  }
  if (s_.remesh_lag > 0) {  // a mesh in build: its positions and the steps left (only with a lag,
                            // so that a run without one keeps its checkpoint format)
    w.put<std::uint8_t>(pending_ ? 1 : 0);
    if (pending_) {
      w.put<std::int64_t>(pending_left_);
      w.put_vector(at_build_);
    }
  }
  g_.save_state(w);
  f_.save_state(w);
}

void InjectionLoop::load(ByteReader& r) {
  if (begun_) throw std::logic_error("InjectionLoop::load: after begin()");
  if (r.get<std::uint32_t>() != kLoopStateTag) throw std::runtime_error("checkpoint: no loop state");
  if (r.get<std::uint64_t>() != s_.levels_Q.size()) throw std::runtime_error("checkpoint: the schedule has another level count");
  started_ = r.get<std::uint8_t>() != 0;
  settle_done_ = static_cast<long>(r.get<std::int64_t>());
  r.get(p_inlet_);
  r.get(current_Q_);
  r.get(previous_Q_);
  level_ = r.get<std::int32_t>();
  r.get(sim_done_);
  r.get(share_used_);
  const double elapsed = r.get<double>();
  r.get_vector(sum_.levels);
  r.get(sum_.initial_porosity);
  r.get(sum_.initial_height);
  const std::size_t n = g_.size();
  for (auto* a : {&force_, &torque_, &at_remesh_, &at_solve_, &mean_vel_}) r.get_vector(*a);
  if (force_.size() != n || torque_.size() != n || at_remesh_.size() != n || mean_vel_.size() != n ||
      (!at_solve_.empty() && at_solve_.size() != n))
    throw std::runtime_error("checkpoint: the loop's arrays do not fit the particle count");
  if (level_ < 0 || static_cast<std::size_t>(level_) > s_.levels_Q.size() || sum_.levels.size() != static_cast<std::size_t>(level_))
    throw std::runtime_error("checkpoint: the level count is out of range");
  since_remesh_ = static_cast<long>(r.get<std::int64_t>());
  since_solve_ = static_cast<long>(r.get<std::int64_t>());
  r.get(sim_time_);
  r.get(t_);
  r.get(max_residual_);
  in_level_ = r.get<std::uint8_t>() != 0;
  if (in_level_) {
    level_k_ = static_cast<long>(r.get<std::int64_t>());
    r.get(level_Q_);
    clock_.emplace(s_.hold, s_.scales.sigma0);
    clock_->load(r);
  }
  pending_ = false;
  if (s_.remesh_lag > 0) {
    pending_ = r.get<std::uint8_t>() != 0;
    if (pending_) {
      pending_left_ = static_cast<long>(r.get<std::int64_t>());
      r.get_vector(at_build_);
      if (pending_left_ < 1 || pending_left_ > s_.remesh_lag || at_build_.size() != n)
        throw std::runtime_error("checkpoint: the mesh in build does not fit the particles or the lag");
    }
  }
  g_.load_state(r);
  // the pore model: its mesh again on the positions of the last remesh, at the current flux
  f_.set_injection(current_Q_);
  f_.load_state(r, at_remesh_, g_.radii());
  if (pending_) f_.start_remesh(at_build_, g_.radii());  // the mesh in build, again
  start_ = Clock::now() - std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(elapsed));
  restored_ = true;
}

}  // namespace fluidize::coupling
