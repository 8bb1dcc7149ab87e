#include "coupling/run_measures.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/binary.hpp"
#include "core/constants.hpp"
#include "dem/system.hpp"
#include "io/atomic_file.hpp"
#include "measure/bed.hpp"
#include "measure/reading.hpp"

namespace fluidize::coupling {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void put_contacts(io::Snapshot& s, const std::vector<dem::ContactForce>& cs) {
  s.contact_i.reserve(cs.size());
  for (const auto& c : cs) {
    s.contact_i.push_back(c.i);
    s.contact_j.push_back(c.j);
    s.contact_force.push_back(c.force);
    s.contact_branch.push_back(c.branch);
    s.contact_point.push_back(c.point);
  }
}

}  // namespace

RunMeasures::RunMeasures(const std::filesystem::path& out, const InjectConfig& c, RunInfo info,
                         const DemGranular& granular, const PfvFlow& flow)
    : out_(out),
      fields_(c.measure.fields),
      snapshots_(c.measure.snapshots),
      params_(c.reading),
      info_(std::move(info)),
      granular_(granular),
      flow_(flow) {
  if (snapshots_) std::filesystem::create_directories(out_ / "snapshots");
  if (fields_) {
    std::filesystem::create_directories(out_ / "measure");
    summary_ = std::make_unique<measure::SummaryWriter>(out_ / "measure" / "measure.csv");
  }
}

io::Snapshot RunMeasures::snapshot(int level, std::span<const Vec3> fluid_force) const {
  io::Snapshot s;
  s.level = level;
  const auto pos = granular_.positions();
  const auto rad = granular_.radii();
  const auto vel = granular_.velocities();
  s.position.assign(pos.begin(), pos.end());
  s.radius.assign(rad.begin(), rad.end());
  s.velocity.assign(vel.begin(), vel.end());
  const bool averaged = mean_v_.size() == pos.size();
  if (averaged) {
    s.mean_velocity = mean_v_;
    s.mean_speed = mean_s_;
    s.mean_moment_diag = mean_md_;
    s.mean_moment_off = mean_mo_;
    s.velocity_window_s = info_.velocity_window;
  } else {  // no sample yet: the instantaneous values (moments below, from the contacts)
    s.mean_velocity = s.velocity;
    for (const auto& v : s.velocity) s.mean_speed.push_back(norm(v));
    s.velocity_window_s = 0.0;
  }
  s.fluid_force.assign(pos.size(), Vec3{});
  std::copy(fluid_force.begin(), fluid_force.begin() + static_cast<std::ptrdiff_t>(std::min(fluid_force.size(), pos.size())),
            s.fluid_force.begin());
  const dem::System& sys = granular_.system();
  if (sys.steps() > 0) {
    put_contacts(s, sys.contacts());
  } else {
    // no step yet (no settle): the contacts of the layer from one probe step on a copy
    dem::System probe(sys.packing(), sys.config());
    probe.step();
    put_contacts(s, probe.contacts());
  }
  if (!averaged) {
    const measure::ContactArrays ca{s.contact_i, s.contact_j, s.contact_force, s.contact_point};
    for (const auto& m : measure::stress_moments(s.position, ca, s.periodic_x ? s.period_x : 0.0,
                                                 s.periodic_z ? s.period_z : 0.0)) {
      s.mean_moment_diag.push_back({m.xx, m.yy, m.zz});
      s.mean_moment_off.push_back({m.xy, m.xz, m.yz});
    }
  }
  const pfv::PoreNetwork net = flow_.solver().network();
  s.pore_center = net.pore_center;
  s.pore_volume = net.pore_volume;
  s.pore_pressure = net.pore_pressure;
  s.pore_kind.assign(net.pore_kind.begin(), net.pore_kind.end());
  s.period_x = granular_.period_x();
  s.period_z = granular_.period_z();
  s.periodic_x = granular_.periodic_x();
  s.periodic_z = granular_.periodic_z();
  s.top = flow_.solver().top();
  s.sigma0 = info_.scales.sigma0;
  s.diameter = info_.scales.diameter;
  s.viscosity = info_.scales.viscosity;
  s.density = info_.density;
  s.fluid_density = info_.fluid_density;
  s.gravity = info_.gravity;
  s.kappa0_pfv = info_.kappa0_pfv;
  s.shape = info_.shape;
  s.x0 = info_.x0;
  s.z0 = info_.z0;
  s.width = info_.width;
  s.region_width = info_.region_width;
  s.exclude_bottom = info_.exclude_bottom;
  s.exclude_top = info_.exclude_top;
  s.height = measure::bed_height(pos, rad, s.period_x, s.period_z, info_.height_column);
  return s;
}

