// Power cells from the regular triangulation (tessellation.hpp): one pass over the base cells of
// the periodic mesh, six signed flags per (sphere vertex, cell). No CGAL here: the mesh comes from
// detail::Triangulator (triangulation.cpp) as plain arrays.
#include "pfv/tessellation.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "pfv/mesh.hpp"

namespace fluidize::pfv {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// A wall of the box: the plane n . x = offset, n the unit normal pointing into the domain.
/// Every wall vertex id of the mesh maps to one of these (wall_plane below); a new wall kind
/// (lateral walls) only needs its entry there.
struct Plane {
  Vec3 n;
  double offset = 0.0;
};

Plane wall_plane(int id, double lx, double lz, double top) {
  switch (id) {
    case detail::kBottom: return {Vec3{0.0, 1.0, 0.0}, 0.0};
    case detail::kTop: return {Vec3{0.0, -1.0, 0.0}, -top};
    case detail::kWallX0: return {Vec3{1.0, 0.0, 0.0}, 0.0};
    case detail::kWallX1: return {Vec3{-1.0, 0.0, 0.0}, -lx};
    case detail::kWallZ0: return {Vec3{0.0, 0.0, 1.0}, 0.0};
    case detail::kWallZ1: return {Vec3{0.0, 0.0, -1.0}, -lz};
    default: throw std::logic_error("power_cells: unknown wall vertex id");
  }
}

/// Two planes facing each other (bottom and top, the two x walls, the two z walls) have no common
/// point: a tetrahedron with both has no bounded dual.
bool opposite(int a, int b) {
  const int lo = std::min(a, b), hi = std::max(a, b);  // ids are negative: pairs (-2,-1) (-4,-3) (-6,-5)
  return hi - lo == 1 && (-hi) % 2 == 1;
}

/// One vertex of a tetrahedron seen from the apex sphere a (positions relative to a): the linear
/// constraint row . u = rhs of its dual set (equal power with a for a sphere, the plane for a
/// wall) and the direction towards it used in orientations (s - a, or -n for a wall).
struct Row {
  Vec3 d;
  double rhs = 0.0;
  Vec3 dir;
};

double det3(const Vec3& a, const Vec3& b, const Vec3& c) { return dot(a, cross(b, c)); }

/// Point nearest the apex (u = 0) on the set {row1}.
Vec3 nearest1(const Row& r) {
  const double g = norm2(r.d);
  return g > 0.0 ? (r.rhs / g) * r.d : Vec3{};
}

/// Point nearest the apex on {row1} ∩ {row2} (a line). `ok` false when the rows are parallel.
Vec3 nearest2(const Row& r1, const Row& r2, bool& ok) {
  const double g11 = norm2(r1.d), g22 = norm2(r2.d), g12 = dot(r1.d, r2.d);
  const double det = g11 * g22 - g12 * g12;
  ok = det > 1e-14 * g11 * g22;
  if (!ok) return Vec3{};
  const double l1 = (r1.rhs * g22 - r2.rhs * g12) / det;
  const double l2 = (r2.rhs * g11 - r1.rhs * g12) / det;
  return l1 * r1.d + l2 * r2.d;
}

/// The point of {row1} ∩ {row2} ∩ {row3}. `ok` false when the rows are dependent.
Vec3 solve3(const Row& r1, const Row& r2, const Row& r3, bool& ok) {
  const double det = det3(r1.d, r2.d, r3.d);
  const double scale = norm(r1.d) * norm(r2.d) * norm(r3.d);
  ok = std::abs(det) > 1e-13 * scale;
  if (!ok) return Vec3{};
  return (r1.rhs * cross(r2.d, r3.d) + r2.rhs * cross(r3.d, r1.d) + r3.rhs * cross(r1.d, r2.d)) / det;
}

/// Signed volume and first moment (relative to the apex) of the part of the apex's power cell
/// inside the dual of this tetrahedron: the six flags of the apex.
struct FlagSum {
  double volume = 0.0;
  Vec3 moment;  ///< sum of volume * centroid offset
  bool degenerate = false;
};

FlagSum apex_flags(const std::array<Row, 3>& r) {
  FlagSum s;
  bool ok = true;
  const Vec3 p = solve3(r[0], r[1], r[2], ok);
  if (!ok) { s.degenerate = true; return s; }
  const std::array<Vec3, 3> m = {nearest1(r[0]), nearest1(r[1]), nearest1(r[2])};
  std::array<Vec3, 3> c{};  // c[k]: face without vertex k, i.e. of the other two
  for (int k = 0; k < 3; ++k) {
    bool okf = true;
    c[static_cast<std::size_t>(k)] = nearest2(r[static_cast<std::size_t>((k + 1) % 3)], r[static_cast<std::size_t>((k + 2) % 3)], okf);
    if (!okf) { s.degenerate = true; return s; }
  }
  const double orient = det3(r[0].dir, r[1].dir, r[2].dir);
  const double sgn = orient > 0 ? 1.0 : (orient < 0 ? -1.0 : 0.0);
  // ordered (b, c, d): b the edge partner, c the face partner, d the remaining vertex; the sign
  // of (a, b, c, d) is the tetrahedron's sign times the parity of the permutation
  static constexpr int perm[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {0, 2, 1}, {2, 1, 0}, {1, 0, 2}};
  for (int q = 0; q < 6; ++q) {
    const int b = perm[q][0], e = perm[q][1], d = perm[q][2];
    const double parity = q < 3 ? 1.0 : -1.0;
    const Vec3& mb = m[static_cast<std::size_t>(b)];
    const Vec3& cf = c[static_cast<std::size_t>(d)];  // face of a, b, e: the one without d
    (void)e;
    const double v = parity * sgn * det3(mb, cf, p) / 6.0;
    s.volume += v;
    s.moment += (0.25 * v) * (mb + cf + p);
  }
  return s;
}

}  // namespace

