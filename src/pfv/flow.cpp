// PFV geometry, conductances, injection, linear solve and fluid forces over the plain mesh
// produced by triangulation.cpp. No CGAL here; CHOLMOD is wrapped in solver.cpp.
#include "pfv/flow.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <ctime>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/constants.hpp"
#include "analytic/regime.hpp"
#include "core/error.hpp"
#include "pfv/geometry.hpp"
#include "pfv/mesh.hpp"
#include "pfv/solver.hpp"
#include "core/team.hpp"
#include "pfv/two_way.hpp"

namespace fluidize::pfv {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
double cpu_now() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }


}  // namespace

// Everything a remesh derives from the positions: built by FlowSolver::build, moved into the
// solver (its base) by commit.
struct FlowMesh::State {
  detail::Triangulator tri;
  detail::Geometry geo;       // per pore / per throat arrays of the mesh
  detail::PressureSolver solver;
  std::size_t nspheres = 0;
  double lx = 0, lz = 0, top = 0;
  bool periodic_x = true, periodic_z = true;
  // Fluid force and torque as one sparse operator, sphere by sphere (built at remesh from the
  // per-throat coefficients): sphere s gets sum over its pores c of (p_c - p_ref) * coef, with
  // coef = {force per Pa, torque per Pa} summed over the throats of s that bound c (+ on the
  // throat's first pore, - on its second) and p_ref the pressure of the first pore of s. Each
  // pore appears once per sphere, so the operator is smaller than the throat list (about 24
  // entries per sphere against 36 throat slots) and the pass only gathers. An entry is 40 bytes:
  // the force coefficients in double, the torque ones (the viscous share's moment, summed in
  // double at the build) rounded to float, and the pore (52 bytes with the torque in double: the
  // pass is bound by the bytes it reads).
  struct ForceEntry {
    std::array<double, 3> force;
    std::array<float, 3> torque;
    int pore;
  };
  static_assert(sizeof(ForceEntry) == 40);
  std::vector<int> fop_ptr;
  std::vector<ForceEntry> fop;
  void build_force_operator(int threads);
  std::vector<std::size_t> wall_throats;  // throats with a viscous share on a wall
  std::vector<std::size_t> top_throats;   // throats between a free pore and a p = 0 pore
  FlowTimings built;        // the remesh fields of FlowTimings for this mesh
  double band_used = 0.0;   // ghost band of this mesh [max diameters]
  int widened = 0;          // widenings it took from the band the build started with
};

FlowMesh::FlowMesh() = default;
FlowMesh::~FlowMesh() = default;
FlowMesh::FlowMesh(FlowMesh&&) noexcept = default;
FlowMesh& FlowMesh::operator=(FlowMesh&&) noexcept = default;
const FlowTimings& FlowMesh::timings() const {
  if (!state_) throw std::logic_error("pfv::FlowMesh::timings: empty mesh");
  return state_->built;
}

struct FlowSolver::Impl : FlowMesh::State {
  FlowParams params;
  Injection injection;
  bool meshed = false;
  int ghost_widenings = 0;
  // restore_ordering() not yet used by a build (cleared by commit)
  bool has_restored = false;
  OrderingState restored;

  std::vector<double> rate;      // dV/dt per pore
  std::vector<double> source;    // Q_i per pore
  std::vector<double> pressure;  // per pore
  std::vector<Vec3> force, torque;
  [[nodiscard]] int threads() const { return params.threads > 0 ? params.threads : omp_get_max_threads(); }
  // the team of the solve path (share_team, or made here at the first use when threads() > 1)
  std::shared_ptr<ThreadTeam> team;
  ThreadTeam* solve_team() {
    if (threads() < 2) return nullptr;
    if (!team) team = std::make_shared<ThreadTeam>(2);
    return team.get();
  }
  std::array<Vec3, detail::kPlanes> wall_force{};  // per plane index (-id - 1)
  FlowTimings timings;

  // aperture share of every pore, recomputed only when the mesh or the aperture changes (a flux
  // schedule only rescales it)
  std::vector<double> share;
  Injection share_of;
  bool share_valid = false;
  std::vector<std::size_t> inlet_pores;   // pores with a share of the injection, ascending
  double free_source_sum = 0.0;           // sum of Q_i over the free pores (distribute_injection)
  double free_rate_sum = 0.0;             // sum of dV_i/dt over the free pores (set_velocities)
  // what the next solve may take as unchanged since the last one (detail::SolveHints): the
  // sources (false after distribute_injection) and the pressures (false after a commit or a
  // restore_solution)
  bool source_unchanged = false, pressure_unchanged = false;
  // the carried product given by restore_solution, until the next solve (solution() returns it
  // meanwhile: a checkpoint taken before that solve holds it again)
  detail::PressureSolver::Product restored_product;

