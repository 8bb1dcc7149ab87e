#include "coupling/adapters.hpp"

#include <stdexcept>
#include <utility>

#include "core/binary.hpp"

#include <algorithm>
#include <cmath>

#include "io/vtk.hpp"

namespace fluidize::coupling {

DemGranular::DemGranular(const Packing& packing, const dem::SystemConfig& config)
    : sys_(packing, config),
      periodic_x_(config.boundaries.periodic_x),
      periodic_z_(config.boundaries.periodic_z) {}

void DemGranular::set_external(std::span<const Vec3> force, std::span<const Vec3> torque) {
  auto f = sys_.external_forces();
  auto t = sys_.external_torques();
  std::copy(force.begin(), force.begin() + static_cast<std::ptrdiff_t>(std::min(force.size(), f.size())), f.begin());
  std::copy(torque.begin(), torque.begin() + static_cast<std::ptrdiff_t>(std::min(torque.size(), t.size())), t.begin());
}

PfvFlow::PfvFlow(const pfv::FlowParams& params, const pfv::Injection& inlet, const pfv::FlowBox& box)
    : flow_(params), inlet_(inlet), box_(box) {
  box_.top = 0.0;  // follows the top of the packing at each remesh
  flow_.set_injection(inlet_);
}

PfvFlow::~PfvFlow() { join_build(); }

void PfvFlow::join_build() {
  if (worker_.joinable()) worker_.join();
}

void PfvFlow::remesh(std::span<const Vec3> positions, std::span<const double> radii) {
  if (worker_.joinable()) throw std::logic_error("PfvFlow::remesh: a background remesh is in progress");
  flow_.remesh(positions, radii, box_);  // widens the ghost band itself when needed
  count_remesh(flow_.timings());
}

void PfvFlow::start_remesh(std::span<const Vec3> positions, std::span<const double> radii) {
  if (worker_.joinable()) throw std::logic_error("PfvFlow::start_remesh: a background remesh is in progress");
  build_positions_.assign(positions.begin(), positions.end());
  build_radii_.assign(radii.begin(), radii.end());
  built_ = pfv::FlowMesh{};
  failed_ = nullptr;
  // The thread inherits the caller's signal mask (the inject verb blocks SIGINT and SIGTERM in
  // every thread and polls them), so no signal handler runs inside the build.
  worker_ = std::thread([this] {
    try {
      built_ = flow_.build(build_positions_, build_radii_, box_, 1);
    } catch (...) {
      failed_ = std::current_exception();
    }
  });
}

void PfvFlow::finish_remesh(std::span<const Vec3> positions, std::span<const double> radii) {
  if (!worker_.joinable()) {  // nothing started: in line
    remesh(positions, radii);
    return;
  }
  worker_.join();
  if (failed_) std::rethrow_exception(std::exchange(failed_, nullptr));
  const pfv::FlowTimings t = built_.timings();
  flow_.commit(std::move(built_));
  count_remesh(t);
}

void PfvFlow::count_remesh(const pfv::FlowTimings& t) {
  split_.triangulate_cpu_s += t.triangulate_cpu_s;
  split_.geometry_cpu_s += t.geometry_cpu_s;
  split_.factorize_cpu_s += t.factorize_cpu_s;
  split_.analyse_cpu_s += t.analyse_cpu_s;
  ++split_.remeshes;
  if (t.ordering_reused) ++split_.orderings_reused;
}

void PfvFlow::set_injection(double Q) {
  inlet_.flux = Q;
  flow_.set_injection(inlet_);
}

double PfvFlow::solve(std::span<const Vec3> /*positions*/, std::span<const Vec3> velocities) {
  flow_.set_velocities(velocities);
  (void)flow_.solve();
  return flow_.inlet_pressure();
}

void PfvFlow::forces(std::vector<Vec3>& force, std::vector<Vec3>& torque) {
  flow_.compute_forces();
  const auto& f = flow_.forces();
  const auto& t = flow_.torques();
  force.assign(f.begin(), f.end());
  torque.assign(t.begin(), t.end());
}

double PfvFlow::mass_residual() const {
  const auto mb = flow_.global_balance();
  const double scale = std::max({std::abs(mb.injected), std::abs(mb.outflow_top), std::abs(mb.volume_rate)});
  if (!(scale > 1e-300)) return 0.0;
  return std::abs(mb.injected - mb.outflow_top - mb.volume_rate) / scale;
}

void PfvFlow::write_network_vtk(const std::filesystem::path& network_vtp, const std::filesystem::path& pores_vtu,
                                bool ascii) const {
  const PoreNetwork net = flow_.network();
  const auto format = ascii ? io::VtkFormat::ascii : io::VtkFormat::binary;
  io::write_network_vtp(network_vtp, net, {}, format);
  io::write_pores_vtu(pores_vtu, net, {}, format);
}

void PfvFlow::save_state(ByteWriter& w) const {
  w.put(flow_.ghost_band());
  w.put<std::int32_t>(flow_.ghost_widenings());
  const auto sol = flow_.solution();
  w.put_vector(sol.rate);
  w.put_vector(sol.pressure);
  w.put_vector(sol.force);
  w.put_vector(sol.torque);
  w.put_vector(sol.product);  // the solve's carried A p (pfv/flow.hpp)
  w.put(sol.product_drift);
  const auto ord = flow_.ordering_state();
  w.put_vector(ord.permutation);
  w.put(ord.fresh_fill);
}

void PfvFlow::load_state(ByteReader& r, std::span<const Vec3> positions_at_remesh, std::span<const double> radii) {
  const double band = r.get<double>();
  const int widenings = r.get<std::int32_t>();
  flow_.restore_ghost_band(band, widenings);
  pfv::FlowSolver::Solution sol;
  r.get_vector(sol.rate);
  r.get_vector(sol.pressure);
  r.get_vector(sol.force);
  r.get_vector(sol.torque);
  r.get_vector(sol.product);
  sol.product_drift = r.get<double>();
  // the factor's ordering (pfv's ordering_reuse makes it depend on the mesh history): the rebuilt
  // mesh factors as the saved run's did, and the next remesh keeps it as that run would have
  pfv::FlowSolver::OrderingState ord;
  r.get_vector(ord.permutation);
  ord.fresh_fill = r.get<double>();
  flow_.restore_ordering(std::move(ord));
  flow_.remesh(positions_at_remesh, radii, box_);
  if (flow_.ghost_widenings() != widenings)
    throw std::runtime_error("checkpoint: the pore mesh rebuilt from the checkpoint needed another ghost band");
  flow_.restore_solution(std::move(sol));
}

void GranularModel::save_state(ByteWriter&) const { throw std::logic_error("this particle model has no checkpoints"); }
void GranularModel::load_state(ByteReader&) { throw std::logic_error("this particle model has no checkpoints"); }
void FlowModel::save_state(ByteWriter&) const { throw std::logic_error("this flow model has no checkpoints"); }
void FlowModel::load_state(ByteReader&, std::span<const Vec3>, std::span<const double>) {
  throw std::logic_error("this flow model has no checkpoints");
}

}  // namespace fluidize::coupling
