// Per-pore and per-throat geometry of the PFV model (Chareyre et al. 2012, section 3):
// pore volumes minus sphere sectors, prisms at the walls, throat fluid areas, hydraulic radii,
// lengths between weighted circumcentres, conductances and the force vectors per unit pressure
// jump. Written from the papers' definitions; see docs/pfv.md for the formulas.
#include "pfv/geometry.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <initializer_list>
#include <tuple>
#include <utility>

#include "core/constants.hpp"

namespace fluidize::pfv::detail {

namespace {

/// atan2(y, x) without a branch, so that a loop of them vectorizes: the octant reduction to
/// t = min(|y|, |x|) / max(|y|, |x|) in [0, 1], then Cephes' atan (S. Moshier): t > 0.66 is
/// mapped to (t - 1) / (t + 1) about pi/4 (computed as (lo - hi) / (lo + hi)), and atan(u) = u + u z P(z) / Q(z), z = u^2, with
/// his degree 4/5 rational coefficients; the octant undone, the sign of y given back. Within 2
/// ulp of std::atan2 (test PfvFactor.Atan2BatchMatchesStd); a zero is taken as +0 (std::atan2
/// gives pi for (0, -0); the geometry's y are norms and absolute values, >= +0). Selects, not
/// branches, and geometry.cpp is built with -fno-trapping-math (src/pfv/CMakeLists.txt: no value
/// changes), so that GCC vectorizes the batch loop.
[[gnu::always_inline]] inline double atan2_poly(double y, double x) {
  constexpr double kP0 = -8.750608600031904122785e-1, kP1 = -1.615753718733365076637e1,
                   kP2 = -7.500855792314704667340e1, kP3 = -1.228866684490136173410e2,
                   kP4 = -6.485021904942025371773e1;
  constexpr double kQ0 = 2.485846490142306297962e1, kQ1 = 1.650270098316988542046e2,
                   kQ2 = 4.328810604912902668951e2, kQ3 = 4.853903996359136964868e2,
                   kQ4 = 1.945506571482613964425e2;
  constexpr double kMoreBits = 6.123233995736765886130e-17;  // pi/2 - double(pi/2)
  constexpr double kPi4 = 7.85398163397448309616e-1, kPi2 = 1.57079632679489661923, kPi = 3.14159265358979323846;
  const double ay = std::abs(y), ax = std::abs(x);
  const double hi = ay > ax ? ay : ax, lo = ay > ax ? ax : ay;
  // u = t or (t - 1) / (t + 1) as one quotient, its denominator never 0 (both 0: u = 0)
  const bool big = lo > 0.66 * hi;
  const double nu = big ? lo - hi : lo, du = big ? lo + hi : hi;
  const double u = nu / (du > 0.0 ? du : 1.0);
  const double z = u * u;
  const double pz = (((kP0 * z + kP1) * z + kP2) * z + kP3) * z + kP4;
  const double qz = ((((z + kQ0) * z + kQ1) * z + kQ2) * z + kQ3) * z + kQ4;
  double r = u * z * pz / qz + u;
  r = big ? kPi4 + (r + 0.5 * kMoreBits) : r;
  r = ay > ax ? (kPi2 - r) + kMoreBits : r;
  r = x < 0.0 ? (kPi - r) + 2.0 * kMoreBits : r;
  return y < 0.0 ? -r : r;
}

/// Numerator and denominator of the solid angle of a trihedron (Van Oosterom & Strackee):
/// Omega = 2 atan2(num, den).
[[gnu::always_inline]] inline void solid_angle_terms(const Vec3& a, const Vec3& b, const Vec3& c, double& num,
                                                     double& den) {
  const double la = norm(a), lb = norm(b), lc = norm(c);
  num = std::abs(dot(a, cross(b, c)));
  den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
}

}  // namespace

void atan2_batch(const double* y, const double* x, double* out, std::size_t n) {
#pragma omp simd
  for (std::size_t i = 0; i < n; ++i) out[i] = atan2_poly(y[i], x[i]);
}

double solid_angle(const Vec3& a, const Vec3& b, const Vec3& c) {
  double num = 0.0, den = 0.0;
  solid_angle_terms(a, b, c, num, den);
  return 2.0 * std::atan2(num, den);
}

bool power_center(const std::array<Vec3, 4>& p, const std::array<double, 4>& w, Vec3& out) {
  const Vec3 d1 = p[1] - p[0], d2 = p[2] - p[0], d3 = p[3] - p[0];
  const double det = dot(d1, cross(d2, d3));
  const double scale = norm(d1) * norm(d2) * norm(d3);
  if (!(std::abs(det) > 1e-12 * scale)) return false;
  const double b1 = 0.5 * (norm2(d1) - (w[1] - w[0]));
  const double b2 = 0.5 * (norm2(d2) - (w[2] - w[0]));
  const double b3 = 0.5 * (norm2(d3) - (w[3] - w[0]));
  out = p[0] + (b1 * cross(d2, d3) + b2 * cross(d3, d1) + b3 * cross(d1, d2)) / det;
  return true;
}

bool power_center_on_plane(const std::array<Vec3, 3>& p, const std::array<double, 3>& w,
                           double yw, Vec3& out) {
  // x = p0 + y with y.y = yw - p0.y; d_k . y = (|d_k|^2 - (w_k - w_0)) / 2 for k = 1, 2.
  const Vec3 d1 = p[1] - p[0], d2 = p[2] - p[0];
  const double hy = yw - p[0].y;
  const double r1 = 0.5 * (norm2(d1) - (w[1] - w[0])) - d1.y * hy;
  const double r2 = 0.5 * (norm2(d2) - (w[2] - w[0])) - d2.y * hy;
  const double det = d1.x * d2.z - d1.z * d2.x;
  const double scale = (std::abs(d1.x) + std::abs(d1.z)) * (std::abs(d2.x) + std::abs(d2.z));
  if (!(std::abs(det) > 1e-12 * scale)) return false;
  const double yx = (r1 * d2.z - r2 * d1.z) / det;
  const double yz = (d1.x * r2 - d2.x * r1) / det;
  out = Vec3{p[0].x + yx, yw, p[0].z + yz};
  return true;
}

bool power_center_on_planes(std::span<const Vec3> p, std::span<const double> w,
                            std::span<const Plane> planes, Vec3& out) {
  // x = p0 + y with the fixed coordinates of y set by the planes; for k >= 1 the equal-power
  // conditions are linear: d_k . y = (|d_k|^2 - (w_k - w_0)) / 2, d_k = p_k - p_0.
  const std::size_t n = p.size();
  Vec3 y{};
  bool fixed[3] = {false, false, false};
  for (const Plane& pl : planes) {
    y[pl.axis] = pl.pos - p[0][pl.axis];
    fixed[pl.axis] = true;
  }
  int fa[3] = {0, 0, 0};
  std::size_t nf = 0;
  for (int a = 0; a < 3; ++a)
    if (!fixed[a]) fa[nf++] = a;
  if (n == 0 || nf + 1 != n) return false;
  double m[2][2] = {{0, 0}, {0, 0}}, b[2] = {0, 0};
  double scale = 0;
  for (std::size_t k = 1; k < n; ++k) {
    const Vec3 d = p[k] - p[0];
    double rhs = 0.5 * (norm2(d) - (w[k] - w[0]));
    for (int a = 0; a < 3; ++a)
      if (fixed[a]) rhs -= d[a] * y[a];
    b[k - 1] = rhs;
    for (std::size_t j = 0; j < nf; ++j) {
      m[k - 1][j] = d[fa[j]];
      scale = std::max(scale, std::abs(d[fa[j]]));
    }
  }
  if (nf == 1) {
    if (!(std::abs(m[0][0]) > 1e-12 * scale)) return false;
    y[fa[0]] = b[0] / m[0][0];
  } else if (nf == 2) {
    const double det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    if (!(std::abs(det) > 1e-12 * scale * scale)) return false;
    y[fa[0]] = (b[0] * m[1][1] - b[1] * m[0][1]) / det;
    y[fa[1]] = (m[0][0] * b[1] - m[1][0] * b[0]) / det;
  }
  out = p[0] + y;
  for (const Plane& pl : planes) out[pl.axis] = pl.pos;  // exactly on the planes
  return true;
}

std::array<Plane, kPlanes> box_planes(double lx, double lz, double top) {
  std::array<Plane, kPlanes> pl{};
  pl[static_cast<std::size_t>(plane_index(kBottom))] = {1, 0.0, 1.0};
  pl[static_cast<std::size_t>(plane_index(kTop))] = {1, top, -1.0};
  pl[static_cast<std::size_t>(plane_index(kWallX0))] = {0, 0.0, 1.0};
  pl[static_cast<std::size_t>(plane_index(kWallX1))] = {0, lx, -1.0};
  pl[static_cast<std::size_t>(plane_index(kWallZ0))] = {2, 0.0, 1.0};
  pl[static_cast<std::size_t>(plane_index(kWallZ1))] = {2, lz, -1.0};
  return pl;
}

namespace {

// Area of a convex polygon in the (x, z) plane clipped by the half-plane n.(x, z) <= c.
using P2 = std::array<double, 2>;
std::vector<P2> clip(const std::vector<P2>& poly, double nx, double nz, double c) {
  std::vector<P2> out;
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    const P2& a = poly[i];
    const P2& b = poly[(i + 1) % n];
    const double fa = nx * a[0] + nz * a[1] - c, fb = nx * b[0] + nz * b[1] - c;
    if (fa <= 0) out.push_back(a);
    if ((fa < 0 && fb > 0) || (fa > 0 && fb < 0)) {
      const double t = fa / (fa - fb);
      out.push_back({a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])});
    }
  }
  return out;
}
double area2(const std::vector<P2>& poly) {
  double s = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const P2& a = poly[i];
    const P2& b = poly[(i + 1) % poly.size()];
    s += a[0] * b[1] - a[1] * b[0];
  }
  return 0.5 * std::abs(s);
}

}  // namespace