  void distribute_injection() {
    source_unchanged = false;
    source.assign(geo.pores(), 0.0);
    inlet_pores.clear();
    free_source_sum = 0.0;
    if (!meshed || injection.shape == Aperture::none) return;
    const bool same = share_valid && share_of.shape == injection.shape &&
                      share_of.x0 == injection.x0 && share_of.z0 == injection.z0 &&
                      share_of.width == injection.width;
    if (!same) {
      share.assign(geo.pores(), 0.0);
      double total = 0.0;
      for (const detail::WallFace& f : geo.wall_face) {
        if (f.wall != detail::kBottom) continue;
        const double a = detail::aperture_area(
            std::span<const Vec3>(f.poly.data(), static_cast<std::size_t>(f.corners)), injection,
            lx, lz, periodic_x, periodic_z);
        share[static_cast<std::size_t>(f.pore)] += a;
        total += a;
      }
      if (!(total > 0))
        throw std::runtime_error("pfv: the injection aperture covers no bottom pore");
      for (auto& x : share) x /= total;
      share_of = injection;
      share_valid = true;
    }
    for (std::size_t c = 0; c < source.size(); ++c) {
      source[c] = share[c] * injection.flux;
      if (share[c] > 0.0) inlet_pores.push_back(c);
    }
    free_source_sum = 0.0;
    for (std::size_t c = 0; c < source.size(); ++c)
      if (geo.kind[c] != detail::PoreKind::top) free_source_sum += source[c];
  }
};

FlowSolver::FlowSolver(const FlowParams& params) : impl_(std::make_unique<Impl>()) {
  if (const auto bad = check_params(params)) throw bad_input("pfv", bad->key, bad->value, bad->rule);
  impl_->params = params;
}
FlowSolver::~FlowSolver() = default;
void FlowSolver::share_team(std::shared_ptr<ThreadTeam> team) { impl_->team = std::move(team); }
FlowSolver::FlowSolver(FlowSolver&&) noexcept = default;
FlowSolver& FlowSolver::operator=(FlowSolver&&) noexcept = default;

