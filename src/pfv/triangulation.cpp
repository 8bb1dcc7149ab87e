// The only CGAL code of fluidize: regular triangulation of the spheres, their periodic ghosts and
// huge spheres standing for the bottom and top planes and for the lateral walls of non-periodic
// axes, and the identification of periodic copies of cells with base cells (one pressure unknown
// per pore).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Regular_triangulation_cell_base_3.h>
#include <CGAL/Regular_triangulation_vertex_base_3.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "pfv/mesh.hpp"

namespace fluidize::pfv::detail {
namespace {

// --- the CGAL typedef ladder (the only one in the project) ---
struct VertexInfo {
  int id = 0;           // sphere id, or a plane id (kBottom, kTop, kWallX0, ...)
  std::int8_t sx = 0;   // periodic shift along x (in periods)
  std::int8_t sz = 0;   // along z
};
struct CellInfo {
  int rep = -2;         // base cell index; -1 = no base copy; -2 = not yet looked up
  std::int8_t sx = 0;   // shift of this copy relative to its base cell
  std::int8_t sz = 0;
};
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb0 = CGAL::Regular_triangulation_vertex_base_3<K>;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<VertexInfo, K, Vb0>;
using Cb0 = CGAL::Regular_triangulation_cell_base_3<K>;
using Cb = CGAL::Triangulation_cell_base_with_info_3<CellInfo, K, Cb0>;
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb, CGAL::Sequential_tag>;
using Rt = CGAL::Regular_triangulation_3<K, Tds>;
using WPoint = K::Weighted_point_3;
using Point = K::Point_3;
using CellHandle = Rt::Cell_handle;

// A cell is named by its four vertex tokens, normalised so that its lowest sphere vertex has no
// shift; the normalised, sorted tokens are the same for every periodic copy of the cell.
using Key = std::array<std::uint64_t, 4>;

std::uint64_t token(int id, int sx, int sz) {
  // walls map above every sphere id and never shift
  const std::uint64_t uid = id >= 0 ? static_cast<std::uint64_t>(id) : (1ull << 40) - 1 + static_cast<std::uint64_t>(-id);
  return (uid << 16) | (static_cast<std::uint64_t>(sx + 128) << 8) | static_cast<std::uint64_t>(sz + 128);
}

/// Normalised key of a cell and the shift of this copy (that of its lowest sphere vertex).
/// Returns false when the cell has no sphere vertex.
bool cell_key(const CellHandle& c, Key& key, int& shx, int& shz) {
  int best = -1;
  int bx = 0, bz = 0;
  for (int k = 0; k < 4; ++k) {
    const VertexInfo& vi = c->vertex(k)->info();
    if (vi.id < 0) continue;
    if (best < 0 || vi.id < best || (vi.id == best && (vi.sx < bx || (vi.sx == bx && vi.sz < bz)))) {
      best = vi.id; bx = vi.sx; bz = vi.sz;
    }
  }
  if (best < 0) return false;
  for (int k = 0; k < 4; ++k) {
    const VertexInfo& vi = c->vertex(k)->info();
    key[static_cast<std::size_t>(k)] = vi.id < 0 ? token(vi.id, 0, 0) : token(vi.id, vi.sx - bx, vi.sz - bz);
  }
  std::sort(key.begin(), key.end());
  shx = bx;
  shz = bz;
  return true;
}

/// The base cells by key: bucketed by the sphere of their lowest token (a cell's key is sorted
/// and a sphere token is below every plane token), each bucket in insertion order, so a repeated
/// key finds its first cell. It replaced an std::unordered_map (issue 14): no allocation per
/// cell, and a scan of about six keys per look-up.
class CellIndex {
 public:
  void build(const std::vector<Key>& keys, std::size_t spheres) {
    start_.assign(spheres + 1, 0);
    for (const Key& k : keys) ++start_[bucket(k) + 1];
    for (std::size_t b = 0; b < spheres; ++b) start_[b + 1] += start_[b];
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    cell_.resize(keys.size());
    key_.resize(keys.size());
    for (std::size_t i = 0; i < keys.size(); ++i) {
      const auto f = static_cast<std::size_t>(fill[bucket(keys[i])]++);
      cell_[f] = static_cast<int>(i);
      key_[f] = keys[i];
    }
  }
  /// The base cell with key `k`, or -1.
  [[nodiscard]] int find(const Key& k) const {
    const std::size_t b = static_cast<std::size_t>(k[0] >> 16);
    if (b + 1 >= start_.size()) return -1;
    for (int q = start_[b]; q < start_[b + 1]; ++q)
      if (key_[static_cast<std::size_t>(q)] == k) return cell_[static_cast<std::size_t>(q)];
    return -1;
  }