double power_cells_top(std::span<const Vec3> centers, std::span<const double> radii, const FlowBox& box) {
  if (box.top > 0) return box.top;
  double top = 0.0;  // the wrap of x and z leaves y as it is
  for (std::size_t i = 0; i < centers.size() && i < radii.size(); ++i) top = std::max(top, centers[i].y + radii[i]);
  return top;
}

PowerCells power_cells(std::span<const Vec3> centers, std::span<const double> radii,
                       const FlowBox& box, double ghost_band) {
  if (centers.size() != radii.size())
    throw std::invalid_argument("pfv::power_cells: centers and radii differ in size");
  if (centers.size() < 4) throw std::invalid_argument("pfv::power_cells: fewer than 4 spheres");
  if (!(box.period_x > 0) || !(box.period_z > 0))
    throw std::invalid_argument("pfv::power_cells: periods must be > 0");
  if (!(ghost_band >= 1.0)) throw std::invalid_argument("pfv::power_cells: ghost_band must be >= 1");
  const double lx = box.period_x, lz = box.period_z;
  std::vector<Vec3> wrapped(centers.begin(), centers.end());
  double dmax = 0.0;
  for (std::size_t i = 0; i < wrapped.size(); ++i) {
    Vec3& c = wrapped[i];
    if (box.periodic_x) {
      c.x -= lx * std::floor(c.x / lx);
      if (c.x >= lx) c.x -= lx;
    } else if (!(c.x > 0.0 && c.x < lx)) {
      throw std::invalid_argument("pfv::power_cells: a sphere centre is outside the walls x = 0, l");
    }
    if (box.periodic_z) {
      c.z -= lz * std::floor(c.z / lz);
      if (c.z >= lz) c.z -= lz;
    } else if (!(c.z > 0.0 && c.z < lz)) {
      throw std::invalid_argument("pfv::power_cells: a sphere centre is outside the walls z = 0, s");
    }
    if (!(radii[i] > 0)) throw std::invalid_argument("pfv::power_cells: radius <= 0");
    dmax = std::max(dmax, 2 * radii[i]);
  }
  PowerCells out;
  out.top = power_cells_top(centers, radii, box);
  const auto t0 = Clock::now();
  detail::Triangulator tri;
  detail::Mesh mesh;
  double band = ghost_band;
  for (;;) {  // the one ghost-band policy (types.hpp, wider_ghost_band), as FlowSolver::remesh
    try {
      mesh = tri.build(wrapped, radii, lx, lz, box.periodic_x, box.periodic_z, out.top, band * dmax);
      break;
    } catch (const GhostBandTooNarrow&) {
      const double wider = wider_ghost_band(band);
      if (wider == 0.0) throw;
      band = wider;
    }
  }
  out.ghost_band = band;
  out.points = mesh.inserted;
  out.ghost_passes = mesh.passes;
  out.ghost_band_max = mesh.band_max / dmax;
  out.triangulate_s = seconds_since(t0);

  const auto t1 = Clock::now();
  const std::size_t n = centers.size();
  out.volume.assign(n, 0.0);
  std::vector<Vec3> moment(n, Vec3{});
  std::array<Plane, detail::kPlanes> planes{};
  for (int k = 0; k < detail::kPlanes; ++k) planes[static_cast<std::size_t>(k)] = wall_plane(-k - 1, lx, lz, out.top);
  auto plane_of = [&](int id) -> const Plane& { return planes[static_cast<std::size_t>(-id - 1)]; };
  for (std::size_t c = 0; c < mesh.size(); ++c) {
    const auto& v = mesh.vertex[c];
    bool unbounded = false;
    for (std::size_t a = 0; a < 4; ++a)
      for (std::size_t b = a + 1; b < 4; ++b)
        if (v[a] < 0 && v[b] < 0 && opposite(v[a], v[b])) unbounded = true;
    if (unbounded) { ++out.skipped; continue; }
    std::array<Vec3, 4> pos{};
    for (std::size_t k = 0; k < 4; ++k)
      if (v[k] >= 0)
        pos[k] = wrapped[static_cast<std::size_t>(v[k])] + Vec3{mesh.sx[c][k] * lx, 0.0, mesh.sz[c][k] * lz};
    for (std::size_t k = 0; k < 4; ++k) {
      if (v[k] < 0) continue;
      const auto id = static_cast<std::size_t>(v[k]);
      const Vec3& a = pos[k];
      const double wa = radii[id] * radii[id];
      std::array<Row, 3> rows{};
      std::size_t q = 0;
      for (std::size_t j = 0; j < 4; ++j) {
        if (j == k) continue;
        Row& r = rows[q++];
        if (v[j] >= 0) {
          const double wj = radii[static_cast<std::size_t>(v[j])] * radii[static_cast<std::size_t>(v[j])];
          r.d = pos[j] - a;
          r.rhs = 0.5 * (norm2(r.d) - (wj - wa));
          r.dir = r.d;
        } else {
          const Plane& pl = plane_of(v[j]);
          r.d = pl.n;
          r.rhs = pl.offset - dot(pl.n, a);
          r.dir = -pl.n;
        }
      }
      const FlagSum f = apex_flags(rows);
      if (f.degenerate) continue;  // a flat dual: no volume
      out.volume[id] += f.volume;
      moment[id] += f.moment;
    }
  }
  out.centroid.assign(n, Vec3{});
  for (std::size_t i = 0; i < n; ++i) {
    if (out.volume[i] > 0.0) {
      out.centroid[i] = wrapped[i] + moment[i] / out.volume[i];
    } else {
      out.volume[i] = 0.0;
      out.centroid[i] = wrapped[i];
      ++out.hidden;
    }
  }
  out.cells_s = seconds_since(t1);
  return out;
}

}  // namespace fluidize::pfv