void FlowMesh::State::build_force_operator(int threads) {
  const auto& g = geo;
  const std::size_t nt = g.throats();
  // throat slots of every sphere (CSR, throat order): 3 t + k
  std::vector<int> sptr(nspheres + 1, 0);
  for (std::size_t t = 0; t < nt; ++t)
    for (std::size_t k = 0; k < 3; ++k)
      if (g.throat_sphere[t][k] >= 0) ++sptr[static_cast<std::size_t>(g.throat_sphere[t][k]) + 1];
  for (std::size_t s = 0; s < nspheres; ++s) sptr[s + 1] += sptr[s];
  std::vector<int> slot(static_cast<std::size_t>(sptr[nspheres]));
  {
    std::vector<int> fill(sptr.begin(), sptr.end() - 1);
    for (std::size_t t = 0; t < nt; ++t)
      for (std::size_t k = 0; k < 3; ++k)
        if (const int id = g.throat_sphere[t][k]; id >= 0)
          slot[static_cast<std::size_t>(fill[static_cast<std::size_t>(id)]++)] = static_cast<int>(3 * t + k);
  }
  // per sphere: the pores of its slots, each once (in the order they first appear), with the
  // coefficients summed in throat order. Two passes on the OpenMP threads, each thread marking
  // the pores it has seen for the current sphere: count each sphere's pores, then fill the
  // operator in place. No sort and no staging: a few ms per remesh on one thread.
  const std::size_t np = g.pores();
  const auto nsph = static_cast<std::ptrdiff_t>(nspheres);
  // body(s, pore, q, side) for every slot q of sphere s and both pores of its throat, in order
  auto each_sphere = [&](auto&& body) {
#pragma omp parallel num_threads(threads)
    {
      std::vector<int> seen(np, -1), where(np, 0);
#pragma omp for schedule(static)
      for (std::ptrdiff_t si = 0; si < nsph; ++si) {
        const auto s = static_cast<std::size_t>(si);
        for (auto q = static_cast<std::size_t>(sptr[s]); q < static_cast<std::size_t>(sptr[s + 1]); ++q)
          for (std::size_t side = 0; side < 2; ++side)
            body(s, static_cast<std::size_t>(g.throat_pore[static_cast<std::size_t>(slot[q] / 3)][side]), q, side,
                 seen, where);
      }
    }
  };
  fop_ptr.assign(nspheres + 1, 0);
  each_sphere([&](std::size_t s, std::size_t pore, std::size_t, std::size_t, std::vector<int>& seen,
                  std::vector<int>&) {
    if (seen[pore] == static_cast<int>(s)) return;
    seen[pore] = static_cast<int>(s);
    ++fop_ptr[s + 1];
  });
  for (std::size_t s = 0; s < nspheres; ++s) fop_ptr[s + 1] += fop_ptr[s];
  std::vector<int> fop_pore(static_cast<std::size_t>(fop_ptr[nspheres]), 0);
  std::vector<std::array<double, 6>> fop_coef(fop_pore.size(), std::array<double, 6>{});
  std::vector<int> next(fop_ptr.begin(), fop_ptr.end() - 1);  // next free entry of each sphere
  each_sphere([&](std::size_t s, std::size_t pore, std::size_t q, std::size_t side, std::vector<int>& seen,
                  std::vector<int>& where) {
    if (seen[pore] != static_cast<int>(s)) {
      seen[pore] = static_cast<int>(s);
      where[pore] = next[s]++;
      fop_pore[static_cast<std::size_t>(where[pore])] = static_cast<int>(pore);
    }
    const auto t = static_cast<std::size_t>(slot[q] / 3), k = static_cast<std::size_t>(slot[q] % 3);
    const double sg = side == 0 ? 1.0 : -1.0;
    const Vec3& f = g.throat_force[t][k];
    const Vec3& tq = g.throat_torque[t][k];
    auto& c = fop_coef[static_cast<std::size_t>(where[pore])];
    c[0] += sg * f.x;
    c[1] += sg * f.y;
    c[2] += sg * f.z;
    c[3] += sg * tq.x;
    c[4] += sg * tq.y;
    c[5] += sg * tq.z;
  });
  fop.resize(fop_pore.size());
  for (std::size_t q = 0; q < fop.size(); ++q) {
    const auto& c = fop_coef[q];
    fop[q].force = {c[0], c[1], c[2]};
    fop[q].torque = {static_cast<float>(c[3]), static_cast<float>(c[4]), static_cast<float>(c[5])};
    fop[q].pore = fop_pore[q];
  }
}

void FlowSolver::remesh(std::span<const Vec3> centers, std::span<const double> radii,
                        const FlowBox& box) {
  // The mesh in use is replaced, so its factor goes before the next one is made (two would be
  // alive at the peak otherwise: +1.7 GB at 100k spheres); the build maps the ordering from
  // what the solver keeps. A background build (build() beside the solves) keeps it, of course.
  impl_->solver.release_factor();
  try {
    commit(build(centers, radii, box));
  } catch (const GhostBandTooNarrow&) {
    // build widened the band up to the widest before it gave up: keep that band, as the
    // later remeshes would start from it
    Impl& m = *impl_;
    for (double w = wider_ghost_band(m.params.ghost_band); w != 0.0; w = wider_ghost_band(m.params.ghost_band)) {
      m.params.ghost_band = w;
      ++m.ghost_widenings;
    }
    throw;
  }
}