double aperture_area(std::span<const Vec3> corners, const Injection& inj, double lx, double lz,
                     bool periodic_x, bool periodic_z) {
  std::vector<P2> poly;
  poly.reserve(corners.size());
  for (const Vec3& c : corners) poly.push_back(P2{c.x, c.z});
  if (inj.shape == Aperture::none) return 0.0;
  if (inj.shape == Aperture::uniform) return area2(poly);
  double total = 0.0;
  const int ix = periodic_x ? 2 : 0;
  if (inj.shape == Aperture::band) {
    const double h = 0.5 * std::min(inj.width, lx);
    for (int m = -ix; m <= ix; ++m) {
      const double xc = inj.x0 + m * lx;
      auto p = clip(poly, 1, 0, xc + h);
      if (p.size() >= 3) p = clip(p, -1, 0, -(xc - h));
      if (p.size() >= 3) total += area2(p);
    }
    return total;
  }
  // disc: clipped by a regular 128-gon with the disc's area
  constexpr int kSides = 128;
  const double r = 0.5 * inj.width *
                   std::sqrt((2 * kPi / kSides) / std::sin(2 * kPi / kSides));  // equal area
  const double apothem = r * std::cos(kPi / kSides);
  const int jx = periodic_x ? 1 : 0, jz = periodic_z ? 1 : 0;
  for (int mx = -jx; mx <= jx; ++mx) {
    for (int mz = -jz; mz <= jz; ++mz) {
      const double xc = inj.x0 + mx * lx, zc = inj.z0 + mz * lz;
      auto p = poly;
      for (int s = 0; s < kSides && p.size() >= 3; ++s) {
        const double th = 2 * kPi * (s + 0.5) / kSides;
        const double nx = std::cos(th), nz = std::sin(th);
        p = clip(p, nx, nz, nx * xc + nz * zc + apothem);
      }
      if (p.size() >= 3) total += area2(p);
    }
  }
  return total;
}