 private:
  [[nodiscard]] std::size_t bucket(const Key& k) const {
    const auto b = static_cast<std::size_t>(k[0] >> 16);
    if (b + 1 >= start_.size()) throw std::logic_error("pfv: a base cell without a sphere token");
    return b;
  }
  std::vector<int> start_;
  std::vector<int> cell_;
  std::vector<Key> key_;
};

}  // namespace

struct Triangulator::Impl {
  Rt rt;
};

Triangulator::Triangulator() : impl_(std::make_unique<Impl>()) {}
Triangulator::~Triangulator() = default;
Triangulator::Triangulator(Triangulator&&) noexcept = default;
Triangulator& Triangulator::operator=(Triangulator&&) noexcept = default;

bool Triangulator::is_valid() const { return impl_->rt.is_valid(false); }

namespace {

/// Orthocentre (power centre) of a base cell and the radius of the ball around it that holds
/// every sphere centre able to conflict with the cell: a sphere (p, r) lies inside the cell's
/// orthosphere (o, R) in the power sense when |p - o|^2 - r^2 < R^2, so only centres with
/// |p - o| < sqrt(R^2 + rmax^2) can. A plane vertex is taken in the limit of its huge sphere: the
/// orthocentre lies on the plane (as the geometry takes it, tessellation.cpp and geometry.cpp).
/// Returns false for a cell with two facing planes (a layer one sphere thick: no bounded dual, no
/// finite orthosphere) or a flat one.
struct Ball {
  Vec3 o;
  double rho = 0.0;
};

bool conflict_ball(const CellHandle& c, std::span<const Vec3> centers, std::span<const double> radii,
                   double lx, double lz, double top, double rmax2, Ball& out) {
  std::array<Vec3, 4> pos{};
  std::array<double, 4> w{};
  std::array<int, 4> id{};
  int apex = -1;
  for (int k = 0; k < 4; ++k) {
    const VertexInfo& vi = c->vertex(k)->info();
    const auto uk = static_cast<std::size_t>(k);
    id[uk] = vi.id;
    if (vi.id >= 0) {
      const auto i = static_cast<std::size_t>(vi.id);
      pos[uk] = centers[i] + Vec3{vi.sx * lx, 0.0, vi.sz * lz};
      w[uk] = radii[i] * radii[i];
      if (apex < 0) apex = k;
    }
  }
  if (apex < 0) return false;
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b) {
      const int lo = std::min(id[static_cast<std::size_t>(a)], id[static_cast<std::size_t>(b)]);
      const int hi = std::max(id[static_cast<std::size_t>(a)], id[static_cast<std::size_t>(b)]);
      if (hi < 0 && hi - lo == 1 && (-hi) % 2 == 1) return false;  // (-2,-1) (-4,-3) (-6,-5)
    }
  // rows d . u = rhs for u = o - a: equal power with a for a sphere, the plane for a wall
  const Vec3& a = pos[static_cast<std::size_t>(apex)];
  const double wa = w[static_cast<std::size_t>(apex)];
  std::array<Vec3, 3> d{};
  std::array<double, 3> rhs{};
  std::size_t q = 0;
  for (int k = 0; k < 4; ++k) {
    if (k == apex) continue;
    const auto uk = static_cast<std::size_t>(k);
    if (id[uk] >= 0) {
      d[q] = pos[uk] - a;
      rhs[q] = 0.5 * (norm2(d[q]) - (w[uk] - wa));
    } else {
      Vec3 n{};
      double off = 0.0;  // plane n . x = off
      switch (id[uk]) {
        case kBottom: n = {0.0, 1.0, 0.0}; off = 0.0; break;
        case kTop: n = {0.0, 1.0, 0.0}; off = top; break;
        case kWallX0: n = {1.0, 0.0, 0.0}; off = 0.0; break;
        case kWallX1: n = {1.0, 0.0, 0.0}; off = lx; break;
        case kWallZ0: n = {0.0, 0.0, 1.0}; off = 0.0; break;
        default: n = {0.0, 0.0, 1.0}; off = lz; break;
      }
      d[q] = n;
      rhs[q] = off - dot(n, a);
    }
    ++q;
  }
  const double det = dot(d[0], cross(d[1], d[2]));
  if (!(std::abs(det) > 1e-13 * norm(d[0]) * norm(d[1]) * norm(d[2]))) return false;
  const Vec3 u = (rhs[0] * cross(d[1], d[2]) + rhs[1] * cross(d[2], d[0]) + rhs[2] * cross(d[0], d[1])) / det;
  out.o = a + u;
  out.rho = std::sqrt(std::max(0.0, norm2(u) - wa + rmax2));
  return true;
}

/// Pass 2 of build: the vertices of every base cell and its neighbours identified with base
/// cells. Returns -1, or the first base cell with a neighbour on the hull or without a base copy.
int identify(const Rt& rt, const std::vector<CellHandle>& handles,
             const CellIndex& base, Mesh& mesh) {
  for (std::size_t i = 0; i < handles.size(); ++i) {
    const CellHandle& c = handles[i];
    for (int k = 0; k < 4; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      const VertexInfo& vi = c->vertex(k)->info();
      mesh.vertex[i][uk] = vi.id;
      mesh.sx[i][uk] = vi.sx;
      mesh.sz[i][uk] = vi.sz;
      // a facet made of planes only (a box edge or corner) has no area: no throat across it
      bool sphere_facet = false;
      for (int j = 0; j < 4; ++j)
        if (j != k && c->vertex(j)->info().id >= 0) sphere_facet = true;
      if (!sphere_facet) {
        mesh.neighbor[i][uk] = -1;
        mesh.nsx[i][uk] = 0;
        mesh.nsz[i][uk] = 0;
        continue;
      }
      CellHandle nb = c->neighbor(k);
      if (rt.is_infinite(nb)) return static_cast<int>(i);
      if (nb->info().rep == -2) {
        Key key;
        int shx = 0, shz = 0;
        if (!cell_key(nb, key, shx, shz)) {
          nb->info().rep = -1;
        } else {
          nb->info().rep = base.find(key);
          nb->info().sx = static_cast<std::int8_t>(shx);
          nb->info().sz = static_cast<std::int8_t>(shz);
        }
      }
      if (nb->info().rep < 0) return static_cast<int>(i);
      mesh.neighbor[i][uk] = nb->info().rep;
      mesh.nsx[i][uk] = nb->info().sx;
      mesh.nsz[i][uk] = nb->info().sz;
    }
  }
  return -1;
}

}  // namespace