FlowMesh FlowSolver::build(std::span<const Vec3> centers, std::span<const double> radii, const FlowBox& box,
                           int geometry_threads) const {
  const Impl& m = *impl_;
  if (centers.size() != radii.size())
    throw std::invalid_argument("pfv::remesh: centers and radii differ in size");
  if (centers.size() < 4) throw std::invalid_argument("pfv::remesh: fewer than 4 spheres");
  if (!(box.period_x > 0) || !(box.period_z > 0))
    throw std::invalid_argument("pfv::remesh: periods must be > 0");
  FlowMesh out;
  out.state_ = std::make_unique<FlowMesh::State>();
  FlowMesh::State& st = *out.state_;
  FlowParams params = m.params;  // the band may widen below
  if (geometry_threads > 0) params.threads = geometry_threads;
  const int threads = params.threads > 0 ? params.threads : omp_get_max_threads();
  const auto t0 = Clock::now();
  const double c0 = cpu_now();
  st.lx = box.period_x;
  st.lz = box.period_z;
  st.periodic_x = box.periodic_x;
  st.periodic_z = box.periodic_z;
  std::vector<Vec3> wrapped(centers.begin(), centers.end());
  double top = 0.0, dmax = 0.0;
  for (std::size_t i = 0; i < wrapped.size(); ++i) {
    Vec3& c = wrapped[i];
    if (st.periodic_x) {
      c.x -= st.lx * std::floor(c.x / st.lx);
      if (c.x >= st.lx) c.x -= st.lx;
    } else if (!(c.x > 0.0 && c.x < st.lx)) {
      throw std::invalid_argument("pfv::remesh: a sphere centre lies outside the walls x = 0, l");
    }
    if (st.periodic_z) {
      c.z -= st.lz * std::floor(c.z / st.lz);
      if (c.z >= st.lz) c.z -= st.lz;
    } else if (!(c.z > 0.0 && c.z < st.lz)) {
      throw std::invalid_argument("pfv::remesh: a sphere centre lies outside the walls z = 0, s");
    }
    if (!(radii[i] > 0)) throw std::invalid_argument("pfv::remesh: radius <= 0");
    top = std::max(top, c.y + radii[i]);
    dmax = std::max(dmax, 2 * radii[i]);
  }
  st.top = box.top > 0 ? box.top : top + params.top_gap;
  detail::Mesh mesh;
  for (;;) {  // the one ghost-band policy (types.hpp, wider_ghost_band)
    try {
      mesh = st.tri.build(wrapped, radii, st.lx, st.lz, st.periodic_x, st.periodic_z, st.top,
                          params.ghost_band * dmax);
      break;
    } catch (const GhostBandTooNarrow&) {
      const double wider = wider_ghost_band(params.ghost_band);
      if (wider == 0.0) throw;
      params.ghost_band = wider;
      ++st.widened;
    }
  }
  st.band_used = params.ghost_band;
  FlowTimings& tm = st.built;
  tm.triangulate_s = seconds_since(t0);
  tm.triangulate_cpu_s = cpu_now() - c0;

  const auto t1 = Clock::now();
  const double c1 = cpu_now();
  st.geo = detail::build_geometry(mesh, wrapped, radii, st.lx, st.lz, st.top, params);
  st.nspheres = centers.size();
  st.build_force_operator(threads);
  tm.geometry_s = seconds_since(t1);
  tm.geometry_cpu_s = cpu_now() - c1;

  const auto t2 = Clock::now();
  const double c2 = cpu_now();
  if (m.has_restored) st.solver.restore_ordering(m.restored.permutation, m.restored.fresh_fill);
  params.threads = m.params.threads;  // the factor's solves run on the solver's threads
  // the numeric factorization on the build's threads (a background build: one; the factor is the
  // same for any count)
  st.solver.setup(st.geo, params, m.meshed && !m.has_restored ? &m.solver : nullptr, geometry_threads);
  tm.factorize_s = seconds_since(t2);
  tm.factorize_cpu_s = cpu_now() - c2;
  tm.analyse_cpu_s = st.solver.analyse_cpu_s();
  tm.factor_nnz = st.solver.factor_nnz();
  {
    const auto& os = st.solver.ordering_stats();
    tm.ordering_reused = os.reused;
    tm.pores_kept = os.unknowns ? static_cast<double>(os.kept) / static_cast<double>(os.unknowns) : 0.0;
  }
  tm.factor_flops = st.solver.factor_flops();

  for (std::size_t t = 0; t < st.geo.throats(); ++t) {
    if (st.geo.throat_wall[t][0] != 0) st.wall_throats.push_back(t);
    const bool ti = st.geo.kind[static_cast<std::size_t>(st.geo.throat_pore[t][0])] == detail::PoreKind::top;
    const bool tj = st.geo.kind[static_cast<std::size_t>(st.geo.throat_pore[t][1])] == detail::PoreKind::top;
    if (ti != tj) st.top_throats.push_back(t);
  }
  return out;
}