void RunMeasures::on_series(SeriesRecord& r) {
  if (!fields_ && !snapshots_) return;
  const auto t0 = Clock::now();
  const auto vel = granular_.velocities();
  // the contact stress moments of this sample
  std::vector<dem::ContactForce>& cs = sample_contacts_;
  granular_.system().contacts(cs);
  sample_i_.resize(cs.size());
  sample_j_.resize(cs.size());
  sample_force_.resize(cs.size());
  sample_point_.resize(cs.size());
  for (std::size_t k = 0; k < cs.size(); ++k) {
    sample_i_[k] = cs[k].i;
    sample_j_[k] = cs[k].j;
    sample_force_[k] = cs[k].force;
    sample_point_[k] = cs[k].point;
  }
  const auto mom = measure::stress_moments(granular_.positions(), {sample_i_, sample_j_, sample_force_, sample_point_},
                                           granular_.periodic_x() ? granular_.period_x() : 0.0,
                                           granular_.periodic_z() ? granular_.period_z() : 0.0);
  if (mean_v_.size() != vel.size()) {
    mean_v_.assign(vel.begin(), vel.end());
    mean_s_.resize(vel.size());
    mean_md_.resize(vel.size());
    mean_mo_.resize(vel.size());
    for (std::size_t i = 0; i < vel.size(); ++i) {
      mean_s_[i] = norm(vel[i]);
      mean_md_[i] = {mom[i].xx, mom[i].yy, mom[i].zz};
      mean_mo_[i] = {mom[i].xy, mom[i].xz, mom[i].yz};
    }
  } else {
    const double a = info_.velocity_window > 0 ? 1.0 - std::exp(-(r.time_s - last_sample_) / info_.velocity_window) : 1.0;
    for (std::size_t i = 0; i < vel.size(); ++i) {
      mean_v_[i] += a * (vel[i] - mean_v_[i]);
      mean_s_[i] += a * (norm(vel[i]) - mean_s_[i]);
      mean_md_[i] += a * (Vec3{mom[i].xx, mom[i].yy, mom[i].zz} - mean_md_[i]);
      mean_mo_[i] += a * (Vec3{mom[i].xy, mom[i].xz, mom[i].yz} - mean_mo_[i]);
    }
  }
  last_sample_ = r.time_s;
  if (fields_) {
    const double D = info_.scales.diameter;
    const double y_lo = info_.exclude_bottom, y_hi = std::max(y_lo + D, r.height - info_.exclude_top);
    const auto peak = measure::column_porosity_peak(granular_.positions(), granular_.radii(), granular_.period_x(),
                                                    granular_.period_z(), info_.x0, info_.region_width, y_lo, y_hi, D,
                                                    granular_.periodic_x());
    r.column_peak_height = peak.height;
    r.column_peak_porosity = peak.porosity;
    if (r.level != level_of_heights_) {
      level_heights_.clear();
      level_p_.clear();
      level_of_heights_ = r.level;
    }
    level_heights_.push_back(peak.height);
    level_p_.push_back(r.p_star);
  }
  seconds_ += seconds_since(t0);
}

void RunMeasures::on_start() {
  if (!fields_ && !snapshots_) return;
  const auto t0 = Clock::now();
  const io::Snapshot s = snapshot(-1, {});
  if (snapshots_) io::write_snapshot(out_ / "snapshots" / "start.snap", s);
  if (fields_) {
    const measure::LevelMeasures m = measure::measure_level(s, nullptr, params_);
    reference_ = measure::reference_of(m);
    measure::write_fields_csv(out_ / "measure" / "fields_start.csv", m);
  }
  seconds_ += seconds_since(t0);
}

