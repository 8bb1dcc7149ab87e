#include "coupling/session.hpp"

#include <cmath>

#include "core/error.hpp"

namespace fluidize::coupling {

/// Keeps the records in memory and forwards the level ends and the polls.
class InjectSession::Recorder final : public LoopObserver {
 public:
  explicit Recorder(InjectSession& s) : s_(s) {}
  void on_series(const SeriesRecord& r) override { s_.series_.push_back(r); }
  void on_level(const LevelRecord& r, const GranularModel&, const FlowModel&, std::span<const Vec3>) override {
    s_.levels_.push_back(r);
    if (s_.on_level) s_.on_level(r);
  }
  void on_progress(const ProgressInfo&) override {
    if (s_.poll) s_.poll();
  }

 private:
  InjectSession& s_;
};

InjectSession::InjectSession(const InjectConfig& config, const InjectOptions& options)
    : setup_(prepare_inject(config, options)),
      recorder_(std::make_unique<Recorder>(*this)),
      loop_(std::make_unique<InjectionLoop>(setup_.settings, *setup_.granular, *setup_.flow)) {}

InjectSession::~InjectSession() = default;

void InjectSession::begin() {
  if (!loop_->begun()) loop_->begin(*recorder_);
}

void InjectSession::step(long count) {
  begin();
  for (long k = 0; k < count; ++k) {
    loop_->step(Q_, *recorder_);
    if (poll && (k + 1) % 100 == 0) poll();
  }
}

void InjectSession::set_flux(double Q) {
  if (!(Q >= 0.0) || !std::isfinite(Q)) throw bad_input("argument", "flux", format_number(Q), "must be a finite number >= 0 m^3/s");
  Q_ = Q;
}

LevelRecord InjectSession::hold_level(double Q) {
  set_flux(Q);
  begin();
  return loop_->hold_level(Q, *recorder_);
}

RunSummary InjectSession::summary() {
  begin();
  return loop_->summary();
}

std::span<const double> InjectSession::pore_pressure() const { return setup_.flow->solver().pressures(); }

}  // namespace fluidize::coupling