ThroatGeometry throat_geometry(std::span<const Vec3> pts, std::span<const double> rad,
                               const Vec3& c1, const Vec3& c2, const Vec3& normal_hint,
                               std::span<const std::uint8_t> on_plane,
                               const std::array<Plane, kPlanes>* planes) {
  ThroatGeometry g;
  const std::size_t n = pts.size();
  Vec3 s{};
  for (std::size_t i = 1; i + 1 < n; ++i) s += 0.5 * cross(pts[i] - pts[0], pts[i + 1] - pts[0]);
  if (dot(s, normal_hint) < 0) s = -s;
  g.area_vector = s;
  g.area = norm(s);
  // every angle of the throat first (the polygon's corner angles, then the solid angles of the
  // pyramids' sphere corners), then their arc tangents in one vectorized batch (atan2_batch),
  // then the sums in the order of the terms
  constexpr std::size_t kMaxAngles = 4 + 2 * 2 * 3;  // n <= 4: 4 corners, 2 apexes x 2 triangles x 3
  std::array<double, kMaxAngles> ay{}, ax{}, ang{};
  std::size_t na = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (!(rad[k] > 0)) continue;
    const Vec3 u = pts[(k + n - 1) % n] - pts[k], w = pts[(k + 1) % n] - pts[k];
    ay[na] = norm(cross(u, w));
    ax[na] = dot(u, w);
    ++na;
  }
  const std::size_t ncorner = na;
  double vol = 0;
  for (const Vec3& apex : {c1, c2}) {
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const std::array<std::size_t, 3> t = {0, i, i + 1};
      vol += std::abs(dot(pts[t[1]] - pts[t[0]], cross(pts[t[2]] - pts[t[0]], apex - pts[t[0]]))) / 6.0;
      for (std::size_t a = 0; a < 3; ++a) {
        const std::size_t k = t[a];
        if (!(rad[k] > 0)) continue;
        const Vec3& p = pts[k];
        solid_angle_terms(pts[t[(a + 1) % 3]] - p, pts[t[(a + 2) % 3]] - p, apex - p, ay[na], ax[na]);
        ++na;
      }
    }
  }
  atan2_batch(ay.data(), ax.data(), ang.data(), na);
  double cross_sum = 0;
  std::size_t q = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (!(rad[k] > 0)) continue;
    g.cross_section[k] = 0.5 * rad[k] * rad[k] * ang[q++];
    cross_sum += g.cross_section[k];
  }
  g.fluid_area = g.area - cross_sum;
  // throat region: the two pyramids with the facet as base and the pore centres as apexes
  double vsolid = 0, ssolid = 0;
  for (int side = 0; side < 2; ++side) {
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const std::array<std::size_t, 3> t = {0, i, i + 1};
      for (std::size_t a = 0; a < 3; ++a) {
        const std::size_t k = t[a];
        if (!(rad[k] > 0)) continue;
        const double om = 2.0 * ang[q++];
        g.solid_surface[k] += om * rad[k] * rad[k];
        vsolid += om * rad[k] * rad[k] * rad[k] / 3.0;
      }
    }
  }
  if (q != na || ncorner > na) throw std::logic_error("pfv: throat angle count");
  // wall surface: faces (q_a, q_b, apex) of the pyramids lying in a plane, i.e. a polygon edge
  // between two projection points on the same plane and an apex on it (a wall pore's centre)
  if (on_plane.size() == n && planes != nullptr) {
    for (const Vec3& apex : {c1, c2}) {
      for (std::size_t i = 0; i < n; ++i) {
        const std::size_t j = (i + 1) % n;
        const unsigned common = static_cast<unsigned>(on_plane[i] & on_plane[j]);
        if (common == 0) continue;
        for (std::size_t w = 0; w < static_cast<std::size_t>(kPlanes); ++w) {
          if (!(common & (1u << w))) continue;
          const Plane& pl = (*planes)[w];
          const double tol = 1e-9 * (std::abs(pl.pos) + norm(pts[j] - pts[i]));
          if (std::abs(apex[pl.axis] - pl.pos) > tol) continue;
          const double a = 0.5 * norm(cross(pts[j] - pts[i], apex - pts[i]));
          g.plane_surface[w] += a;
          g.wall_surface += a;
        }
      }
    }
  }
  for (double x : g.solid_surface) ssolid += x;
  ssolid += g.wall_surface;
  g.fluid_volume = vol - vsolid;
  g.hydraulic_radius = ssolid > 0 ? g.fluid_volume / ssolid : 0.0;
  return g;
}