void FlowSolver::commit(FlowMesh mesh) {
  Impl& m = *impl_;
  if (mesh.empty()) throw std::logic_error("pfv::FlowSolver::commit: empty mesh");
  FlowMesh::State& st = *mesh.state_;
  m.params.ghost_band = st.band_used;
  m.ghost_widenings += st.widened;
  const FlowTimings& b = st.built;
  m.timings.triangulate_s = b.triangulate_s;
  m.timings.triangulate_cpu_s = b.triangulate_cpu_s;
  m.timings.geometry_s = b.geometry_s;
  m.timings.geometry_cpu_s = b.geometry_cpu_s;
  m.timings.factorize_s = b.factorize_s;
  m.timings.factorize_cpu_s = b.factorize_cpu_s;
  m.timings.analyse_cpu_s = b.analyse_cpu_s;
  m.timings.factor_nnz = b.factor_nnz;
  m.timings.ordering_reused = b.ordering_reused;
  m.timings.pores_kept = b.pores_kept;
  m.timings.factor_flops = b.factor_flops;
  // the old mesh goes to `mesh` and is freed with it
  std::swap(static_cast<FlowMesh::State&>(m), st);
  m.has_restored = false;
  m.restored = {};
  m.meshed = true;
  m.share_valid = false;
  m.rate.assign(m.geo.pores(), 0.0);
  m.free_rate_sum = 0.0;
  m.pressure.assign(m.geo.pores(), 0.0);
  m.pressure_unchanged = false;
  m.restored_product = {};
  m.force.assign(m.nspheres, Vec3{});
  m.torque.assign(m.nspheres, Vec3{});
  m.wall_force.fill(Vec3{});
  m.distribute_injection();
}

void FlowSolver::set_injection(const Injection& injection) {
  if (!(injection.flux >= 0) || !std::isfinite(injection.flux))
    throw bad_input("pfv", "injection.flux", format_number(injection.flux), "must be >= 0 [m^3/s]");
  if (injection.shape == Aperture::band || injection.shape == Aperture::disc) {
    if (!(injection.width > 0) || !std::isfinite(injection.width))
      throw bad_input("pfv", "injection.width", format_number(injection.width), "must be > 0 [m]");
  }
  impl_->injection = injection;
  impl_->distribute_injection();
}

void FlowSolver::set_velocities(std::span<const Vec3> velocities) {
  Impl& m = *impl_;
  if (velocities.size() != m.nspheres)
    throw std::invalid_argument("pfv::set_velocities: size differs from the meshed spheres");
  const auto t0 = Clock::now();
  const double c0 = cpu_now();
  const auto& g = m.geo;
  const std::size_t n = g.pores();
  // two fixed halves of the pores (on two threads when allowed); each half also sums its free
  // pores' rates for global_balance(), the halves added in a fixed order
  double half_sum[2] = {0.0, 0.0};
  detail::two_way(m.solve_team(), [&](int h) {
    const std::size_t lo = h == 0 ? 0 : n / 2, hi = h == 0 ? n / 2 : n;
    double sum = 0.0;
    for (std::size_t c = lo; c < hi; ++c) {
      double r = 0.0;
      for (std::size_t k = 0; k < 4; ++k) {
        const int id = g.vertex[c][k];
        if (id >= 0) r += dot(velocities[static_cast<std::size_t>(id)], g.volume_gradient[c][k]);
      }
      m.rate[c] = r;
      if (g.kind[c] != detail::PoreKind::top) sum += r;
    }
    half_sum[h] = sum;
  });
  m.free_rate_sum = half_sum[0] + half_sum[1];
  m.timings.rates_s = seconds_since(t0);
  m.timings.rates_cpu_s = cpu_now() - c0;
}

void FlowSolver::clear_volume_rates() {
  std::fill(impl_->rate.begin(), impl_->rate.end(), 0.0);
  impl_->free_rate_sum = 0.0;
}

const std::vector<double>& FlowSolver::solve() {
  Impl& m = *impl_;
  if (!m.meshed) throw std::logic_error("pfv::solve before remesh");
  const auto t0 = Clock::now();
  const double c0 = cpu_now();
  m.solver.solve(m.source, m.rate, m.pressure, {m.source_unchanged, m.pressure_unchanged}, m.solve_team());
  m.source_unchanged = m.pressure_unchanged = true;
  m.restored_product = {};
  m.timings.solve_s = seconds_since(t0);
  m.timings.solve_cpu_s = cpu_now() - c0;
  m.timings.solve_iterations = m.solver.last_iterations();
  return m.pressure;
}

const std::vector<double>& FlowSolver::pressures() const { return impl_->pressure; }