const measure::ParticleFields* RunMeasures::on_level(LevelRecord& r, std::span<const Vec3> fluid_force) {
  if (!fields_ && !snapshots_) return nullptr;
  const auto t0 = Clock::now();
  io::Snapshot s = snapshot(r.level, fluid_force);
  s.direction = r.direction;
  s.time_s = r.sim_time_s;
  s.q_star = r.q_star;
  s.Q = r.Q;
  s.p_star = r.p_star;
  s.p_inlet_pa = r.p_inlet_pa;
  s.p_star_std = r.p_star_std;
  s.qk_star = r.qk_star;
  s.qk_pfv_star = r.qk_pfv_star;
  s.porosity = r.porosity;
  if (snapshots_) io::write_snapshot(out_ / "snapshots" / fmt::format("level_{:04}.snap", r.level), s);
  const measure::ParticleFields* out = nullptr;
  if (fields_) {
    last_ = measure::measure_level(s, reference_ ? &*reference_ : nullptr, params_);
    const bool mine = r.level == level_of_heights_;
    const int rises = mine ? measure::count_rises(level_heights_, params_.bubble_rise * last_.height,
                                                  params_.bubble_slack * info_.scales.diameter)
                           : 0;
    const double fluct = mine ? measure::level_fluctuation(level_p_) : 0.0;
    measure::BubbleParams bp;
    bp.min_p_std = params_.bubble_p_std;
    const bool bubbling = last_.has_reference && measure::is_bubbling(last_.zone.regime, rises, fluct, bp);
    r.porosity_laguerre = last_.porosity_laguerre;
    r.cavity_height = last_.has_reference ? last_.zone.cavity_ratio : -1.0;
    r.regime = last_.has_reference ? static_cast<int>(last_.zone.regime) : -1;
    r.bubbling = last_.has_reference ? (bubbling ? 1 : 0) : -1;
    r.cavity_height_motion = last_.motion.cavity_ratio;
    measure::write_fields_csv(out_ / "measure" / fmt::format("fields_{:04}.csv", r.level), last_);
    summary_->add(last_, s, rises, fluct, bubbling);
    if (r.direction > 0 && last_.has_reference) {
      if (cavity_q_ == 0.0 && last_.zone.regime != measure::Regime::static_expansion) cavity_q_ = r.q_star;
      if (chimney_q_ == 0.0 && last_.zone.regime == measure::Regime::chimney) chimney_q_ = r.q_star;
    }
    out = &last_.particles;
  }
  seconds_ += seconds_since(t0);
  return out;
}

void RunMeasures::close() {
  if (!summary_) return;
  summary_->close();
  // the parameters and the run's regime thresholds, as `fluidize measure` writes them
  nlohmann::json j;
  j["source"] = "inject (measure.fields)";
  j["cavity_onset_q_star"] = cavity_q_;
  j["chimney_q_star"] = chimney_q_;
  j["kernel_width_d"] = params_.kernel_width;
  j["grid_spacing_d"] = params_.grid_spacing;
  j["threshold"] = params_.threshold;
  j["chimney_margin_d"] = params_.chimney_margin;
  j["motion_threshold_m_s"] = params_.motion_threshold;
  j["zone_field"] = last_.zone_field;
  j["motion_field"] = last_.motion_field;
  j["measure_s"] = seconds_;
  io::write_json_atomic(out_ / "measure" / "measure.json", j);
}

void RunMeasures::save(ByteWriter& w) const {
  w.put_vector(mean_v_);
  w.put_vector(mean_md_);
  w.put_vector(mean_mo_);
  w.put_vector(mean_s_);
  w.put(last_sample_);
  w.put_vector(level_heights_);
  w.put_vector(level_p_);
  w.put<std::int32_t>(level_of_heights_);
  w.put<std::uint8_t>(reference_ ? 1 : 0);
  if (reference_) {
    w.put(reference_->grid);
    w.put_vector(reference_->sigma_yy);
    w.put_string(reference_->field);
  }
  w.put<std::uint8_t>(summary_ ? 1 : 0);
  if (summary_) {
    w.put_string(summary_->csv().text());
    w.put<std::uint64_t>(summary_->csv().rows());
  }
  w.put_string(last_.zone_field);
  w.put_string(last_.motion_field);
  w.put(cavity_q_);
  w.put(chimney_q_);
  w.put(seconds_);
}

void RunMeasures::load(ByteReader& r) {
  r.get_vector(mean_v_);
  r.get_vector(mean_md_);
  r.get_vector(mean_mo_);
  r.get_vector(mean_s_);
  r.get(last_sample_);
  r.get_vector(level_heights_);
  r.get_vector(level_p_);
  level_of_heights_ = r.get<std::int32_t>();
  if (r.get<std::uint8_t>() != 0) {
    measure::Reference ref;
    r.get(ref.grid);
    r.get_vector(ref.sigma_yy);
    ref.field = r.get_string();
    reference_ = std::move(ref);
  } else {
    reference_.reset();
  }
  const bool summary = r.get<std::uint8_t>() != 0;
  if (summary != static_cast<bool>(summary_)) throw std::runtime_error("checkpoint: measure.fields differs");
  if (summary_) {
    std::string text = r.get_string();
    const auto rows = r.get<std::uint64_t>();
    summary_->csv().restore(std::move(text), static_cast<std::size_t>(rows));
    summary_->csv().checkpoint();
  }
  last_.zone_field = r.get_string();
  last_.motion_field = r.get_string();
  r.get(cavity_q_);
  r.get(chimney_q_);
  r.get(seconds_);
}

}  // namespace fluidize::coupling
