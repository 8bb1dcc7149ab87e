#include "coupling/adapters.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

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
    : params_(params), flow_(params), inlet_(inlet), box_(box) {
  box_.top = 0.0;  // follows the top of the packing at each remesh
  flow_.set_injection(inlet_);
}

void PfvFlow::remesh(std::span<const Vec3> positions, std::span<const double> radii) {
  // flow.hpp: a ghost band too narrow for the current packing is detected at remesh
  // (pfv::GhostBandTooNarrow). Loose, agitated layers (a chimney) need a wider band than the
  // settled layer: widen it by 1.5x (up to the documented maximum 10) and rebuild, keeping the
  // injection; later remeshes start from the wider band.
  for (;;) {
    try {
      flow_.remesh(positions, radii, box_);
      return;
    } catch (const pfv::GhostBandTooNarrow&) {
      if (params_.ghost_band >= 10.0) throw;
      params_.ghost_band = std::min(10.0, 1.5 * params_.ghost_band);
      flow_ = pfv::FlowSolver(params_);
      flow_.set_injection(inlet_);
      ++ghost_widenings_;
    }
  }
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

void PfvFlow::write_network_vtk(const std::filesystem::path& file) const {
  const auto net = flow_.network();
  io::VtkPolyData d;
  d.points = net.pore_center;
  io::VtkArray p{"pressure", 1, net.pore_pressure};
  io::VtkArray v{"volume", 1, net.pore_volume};
  io::VtkArray k{"kind", 1, {}};
  for (int x : net.pore_kind) k.values.push_back(x);
  d.point_data = {p, v, k};
  io::VtkArray g{"conductance", 1, {}}, q{"flux", 1, {}};
  for (std::size_t i = 0; i < net.throat_pores.size(); ++i) {
    if (i < net.throat_periodic.size() && net.throat_periodic[i]) continue;  // drawn across the box
    d.lines.push_back({net.throat_pores[i][0], net.throat_pores[i][1]});
    g.values.push_back(net.throat_conductance[i]);
    q.values.push_back(net.throat_flux[i]);
  }
  d.line_data = {g, q};
  d.field_data.emplace_back("top", flow_.top());
  io::write_vtp(file, d);
}

}  // namespace fluidize::coupling