FlowSolver::Solution FlowSolver::solution() const {
  const Impl& m = *impl_;
  Solution s{m.rate, m.pressure, m.force, m.torque, {}, 0.0};
  detail::PressureSolver::Product prod = m.pressure_unchanged ? m.solver.product() : m.restored_product;
  s.product = std::move(prod.ax);
  s.product_drift = prod.drift;
  return s;
}

void FlowSolver::restore_solution(Solution s) {
  Impl& m = *impl_;
  if (s.rate.size() != m.rate.size() || s.pressure.size() != m.pressure.size() || s.force.size() != m.force.size() ||
      s.torque.size() != m.torque.size() || (!s.product.empty() && s.product.size() != m.pressure.size()))
    throw std::runtime_error("checkpoint: the pore model's solution does not fit the rebuilt mesh");
  m.rate = std::move(s.rate);
  m.pressure = std::move(s.pressure);
  m.pressure_unchanged = false;
  m.restored_product = {std::move(s.product), s.product_drift};
  m.solver.restore_product(m.restored_product);
  m.force = std::move(s.force);
  m.torque = std::move(s.torque);
}

FlowSolver::OrderingState FlowSolver::ordering_state() const {
  auto [perm, fill] = impl_->solver.ordering_memory();
  return {std::move(perm), fill};
}

void FlowSolver::restore_ordering(OrderingState s) {
  impl_->restored = std::move(s);
  impl_->has_restored = true;
}

void FlowSolver::restore_ghost_band(double band, int widenings) {
  if (!(band > 0.0) || !std::isfinite(band) || widenings < 0)
    throw std::runtime_error("checkpoint: ghost band out of range");
  impl_->params.ghost_band = band;
  impl_->ghost_widenings = widenings;
}

double FlowSolver::inlet_pressure() const {
  const Impl& m = *impl_;
  double qp = 0.0, q = 0.0;
  for (const std::size_t c : m.inlet_pores) {  // the other pores have no source
    qp += m.source[c] * m.pressure[c];
    q += m.source[c];
  }
  return q > 0 ? qp / q : 0.0;
}

void FlowSolver::compute_forces() {
  Impl& m = *impl_;
  const auto t0 = Clock::now();
  const double c0 = cpu_now();
  const auto& g = m.geo;
  // Spheres in chunks claimed by the threads as they come (on two threads of the team when
  // allowed): the calling thread starts at once, a helper that slept joins when it wakes, and
  // neither waits for a fixed half of the other. Each sphere's sum runs in the same
  // order whoever computes it, so the forces do not depend on the thread count.
  const std::size_t ns = m.nspheres;
  constexpr std::size_t kChunk = 128;
  const std::size_t chunks = (ns + kChunk - 1) / kChunk;
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    const double* p = m.pressure.data();
    for (;;) {
      const std::size_t c = next.fetch_add(1, std::memory_order_relaxed);
      if (c >= chunks) return;
      const std::size_t lo = c * kChunk, hi = std::min(ns, lo + kChunk);
      for (std::size_t s = lo; s < hi; ++s) {
        const auto b = static_cast<std::size_t>(m.fop_ptr[s]), e = static_cast<std::size_t>(m.fop_ptr[s + 1]);
        double a[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
        if (b < e) {
          const double ref = p[m.fop[b].pore];
          for (std::size_t q = b; q < e; ++q) {
            const auto& en = m.fop[q];
            const double d = p[en.pore] - ref;
            for (std::size_t k = 0; k < 3; ++k) a[k] += d * en.force[k];
            for (std::size_t k = 0; k < 3; ++k) a[k + 3] += d * static_cast<double>(en.torque[k]);
          }
        }
        m.force[s] = Vec3{a[0], a[1], a[2]};
        m.torque[s] = Vec3{a[3], a[4], a[5]};
      }
    }
  };
  if (ThreadTeam* team = m.solve_team(); team != nullptr && chunks > 1) {
    team->run([&](int t) {
      if (t < 2) work();  // t = kAlone (a busy machine): this thread claims every chunk
    });
  } else {
    work();
  }
  // walls: the pressure on the faces of their pores (pushing each wall outwards), plus the
  // viscous share of the throats along them
  std::array<double, detail::kPlanes> push{};
  for (const detail::WallFace& f : g.wall_face)
    push[static_cast<std::size_t>(detail::plane_index(f.wall))] += m.pressure[static_cast<std::size_t>(f.pore)] * f.area;
  const auto planes = detail::box_planes(m.lx, m.lz, m.top);
  for (std::size_t w = 0; w < planes.size(); ++w) {
    m.wall_force[w] = Vec3{};
    m.wall_force[w][planes[w].axis] = -planes[w].sigma * push[w];
  }
  for (const std::size_t t : m.wall_throats) {
    const double dp = m.pressure[static_cast<std::size_t>(g.throat_pore[t][0])] -
                      m.pressure[static_cast<std::size_t>(g.throat_pore[t][1])];
    for (std::size_t k = 0; k < 2; ++k)
      if (const int id = g.throat_wall[t][k]; id != 0)
        m.wall_force[static_cast<std::size_t>(detail::plane_index(id))] += dp * g.throat_wall_force[t][k];
  }
  m.timings.forces_s = seconds_since(t0);
  m.timings.forces_cpu_s = cpu_now() - c0;
}