namespace {

/// The planes among a cell's (or facet's) vertices are usable when they are mutually
/// perpendicular (distinct axes): a side, a box edge or a box corner. Two opposite planes (bottom
/// and top: a column one sphere thick; or the two walls of one axis) make a cell without volume.
bool perpendicular(std::span<const int> ids, const std::array<Plane, kPlanes>& planes) {
  bool seen[3] = {false, false, false};
  for (const int id : ids) {
    const int a = planes[static_cast<std::size_t>(plane_index(id))].axis;
    if (seen[a]) return false;
    seen[a] = true;
  }
  return true;
}

std::uint8_t plane_bit(int id) { return static_cast<std::uint8_t>(1u << plane_index(id)); }

}  // namespace

Geometry build_geometry(const Mesh& mesh, std::span<const Vec3> centers,
                        std::span<const double> radii, double lx, double lz, double top,
                        const FlowParams& params) {
  Geometry g;
  const std::size_t nc = mesh.size();
  const int nthreads = params.threads > 0 ? params.threads : omp_get_max_threads();
  const std::array<Plane, kPlanes> planes = box_planes(lx, lz, top);
  auto plane = [&](int id) -> const Plane& { return planes[static_cast<std::size_t>(plane_index(id))]; };
  auto project = [&](Vec3 q, int id) {
    const Plane& pl = plane(id);
    q[pl.axis] = pl.pos;
    return q;
  };
  auto height = [&](const Vec3& q, int id) {
    const Plane& pl = plane(id);
    return pl.sigma * (q[pl.axis] - pl.pos);
  };
  auto toward = [&](int id) {  // unit vector from the pores towards the plane
    Vec3 e{};
    e[plane(id).axis] = -plane(id).sigma;
    return e;
  };
  g.vertex = mesh.vertex;
  g.volume_gradient.assign(nc, {});
  g.center.assign(nc, Vec3{});
  g.volume.assign(nc, 0.0);
  g.fluid_volume.assign(nc, 0.0);
  g.kind.assign(nc, PoreKind::interior);

  auto position = [&](std::size_t c, std::size_t k) {
    const auto id = static_cast<std::size_t>(mesh.vertex[c][k]);
    return centers[id] + Vec3{mesh.sx[c][k] * lx, 0.0, mesh.sz[c][k] * lz};
  };

  // Wall faces: a pore with m = 1, 2 or 3 perpendicular planes has one face on each (those on
  // the free top are not kept). Counted first so that the parallel loop fills them in pore order.
  std::vector<int> face_ptr(nc + 1, 0);
  for (std::size_t c = 0; c < nc; ++c) {
    int ids[4], m = 0, faces = 0;
    for (const int v : mesh.vertex[c])
      if (v < 0) ids[m++] = v;
    if (m > 0 && m < 4 && perpendicular(std::span<const int>(ids, static_cast<std::size_t>(m)), planes))
      for (int i = 0; i < m; ++i) faces += ids[i] != kTop ? 1 : 0;
    face_ptr[c + 1] = face_ptr[c] + faces;
  }
  g.wall_face.assign(static_cast<std::size_t>(face_ptr[nc]), WallFace{});

  // --- pores ---
#pragma omp parallel for schedule(static) num_threads(nthreads)
  for (long lc = 0; lc < static_cast<long>(nc); ++lc) {
    const auto c = static_cast<std::size_t>(lc);
    const auto& v = mesh.vertex[c];
    int nbot = 0, ntop = 0;
    std::array<Vec3, 4> p{};
    std::array<double, 4> r{};
    std::array<std::size_t, 4> real{};
    std::array<int, 4> wid{};
    std::size_t nreal = 0, m = 0;
    for (std::size_t k = 0; k < 4; ++k) {
      if (v[k] < 0) {
        nbot += v[k] == kBottom ? 1 : 0;
        ntop += v[k] == kTop ? 1 : 0;
        wid[m++] = v[k];
        continue;
      }
      p[k] = position(c, k);
      r[k] = radii[static_cast<std::size_t>(v[k])];
      real[nreal++] = k;
    }
    g.kind[c] = ntop > 0 ? PoreKind::top : (nbot > 0 ? PoreKind::bottom : PoreKind::interior);
    if (nreal == 4) {
      std::array<double, 4> w{};
      for (std::size_t k = 0; k < 4; ++k) w[k] = r[k] * r[k];
      Vec3 cc;
      if (!power_center(p, w, cc)) cc = 0.25 * (p[0] + p[1] + p[2] + p[3]);
      g.center[c] = cc;
      const Vec3 d1 = p[1] - p[0], d2 = p[2] - p[0], d3 = p[3] - p[0];
      const double det = dot(d1, cross(d2, d3));
      const double sgn = det >= 0 ? 1.0 : -1.0;
      g.volume[c] = std::abs(det) / 6.0;
      auto& gr = g.volume_gradient[c];
      gr[1] = (sgn / 6.0) * cross(d2, d3);
      gr[2] = (sgn / 6.0) * cross(d3, d1);
      gr[3] = (sgn / 6.0) * cross(d1, d2);
      gr[0] = -(gr[1] + gr[2] + gr[3]);
      std::array<double, 4> sy{}, sx{}, om{};
      for (std::size_t k = 0; k < 4; ++k) {
        const std::size_t a = (k + 1) % 4, b = (k + 2) % 4, e = (k + 3) % 4;
        solid_angle_terms(p[a] - p[k], p[b] - p[k], p[e] - p[k], sy[k], sx[k]);
      }
      atan2_batch(sy.data(), sx.data(), om.data(), 4);
      double solid = 0;
      for (std::size_t k = 0; k < 4; ++k) solid += 2.0 * om[k] * r[k] * r[k] * r[k] / 3.0;
      g.fluid_volume[c] = g.volume[c] - solid;
    } else if (nreal >= 1 && perpendicular(std::span<const int>(wid.data(), m), planes)) {
      // A pore against m perpendicular planes is the set of points reached from the simplex of
      // its spheres by moving towards each plane along that plane's normal: a prism (m = 1), the
      // ruled block between an edge of two spheres and a box edge (m = 2), or the box between
      // one sphere and a box corner (m = 3). Its faces are the facets of its neighbours; see
      // docs/pfv.md for the formulas.
      std::array<Plane, 3> wp{};
      bool fixed[3] = {false, false, false};
      for (std::size_t i = 0; i < m; ++i) {
        wp[i] = plane(wid[i]);
        fixed[wp[i].axis] = true;
      }
      int fa[2] = {0, 0};
      std::size_t nf = 0;
      for (int a = 0; a < 3; ++a)
        if (!fixed[a] && nf < 2) fa[nf++] = a;
      auto& gr = g.volume_gradient[c];
      WallFace* face = g.wall_face.data() + face_ptr[c];
      auto add_face = [&](int id, double area, std::initializer_list<Vec3> poly) {
        if (id == kTop) return;
        face->pore = static_cast<int>(c);
        face->wall = id;
        face->area = area;
        face->corners = 0;
        for (const Vec3& q : poly) face->poly[static_cast<std::size_t>(face->corners++)] = q;
        ++face;
      };
      if (m == 1) {
        const int u = fa[0], w = fa[1], ax = wp[0].axis;
        const double sg = wp[0].sigma;
        const std::size_t ia = real[0], ib = real[1], ie = real[2];
        const Vec3 &a = p[ia], &b = p[ib], &e = p[ie];
        const double a2 = 0.5 * ((b[u] - a[u]) * (e[w] - a[w]) - (b[w] - a[w]) * (e[u] - a[u]));
        const double sa = a2 >= 0 ? 1.0 : -1.0, area = std::abs(a2);
        const double hbar = (height(a, wid[0]) + height(b, wid[0]) + height(e, wid[0])) / 3.0;
        g.volume[c] = area * hbar;
        const double k = sa * hbar * 0.5;
        gr[ia][u] = k * (b[w] - e[w]);
        gr[ia][w] = k * (e[u] - b[u]);
        gr[ib][u] = k * (e[w] - a[w]);
        gr[ib][w] = k * (a[u] - e[u]);
        gr[ie][u] = k * (a[w] - b[w]);
        gr[ie][w] = k * (b[u] - a[u]);
        gr[ia][ax] = gr[ib][ax] = gr[ie][ax] = sg * area / 3.0;
        add_face(wid[0], area, {project(a, wid[0]), project(b, wid[0]), project(e, wid[0])});
      } else if (m == 2) {
        const int u = fa[0], w1 = wid[0], w2 = wid[1];
        const std::size_t ia = real[0], ib = real[1];
        const Vec3 &a = p[ia], &b = p[ib];
        const double h1a = height(a, w1), h2a = height(a, w2), h1b = height(b, w1), h2b = height(b, w2);
        const double du = b[u] - a[u], len = std::abs(du), su = du >= 0 ? 1.0 : -1.0;
        const double integral = (h1a * h2a + h1b * h2b) / 3.0 + (h1a * h2b + h1b * h2a) / 6.0;
        g.volume[c] = len * integral;
        gr[ia][u] = -su * integral;
        gr[ib][u] = su * integral;
        gr[ia][wp[0].axis] = len * wp[0].sigma * (h2a / 3.0 + h2b / 6.0);
        gr[ia][wp[1].axis] = len * wp[1].sigma * (h1a / 3.0 + h1b / 6.0);
        gr[ib][wp[0].axis] = len * wp[0].sigma * (h2b / 3.0 + h2a / 6.0);
        gr[ib][wp[1].axis] = len * wp[1].sigma * (h1b / 3.0 + h1a / 6.0);
        const Vec3 ac = project(project(a, w1), w2), bc = project(project(b, w1), w2);
        add_face(w1, 0.5 * len * (h2a + h2b), {project(a, w1), project(b, w1), bc, ac});
        add_face(w2, 0.5 * len * (h1a + h1b), {project(a, w2), project(b, w2), bc, ac});
      } else {
        const std::size_t ia = real[0];
        const Vec3& a = p[ia];
        const double h[3] = {height(a, wid[0]), height(a, wid[1]), height(a, wid[2])};
        g.volume[c] = h[0] * h[1] * h[2];
        for (std::size_t i = 0; i < 3; ++i) {
          const std::size_t j = (i + 1) % 3, k = (i + 2) % 3;
          gr[ia][wp[i].axis] = wp[i].sigma * h[j] * h[k];
          const Vec3 ai = project(a, wid[i]);
          add_face(wid[i], h[j] * h[k],
                   {ai, project(ai, wid[j]), project(project(ai, wid[j]), wid[k]), project(ai, wid[k])});
        }
      }
      // solid sectors: the cell's corner at a sphere is the trihedron of its edges to the other
      // spheres and of the directions towards its planes
      double solid = 0;
      for (std::size_t i = 0; i < nreal; ++i) {
        const std::size_t k = real[i];
        std::array<Vec3, 3> e{};
        std::size_t ne = 0;
        for (std::size_t j = 0; j < 4; ++j) {
          if (j == k) continue;
          e[ne++] = v[j] < 0 ? toward(v[j]) : p[j] - p[k];
        }
        solid += solid_angle(e[0], e[1], e[2]) * r[k] * r[k] * r[k] / 3.0;
      }
      g.fluid_volume[c] = g.volume[c] - solid;
      std::array<Vec3, 3> q{};
      std::array<double, 3> wq{};
      for (std::size_t i = 0; i < nreal; ++i) {
        q[i] = p[real[i]];
        wq[i] = r[real[i]] * r[real[i]];
      }
      Vec3 cc;
      if (!power_center_on_planes(std::span<const Vec3>(q.data(), nreal),
                                  std::span<const double>(wq.data(), nreal),
                                  std::span<const Plane>(wp.data(), m), cc)) {
        cc = Vec3{};
        for (std::size_t i = 0; i < nreal; ++i) cc += q[i];
        cc /= static_cast<double>(nreal);
        for (std::size_t i = 0; i < m; ++i) cc[wp[i].axis] = wp[i].pos;
      }
      g.center[c] = cc;
    } else {
      // opposite planes (a column one sphere thick): no volume; centre between the planes
      Vec3 s{};
      for (std::size_t i = 0; i < nreal; ++i) s += p[real[i]];
      if (nreal > 0) s /= static_cast<double>(nreal);
      g.center[c] = Vec3{s.x, 0.5 * top, s.z};
    }
  }

  // --- throats: list once (i < j), skip facets between two p = 0 pores and facets without
  // area (two opposite planes, or three planes) ---
  struct Raw { int c, k, n; };
  std::vector<Raw> raw;
  raw.reserve(nc * 2);
  for (std::size_t c = 0; c < nc; ++c) {
    for (int k = 0; k < 4; ++k) {
      const int n = mesh.neighbor[c][static_cast<std::size_t>(k)];
      if (n <= static_cast<int>(c)) continue;  // also the facets of planes only (n = -1)
      if (g.kind[c] == PoreKind::top && g.kind[static_cast<std::size_t>(n)] == PoreKind::top) continue;
      int ids[3], walls = 0;
      for (int j = 0; j < 4; ++j)
        if (j != k && mesh.vertex[c][static_cast<std::size_t>(j)] < 0)
          ids[walls++] = mesh.vertex[c][static_cast<std::size_t>(j)];
      if (walls > 2) continue;
      if (walls == 2 && !perpendicular(std::span<const int>(ids, 2), planes)) continue;
      raw.push_back({static_cast<int>(c), k, n});
    }
  }
  const std::size_t nt = raw.size();
  g.throat_pore.resize(nt);
  g.throat_sphere.resize(nt);
  g.throat_force.assign(nt, {});
  g.throat_torque.assign(nt, {});
  g.throat_wall_force.assign(nt, {});
  g.throat_wall.assign(nt, {});
  g.conductance.resize(nt);
  g.area.resize(nt);
  g.fluid_area.resize(nt);
  g.hydraulic_radius.resize(nt);
  g.length.resize(nt);
  g.throat_periodic.resize(nt);
  const double mu = params.viscosity;
#pragma omp parallel for schedule(static) num_threads(nthreads)
  for (long lt = 0; lt < static_cast<long>(nt); ++lt) {
    const auto t = static_cast<std::size_t>(lt);
    const auto c = static_cast<std::size_t>(raw[t].c);
    const auto k = static_cast<std::size_t>(raw[t].k);
    const auto n = static_cast<std::size_t>(raw[t].n);
    g.throat_pore[t] = {raw[t].c, raw[t].n};
    const Vec3 cn = g.center[n] + Vec3{mesh.nsx[c][k] * lx, 0.0, mesh.nsz[c][k] * lz};
    g.throat_periodic[t] = (mesh.nsx[c][k] != 0 || mesh.nsz[c][k] != 0) ? 1 : 0;
    // polygon of the facet opposite vertex k: the triangle of three spheres; with one plane the
    // quadrilateral of two spheres and their projections on it; with two perpendicular planes
    // the rectangle of one sphere, its projections on both and on their edge
    std::array<Vec3, 4> pts{};
    std::array<double, 4> rad{};
    std::array<int, 4> ids{-1, -1, -1, -1};
    std::array<std::uint8_t, 4> mask{};
    std::size_t np = 0;
    std::array<std::size_t, 3> rv{};
    std::array<int, 2> wv{};
    std::size_t nr = 0, nw = 0;
    for (std::size_t j = 0; j < 4; ++j) {
      if (j == k) continue;
      if (mesh.vertex[c][j] < 0) wv[nw++] = mesh.vertex[c][j];
      else rv[nr++] = j;
    }
    auto sphere = [&](std::size_t j) {
      return std::pair{position(c, j), radii[static_cast<std::size_t>(mesh.vertex[c][j])]};
    };
    if (nw == 0) {
      for (std::size_t i = 0; i < 3; ++i) {
        std::tie(pts[i], rad[i]) = sphere(rv[i]);
        ids[i] = mesh.vertex[c][rv[i]];
      }
      np = 3;
    } else if (nw == 1) {
      const auto [pa, ra] = sphere(rv[0]);
      const auto [pb, rb] = sphere(rv[1]);
      pts = {pa, pb, project(pb, wv[0]), project(pa, wv[0])};
      rad = {ra, rb, 0.0, 0.0};
      ids = {mesh.vertex[c][rv[0]], mesh.vertex[c][rv[1]], -1, -1};
      mask = {0, 0, plane_bit(wv[0]), plane_bit(wv[0])};
      np = 4;
    } else {
      const auto [pa, ra] = sphere(rv[0]);
      const Vec3 a1 = project(pa, wv[0]), a2 = project(pa, wv[1]);
      pts = {pa, a1, project(a1, wv[1]), a2};
      rad = {ra, 0.0, 0.0, 0.0};
      ids = {mesh.vertex[c][rv[0]], -1, -1, -1};
      mask = {0, plane_bit(wv[0]), static_cast<std::uint8_t>(plane_bit(wv[0]) | plane_bit(wv[1])),
              plane_bit(wv[1])};
      np = 4;
    }
    Vec3 centroid{};
    for (std::size_t i = 0; i < np; ++i) centroid += pts[i];
    centroid /= static_cast<double>(np);
    const int vk = mesh.vertex[c][k];
    // the normal hint points out of cell c: away from its vertex opposite the facet
    const Vec3 hint = vk >= 0 ? centroid - position(c, k) : -toward(vk);
    const ThroatGeometry tg = throat_geometry(std::span<const Vec3>(pts.data(), np),
                                              std::span<const double>(rad.data(), np),
                                              g.center[c], cn, hint,
                                              std::span<const std::uint8_t>(mask.data(), np), &planes);
    double rmean = 0;
    int nsph = 0;
    for (std::size_t i = 0; i < np; ++i)
      if (rad[i] > 0) { rmean += rad[i]; ++nsph; }
    rmean /= std::max(nsph, 1);
    const double len = norm(cn - g.center[c]);
    g.area[t] = tg.area;
    g.fluid_area[t] = tg.fluid_area;
    g.hydraulic_radius[t] = tg.hydraulic_radius;
    g.length[t] = len;
    const double af = std::max(tg.fluid_area, 1e-3 * tg.area);
    const double rh = std::max(tg.hydraulic_radius, 1e-3 * rmean);
    const double l = std::max(len, 0.05 * rmean);
    g.conductance[t] = params.permeability_factor * af * rh * rh / (2.0 * mu * l);
    // force per unit pressure jump: cross-section (pressure) + share of the fluid area (viscous)
    const Vec3 nrm = tg.area > 0 ? tg.area_vector / tg.area : Vec3{};
    double ssum = 0;
    for (std::size_t i = 0; i < np; ++i) ssum += tg.solid_surface[i];
    ssum += tg.wall_surface;
    if (ssum > 0 && tg.wall_surface > 0) {
      std::size_t ws = 0;
      for (int id = kBottom; id >= kWallZ1; --id) {
        const double sw = tg.plane_surface[static_cast<std::size_t>(plane_index(id))];
        if (!(sw > 0) || id == kTop || ws == 2) continue;  // the free top carries no force
        g.throat_wall[t][ws] = static_cast<std::int8_t>(id);
        g.throat_wall_force[t][ws] = (tg.fluid_area * sw / ssum) * nrm;
        ++ws;
      }
    }
    std::size_t slot = 0;
    for (std::size_t i = 0; i < np; ++i) {
      if (ids[i] < 0) continue;
      const double share = ssum > 0 ? tg.solid_surface[i] / ssum : 1.0 / nsph;
      const Vec3 fvisc = (tg.fluid_area * share) * nrm;
      g.throat_sphere[t][slot] = ids[i];
      g.throat_force[t][slot] = tg.cross_section[i] * nrm + fvisc;
      Vec3 lever = centroid - pts[i];
      const double ll = norm(lever);
      lever = ll > 0 ? (rad[i] / ll) * lever : Vec3{};
      g.throat_torque[t][slot] = cross(lever, fvisc);
      ++slot;
    }
    for (; slot < 3; ++slot) g.throat_sphere[t][slot] = -1;
  }
  // clamp extreme conductances around the mean (as YADE's FlowEngine does)
  if (nt > 0) {
    const double mean = std::accumulate(g.conductance.begin(), g.conductance.end(), 0.0) /
                        static_cast<double>(nt);
    const double lo = params.g_min_ratio * mean, hi = params.g_max_ratio * mean;
    for (double& x : g.conductance) {
      if (x < lo) { x = lo; ++g.clamped; }
      else if (x > hi) { x = hi; ++g.clamped; }
    }
  }
  // corners of the pore tetrahedra, for output: sphere copies, and the centre projected on a plane
  g.corner.assign(nc, {});
  for (std::size_t c = 0; c < nc; ++c)
    for (std::size_t k = 0; k < 4; ++k)
      g.corner[c][k] = mesh.vertex[c][k] >= 0 ? position(c, k) : project(g.center[c], mesh.vertex[c][k]);
  return g;
}

}  // namespace fluidize::pfv::detail