Mesh Triangulator::build(std::span<const Vec3> centers, std::span<const double> radii, double lx,
                         double lz, bool periodic_x, bool periodic_z, double top, double band) {
  Rt& rt = impl_->rt;
  rt.clear();
  const std::size_t n = centers.size();
  double rmax = 0.0;
  for (double r : radii) rmax = std::max(rmax, r);
  const double dmax = 2 * rmax;
  // The ghosts are copies of the spheres whose centres lie within b(y) of the box on each periodic
  // axis, b a profile over slabs one max diameter high, `band` everywhere at first. After each
  // insertion every base cell's conflict ball (conflict_ball) is checked against the profile: a
  // cell whose ball stays inside the ghosted region is a cell of the infinite periodic
  // triangulation (no point left out can conflict with it); otherwise b is raised over the
  // ball's slabs to cover it, the missing copies are inserted and the check runs again. So the
  // band is as wide as the pores at each height need (the wide pores under the free top), and the
  // base cells are those of the periodic triangulation whatever `band` was.
  const double cap = kGhostBandMax * dmax;
  const double h = dmax;
  const int nslab = std::max(1, static_cast<int>(std::ceil(top / h)));
  auto slab = [&](double y) {
    const int s = static_cast<int>(std::floor(y / h));
    return std::clamp(s, 0, nslab - 1);
  };
  std::vector<double> want(static_cast<std::size_t>(nslab), band);   // the profile asked for
  // The pores bounded by the free-top plane span the dips of the surface and reach further: the
  // slabs within one diameter of the top start at 1.5 bands (a calibration: deposit_5000 needs
  // 2.4 D there, YADE's looser periodic_5000 and periodic_1000 3.0 D, against 1.3-1.7 D below;
  // docs/pfv.md). It saves an insertion pass, at about 1 % more points.
  for (int s = 0; s < nslab; ++s)
    if ((s + 1) * h > top - h) want[static_cast<std::size_t>(s)] = 1.5 * band;
  std::vector<double> have(static_cast<std::size_t>(nslab), -1.0);   // the profile inserted (-1: no pass yet)
  std::vector<std::pair<WPoint, VertexInfo>> pts;
  pts.reserve(n * 2 + 6);
  // The planes: spheres so large that their surface is flat to ~1e-6 of the box over the widest
  // ghosted region; their geometry is never used, only their combinatorics. Each touches its
  // plane at the centre of the box face.
  const double extent = std::max({lx + 2 * cap, lz + 2 * cap, top});
  const double big = 1e5 * extent;
  const double xm = 0.5 * lx, ym = 0.5 * top, zm = 0.5 * lz;
  pts.push_back({WPoint(Point(xm, -big, zm), big * big), VertexInfo{kBottom, 0, 0}});
  pts.push_back({WPoint(Point(xm, top + big, zm), big * big), VertexInfo{kTop, 0, 0}});
  if (!periodic_x) {
    pts.push_back({WPoint(Point(-big, ym, zm), big * big), VertexInfo{kWallX0, 0, 0}});
    pts.push_back({WPoint(Point(lx + big, ym, zm), big * big), VertexInfo{kWallX1, 0, 0}});
  }
  if (!periodic_z) {
    pts.push_back({WPoint(Point(xm, ym, -big), big * big), VertexInfo{kWallZ0, 0, 0}});
    pts.push_back({WPoint(Point(xm, ym, lz + big), big * big), VertexInfo{kWallZ1, 0, 0}});
  }
  auto inside = [](double v, double l, double b) { return v >= -b && v < l + b; };
  Mesh mesh;
  CellIndex base;
  std::vector<CellHandle> handles;
  std::vector<Key> keys;
  std::size_t inserted = 0;
  const double rmax2 = rmax * rmax;
  for (int pass = 0;; ++pass) {
    // insert the copies inside the asked-for profile and not inside the inserted one
    double widest = 0.0;
    for (double b : want) widest = std::max(widest, b);
    const int mx = periodic_x ? static_cast<int>(std::ceil(widest / lx)) : 0;
    const int mz = periodic_z ? static_cast<int>(std::ceil(widest / lz)) : 0;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3& c = centers[i];
      const auto s = static_cast<std::size_t>(slab(c.y));
      const double b = want[s], b0 = have[s];
      if (b0 >= b) continue;
      const double wt = radii[i] * radii[i];
      for (int sx = -mx; sx <= mx; ++sx) {
        const double x = c.x + sx * lx;
        if (!inside(x, lx, b)) continue;
        for (int sz = -mz; sz <= mz; ++sz) {
          const double z = c.z + sz * lz;
          if (!inside(z, lz, b)) continue;
          const bool base_copy = sx == 0 && sz == 0;
          if (b0 >= 0.0 && (base_copy || (inside(x, lx, b0) && inside(z, lz, b0)))) continue;
          pts.push_back({WPoint(Point(x, c.y, z), wt),
                         VertexInfo{static_cast<int>(i), static_cast<std::int8_t>(sx), static_cast<std::int8_t>(sz)}});
        }
      }
    }
    have = want;
    inserted += pts.size();
    rt.insert(pts.begin(), pts.end());  // spatial sort, sequential (CGAL 5.5 parallel RT3 has a race)
    pts.clear();
    mesh.passes = pass + 1;

    // Pass 1: the base cells, each checked: its conflict ball against the inserted profile.
    handles.clear();
    keys.clear();
    handles.reserve(rt.number_of_finite_cells() / 2);
    keys.reserve(rt.number_of_finite_cells() / 2);
    bool grow = false;
    for (auto c = rt.finite_cells_begin(); c != rt.finite_cells_end(); ++c) {
      c->info().rep = -2;
      Key key;
      int shx = 0, shz = 0;
      if (!cell_key(c, key, shx, shz)) { c->info().rep = -1; continue; }
      c->info().sx = static_cast<std::int8_t>(shx);
      c->info().sz = static_cast<std::int8_t>(shz);
      if (shx != 0 || shz != 0) continue;
      c->info().rep = static_cast<int>(handles.size());
      handles.push_back(c);
      keys.push_back(key);
      Ball ball;
      if (!(periodic_x || periodic_z) || !conflict_ball(c, centers, radii, lx, lz, top, rmax2, ball)) continue;
      double need = 0.0;  // reach of the ball beyond the box on the periodic axes
      if (periodic_x) need = std::max({need, ball.rho - ball.o.x, ball.o.x + ball.rho - lx});
      if (periodic_z) need = std::max({need, ball.rho - ball.o.z, ball.o.z + ball.rho - lz});
      if (need <= 0.0) continue;
      const int s0 = slab(ball.o.y - ball.rho), s1 = slab(ball.o.y + ball.rho);
      bool covered = true;
      for (int s = s0; s <= s1 && covered; ++s) covered = have[static_cast<std::size_t>(s)] >= need;
      if (covered) continue;
      // raise the profile over the ball's slabs past the ball (a quarter diameter spare, so that
      // the cells that replace this one seldom need another pass), at most to the cap; a ball
      // that the capped profile already holds in vain is a pore wider than the widest band
      const double to = std::min(cap, need + 0.25 * dmax);
      bool raised = false;
      for (int s = s0; s <= s1; ++s) {
        double& w = want[static_cast<std::size_t>(s)];
        w = std::max(w, to);
        if (have[static_cast<std::size_t>(s)] < to) raised = true;
      }
      if (!raised)
        throw GhostBandTooNarrow("pfv: a pore at the period boundary reaches beyond the widest ghost "
                                 "band (40 max diameters): packing too sparse");
      grow = true;
    }
    if (grow) continue;
    // Pass 2: vertices and identified neighbours of base cells. A neighbour outside the ghosts
    // (the hull) or without a base copy means the band is short next to that cell: widen the
    // profile over its slabs by half a diameter and insert again.
    const std::size_t nc = handles.size();
    mesh.vertex.resize(nc);
    mesh.sx.resize(nc);
    mesh.sz.resize(nc);
    mesh.neighbor.resize(nc);
    mesh.nsx.resize(nc);
    mesh.nsz.resize(nc);
    base.build(keys, n);
    const int bad = identify(rt, handles, base, mesh);
    if (bad < 0) break;
    Ball ball;
    int s0 = 0, s1 = nslab - 1;
    if (conflict_ball(handles[static_cast<std::size_t>(bad)], centers, radii, lx, lz, top, rmax2, ball)) {
      s0 = slab(ball.o.y - ball.rho);
      s1 = slab(ball.o.y + ball.rho);
    }
    bool raised = false;
    for (int s = s0; s <= s1; ++s) {
      double& w = want[static_cast<std::size_t>(s)];
      const double to = std::min(cap, have[static_cast<std::size_t>(s)] + 0.5 * dmax);
      w = std::max(w, to);
      if (have[static_cast<std::size_t>(s)] < to) raised = true;
    }
    if (!raised)
      throw GhostBandTooNarrow("pfv: a pore at the period boundary has no periodic copy within the "
                               "widest ghost band (40 max diameters): packing too sparse or too thin");
  }
  mesh.vertices = rt.number_of_vertices();
  mesh.inserted = inserted;
  mesh.hidden = inserted - mesh.vertices;
  mesh.band_min = *std::min_element(have.begin(), have.end());
  mesh.band_max = *std::max_element(have.begin(), have.end());
  return mesh;
}

}  // namespace fluidize::pfv::detail
