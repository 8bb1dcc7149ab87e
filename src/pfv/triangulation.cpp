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
#include <cmath>
#include <stdexcept>
#include <string>
#include <unordered_map>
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
struct KeyHash {
  std::size_t operator()(const Key& k) const noexcept {
    std::uint64_t h = 1469598103934665603ull;
    for (auto v : k) { h ^= v + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2); }
    return static_cast<std::size_t>(h);
  }
};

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

}  // namespace

struct Triangulator::Impl {
  Rt rt;
};

Triangulator::Triangulator() : impl_(std::make_unique<Impl>()) {}
Triangulator::~Triangulator() = default;
Triangulator::Triangulator(Triangulator&&) noexcept = default;
Triangulator& Triangulator::operator=(Triangulator&&) noexcept = default;

bool Triangulator::is_valid() const { return impl_->rt.is_valid(false); }

Mesh Triangulator::build(std::span<const Vec3> centers, std::span<const double> radii, double lx,
                         double lz, bool periodic_x, bool periodic_z, double top, double band) {
  Rt& rt = impl_->rt;
  rt.clear();
  const std::size_t n = centers.size();
  std::vector<std::pair<WPoint, VertexInfo>> pts;
  pts.reserve(n * 2 + 6);
  // Pores under the free top are wider (the top plane spans the dips of the surface), so the
  // spheres near the top get a band twice as wide. A walled axis has no ghosts.
  const int mx = periodic_x ? static_cast<int>(std::ceil(2 * band / lx)) : 0;
  const int mz = periodic_z ? static_cast<int>(std::ceil(2 * band / lz)) : 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& c = centers[i];
    const double w = radii[i] * radii[i];
    const double b = c.y > top - 2 * band ? 2 * band : band;
    for (int sx = -mx; sx <= mx; ++sx) {
      const double x = c.x + sx * lx;
      if (periodic_x && (x < -b || x >= lx + b)) continue;
      for (int sz = -mz; sz <= mz; ++sz) {
        const double z = c.z + sz * lz;
        if (periodic_z && (z < -b || z >= lz + b)) continue;
        pts.push_back({WPoint(Point(x, c.y, z), w),
                       VertexInfo{static_cast<int>(i), static_cast<std::int8_t>(sx), static_cast<std::int8_t>(sz)}});
      }
    }
  }
  // The planes: spheres so large that their surface is flat to ~1e-6 of the box over the
  // triangulated region; their geometry is never used, only their combinatorics. Each touches its
  // plane at the centre of the box face.
  const double extent = std::max({lx + 4 * band, lz + 4 * band, top});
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
  const std::size_t inserted = pts.size();
  rt.insert(pts.begin(), pts.end());  // spatial sort, sequential (CGAL 5.5 parallel RT3 has a race)

  Mesh mesh;
  mesh.vertices = rt.number_of_vertices();
  mesh.hidden = inserted - mesh.vertices;

  // Pass 1: base cells.
  std::unordered_map<Key, int, KeyHash> base;
  base.reserve(rt.number_of_finite_cells() / 2);
  std::vector<CellHandle> handles;
  handles.reserve(rt.number_of_finite_cells() / 2);
  for (auto c = rt.finite_cells_begin(); c != rt.finite_cells_end(); ++c) {
    Key key;
    int shx = 0, shz = 0;
    if (!cell_key(c, key, shx, shz)) { c->info().rep = -1; continue; }
    c->info().sx = static_cast<std::int8_t>(shx);
    c->info().sz = static_cast<std::int8_t>(shz);
    if (shx == 0 && shz == 0) {
      const int idx = static_cast<int>(handles.size());
      c->info().rep = idx;
      base.emplace(key, idx);
      handles.push_back(c);
    }
  }
  const std::size_t nc = handles.size();
  mesh.vertex.resize(nc);
  mesh.sx.resize(nc);
  mesh.sz.resize(nc);
  mesh.neighbor.resize(nc);
  mesh.nsx.resize(nc);
  mesh.nsz.resize(nc);
  // Pass 2: vertices and identified neighbours of base cells.
  for (std::size_t i = 0; i < nc; ++i) {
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
      if (rt.is_infinite(nb))
        throw GhostBandTooNarrow("pfv: a base pore touches the convex hull (ghost band too narrow "
                                 "or packing too thin)");
      if (nb->info().rep == -2) {
        Key key;
        int shx = 0, shz = 0;
        if (!cell_key(nb, key, shx, shz)) {
          nb->info().rep = -1;
        } else {
          auto it = base.find(key);
          nb->info().rep = it == base.end() ? -1 : it->second;
          nb->info().sx = static_cast<std::int8_t>(shx);
          nb->info().sz = static_cast<std::int8_t>(shz);
        }
      }
      if (nb->info().rep < 0)
        throw GhostBandTooNarrow("pfv: a pore next to the period boundary has no periodic copy "
                                 "(ghost band too narrow); increase ghost_band");
      mesh.neighbor[i][uk] = nb->info().rep;
      mesh.nsx[i][uk] = nb->info().sx;
      mesh.nsz[i][uk] = nb->info().sz;
    }
  }
  return mesh;
}

}  // namespace fluidize::pfv::detail