const std::vector<Vec3>& FlowSolver::forces() const { return impl_->force; }
const std::vector<Vec3>& FlowSolver::torques() const { return impl_->torque; }
Vec3 FlowSolver::bottom_wall_force() const { return wall_force(Wall::bottom); }
Vec3 FlowSolver::wall_force(Wall w) const {
  int id = detail::kBottom;
  switch (w) {
    case Wall::bottom: id = detail::kBottom; break;
    case Wall::x0: id = detail::kWallX0; break;
    case Wall::x1: id = detail::kWallX1; break;
    case Wall::z0: id = detail::kWallZ0; break;
    case Wall::z1: id = detail::kWallZ1; break;
  }
  return impl_->wall_force[static_cast<std::size_t>(detail::plane_index(id))];
}

MassBalance FlowSolver::mass_balance() const {
  const Impl& m = *impl_;
  const auto& g = m.geo;
  MassBalance b;
  std::vector<double> out(g.pores(), 0.0);
  for (std::size_t t = 0; t < g.throats(); ++t) {
    const auto i = static_cast<std::size_t>(g.throat_pore[t][0]);
    const auto j = static_cast<std::size_t>(g.throat_pore[t][1]);
    const double q = g.conductance[t] * (m.pressure[i] - m.pressure[j]);
    out[i] += q;
    out[j] -= q;
    const bool fi = g.kind[i] != detail::PoreKind::top, fj = g.kind[j] != detail::PoreKind::top;
    if (fi && !fj) b.outflow_top += q;
    if (fj && !fi) b.outflow_top -= q;
  }
  for (std::size_t c = 0; c < g.pores(); ++c) {
    if (g.kind[c] == detail::PoreKind::top) continue;
    b.injected += m.source[c];
    b.volume_rate += m.rate[c];
    b.max_residual = std::max(b.max_residual, std::abs(out[c] + m.rate[c] - m.source[c]));
  }
  return b;
}

MassBalance FlowSolver::global_balance() const {
  const Impl& m = *impl_;
  const auto& g = m.geo;
  MassBalance b;
  for (const std::size_t t : m.top_throats) {
    const auto i = static_cast<std::size_t>(g.throat_pore[t][0]);
    const auto j = static_cast<std::size_t>(g.throat_pore[t][1]);
    const double q = g.conductance[t] * (m.pressure[i] - m.pressure[j]);
    b.outflow_top += g.kind[j] == detail::PoreKind::top ? q : -q;
  }
  b.injected = m.free_source_sum;
  b.volume_rate = m.free_rate_sum;
  return b;
}

PoreNetwork FlowSolver::network() const {
  const Impl& m = *impl_;
  const auto& g = m.geo;
  PoreNetwork net;
  net.pore_center = g.center;
  net.pore_corner = g.corner;
  net.pore_volume = g.volume;
  net.pore_fluid_volume = g.fluid_volume;
  net.pore_pressure = m.pressure;
  net.pore_kind.resize(g.pores());
  for (std::size_t c = 0; c < g.pores(); ++c) net.pore_kind[c] = static_cast<int>(g.kind[c]);
  net.throat_pores = g.throat_pore;
  net.throat_conductance = g.conductance;
  net.throat_flux.resize(g.throats());
  net.throat_periodic.resize(g.throats());
  for (std::size_t t = 0; t < g.throats(); ++t) {
    const auto i = static_cast<std::size_t>(g.throat_pore[t][0]);
    const auto j = static_cast<std::size_t>(g.throat_pore[t][1]);
    net.throat_flux[t] = g.conductance[t] * (m.pressure[i] - m.pressure[j]);
    net.throat_periodic[t] = g.throat_periodic[t] != 0;
  }
  net.top = m.top;
  return net;
}

