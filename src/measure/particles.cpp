#include "measure/particles.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/constants.hpp"
#include "pfv/tessellation.hpp"

namespace fluidize::measure {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// minimum image along a periodic axis; a period <= 0 marks a walled axis (no image)
double wrap(double d, double period) { return period > 0.0 ? d - period * std::round(d / period) : d; }

/// −sym(f ⊗ l)
Sym3 minus_sym_outer(const Vec3& f, const Vec3& l) {
  return {-f.x * l.x,
          -f.y * l.y,
          -f.z * l.z,
          -0.5 * (f.x * l.y + f.y * l.x),
          -0.5 * (f.x * l.z + f.z * l.x),
          -0.5 * (f.y * l.z + f.z * l.y)};
}

}  // namespace

std::vector<Sym3> stress_moments(std::span<const Vec3> positions, const ContactArrays& c,
                                 double period_x, double period_z) {
  const std::size_t m = c.i.size();
  if (c.j.size() != m || c.force.size() != m || c.point.size() != m)
    throw std::invalid_argument("stress_moments: contact arrays differ in size");
  const auto n = static_cast<std::int64_t>(positions.size());
  std::vector<Sym3> out(positions.size());
  auto lever = [&](const Vec3& point, const Vec3& centre) {
    return Vec3{wrap(point.x - centre.x, period_x), point.y - centre.y, wrap(point.z - centre.z, period_z)};
  };
  for (std::size_t k = 0; k < m; ++k) {
    const std::int64_t i = c.i[k], j = c.j[k];
    if (i < 0 || i >= n || j >= n) throw std::invalid_argument("stress_moments: contact index out of range");
    const auto ui = static_cast<std::size_t>(i);
    out[ui] += minus_sym_outer(c.force[k], lever(c.point[k], positions[ui]));
    if (j >= 0) {
      const auto uj = static_cast<std::size_t>(j);
      out[uj] += minus_sym_outer(-c.force[k], lever(c.point[k], positions[uj]));
    }
  }
  return out;
}

BranchMoments branch_moments(std::span<const Vec3> positions, const ContactArrays& c,
                             double period_x, double period_z) {
  const std::size_t m = c.i.size();
  if (c.j.size() != m || c.force.size() != m || c.point.size() != m)
    throw std::invalid_argument("branch_moments: contact arrays differ in size");
  const auto n = static_cast<std::int64_t>(positions.size());
  BranchMoments out;
  out.point.reserve(2 * m);
  out.moment.reserve(2 * m);
  auto add = [&](std::size_t i, const Vec3& force, const Vec3& point) {
    const Vec3& x = positions[i];
    const Vec3 l{wrap(point.x - x.x, period_x), point.y - x.y, wrap(point.z - x.z, period_z)};
    out.point.push_back(x + 0.5 * l);
    out.moment.push_back(minus_sym_outer(force, l));
  };
  for (std::size_t k = 0; k < m; ++k) {
    const std::int64_t i = c.i[k], j = c.j[k];
    if (i < 0 || i >= n || j >= n) throw std::invalid_argument("branch_moments: contact index out of range");
    add(static_cast<std::size_t>(i), c.force[k], c.point[k]);
    if (j >= 0) add(static_cast<std::size_t>(j), -c.force[k], c.point[k]);
  }
  return out;
}

ParticleFields particle_fields(std::span<const Vec3> positions, std::span<const double> radii,
                               const ContactArrays& contacts, double period_x, double period_z,
                               double top, double ghost_band, bool periodic_x, bool periodic_z) {
  ParticleFields f;
  const auto t0 = Clock::now();
  pfv::PowerCells pc = pfv::power_cells(positions, radii, pfv::FlowBox{period_x, period_z, top, periodic_x, periodic_z}, ghost_band);
  f.cells_s = seconds_since(t0);
  f.top = pc.top;
  f.hidden = pc.hidden;
  f.cell_volume = std::move(pc.volume);
  f.cell_centroid = std::move(pc.centroid);
  const std::size_t n = positions.size();
  f.porosity.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = radii[i];
    if (f.cell_volume[i] > 0.0) f.porosity[i] = 1.0 - 4.0 / 3.0 * kPi * r * r * r / f.cell_volume[i];
  }
  const auto t1 = Clock::now();
  f.moment = stress_moments(positions, contacts, periodic_x ? period_x : 0.0, periodic_z ? period_z : 0.0);
  f.stress.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    f.stress[i] = f.cell_volume[i] > 0.0 ? f.moment[i].scaled(1.0 / f.cell_volume[i]) : Sym3{};
  f.stress_s = seconds_since(t1);
  return f;
}

double cell_porosity_in_band(std::span<const Vec3> positions, std::span<const double> radii,
                             std::span<const double> cell_volume, double period_x, double x0,
                             double width, double y_lo, double y_hi) {
  double vs = 0.0, vc = 0.0;
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const Vec3& p = positions[i];
    if (p.y < y_lo || p.y > y_hi) continue;
    if (std::abs(wrap(p.x - x0, period_x)) > 0.5 * width) continue;
    const double r = radii[i];
    vs += 4.0 / 3.0 * kPi * r * r * r;
    vc += cell_volume[i];
  }
  return vc > 0.0 ? 1.0 - vs / vc : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace fluidize::measure