const FlowTimings& FlowSolver::timings() const { return impl_->timings; }
const FlowParams& FlowSolver::params() const { return impl_->params; }
double FlowSolver::ghost_band() const { return impl_->params.ghost_band; }
int FlowSolver::ghost_widenings() const { return impl_->ghost_widenings; }
std::size_t FlowSolver::pores() const { return impl_->geo.pores(); }
std::size_t FlowSolver::free_pores() const { return impl_->solver.unknowns(); }
std::size_t FlowSolver::throats() const { return impl_->geo.throats(); }
double FlowSolver::top() const { return impl_->top; }
double FlowSolver::porosity() const {
  double v = 0, vf = 0;
  for (std::size_t c = 0; c < impl_->geo.pores(); ++c) {
    v += impl_->geo.volume[c];
    vf += impl_->geo.fluid_volume[c];
  }
  return v > 0 ? vf / v : 0.0;
}
double FlowSolver::total_volume() const {
  double v = 0;
  for (double x : impl_->geo.volume) v += x;
  return v;
}
bool FlowSolver::triangulation_valid() const { return impl_->tri.is_valid(); }

PermeabilityResult measure_permeability(FlowSolver& flow, std::span<const double> radii,
                                        double period_x, double period_z) {
  if (radii.empty()) throw std::invalid_argument("pfv::measure_permeability: no sphere");
  const double area = period_x * period_z;
  const double q = 1e-3;  // superficial velocity [m/s]; the problem is linear
  PermeabilityResult r;
  r.flux = q * area;
  flow.clear_volume_rates();
  flow.set_injection({Aperture::uniform, 0.0, 0.0, 0.0, r.flux});
  flow.solve();
  r.inlet_pressure = flow.inlet_pressure();
  r.height = flow.top();
  r.K = q * r.height / r.inlet_pressure;
  double rsum = 0;
  for (double x : radii) rsum += x;
  r.diameter = 2 * rsum / static_cast<double>(radii.size());
  const double mu = flow.params().viscosity;
  r.kappa0 = r.K * mu / (r.diameter * r.diameter);
  r.porosity = flow.porosity();
  r.K_kozeny_carman = analytic::kozeny_carman_kappa0(r.porosity) * r.diameter * r.diameter / mu;
  r.mass_residual = flow.mass_balance().max_residual / r.flux;
  {
    // least-squares line through the pore pressures of 0.2 H < y < 0.7 H, weighted by volume
    const PoreNetwork net = flow.network();
    double sw = 0, sy = 0, sp = 0, syy = 0, syp = 0;
    for (std::size_t c = 0; c < net.pore_center.size(); ++c) {
      const double y = net.pore_center[c].y;
      if (net.pore_kind[c] != 0 || y < 0.2 * r.height || y > 0.7 * r.height) continue;
      const double w = net.pore_volume[c], pc = net.pore_pressure[c];
      sw += w; sy += w * y; sp += w * pc; syy += w * y * y; syp += w * y * pc;
    }
    // the pore heights must spread (relative variance above round-off): coplanar spheres give
    // pores at one height, whose "slope" would be noise
    const double var = syy * sw - sy * sy;
    if (sw > 0 && var > 1e-9 * syy * sw) {
      const double slope = (syp * sw - sy * sp) / var;
      const double icpt = (sp - slope * sy) / sw;
      if (slope < 0) {
        r.bulk_fit = true;
        r.K_bulk = q / -slope;
        r.height_equivalent = -icpt / slope;
      }
    }
  }
  r.cells = flow.pores();
  r.free_cells = flow.free_pores();
  r.throats = flow.throats();
  r.timings = flow.timings();
  return r;
}

PermeabilityResult measure_permeability(std::span<const Vec3> centers,
                                        std::span<const double> radii, const FlowBox& box,
                                        const FlowParams& params) {
  FlowSolver flow(params);
  FlowBox b = box;
  b.top = 0.0;  // the top of the packing
  flow.remesh(centers, radii, b);
  return measure_permeability(flow, radii, box.period_x, box.period_z);
}

PermeabilityResult measure_permeability(std::span<const Vec3> centers,
                                        std::span<const double> radii, double period_x,
                                        double period_z, const FlowParams& params) {
  return measure_permeability(centers, radii, FlowBox{period_x, period_z, 0.0}, params);
}

}  // namespace fluidize::pfv
