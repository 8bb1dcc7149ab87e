// Per-pore and per-throat geometry of the PFV model (Chareyre et al. 2012, section 3):
// pore volumes minus sphere sectors, prisms at the walls, throat fluid areas, hydraulic radii,
// lengths between weighted circumcentres, conductances and the force vectors per unit pressure
// jump. Written from the papers' definitions; see docs/pfv.md for the formulas.
#include "pfv/geometry.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/constants.hpp"

namespace fluidize::pfv::detail {

double solid_angle(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double la = norm(a), lb = norm(b), lc = norm(c);
  const double num = std::abs(dot(a, cross(b, c)));
  const double den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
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

namespace {

double angle_between(const Vec3& a, const Vec3& b) {
  return std::atan2(norm(cross(a, b)), dot(a, b));
}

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

double aperture_area(const std::array<Vec3, 3>& tri, const Injection& inj, double lx, double lz) {
  std::vector<P2> poly = {P2{tri[0].x, tri[0].z}, P2{tri[1].x, tri[1].z}, P2{tri[2].x, tri[2].z}};
  if (inj.shape == Aperture::none) return 0.0;
  if (inj.shape == Aperture::uniform) return area2(poly);
  double total = 0.0;
  if (inj.shape == Aperture::band) {
    const double h = 0.5 * std::min(inj.width, lx);
    for (int m = -2; m <= 2; ++m) {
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
  for (int mx = -1; mx <= 1; ++mx) {
    for (int mz = -1; mz <= 1; ++mz) {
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
                               const Vec3& c1, const Vec3& c2, const Vec3& normal_hint) {
  ThroatGeometry g;
  const std::size_t n = pts.size();
  Vec3 s{};
  for (std::size_t i = 1; i + 1 < n; ++i) s += 0.5 * cross(pts[i] - pts[0], pts[i + 1] - pts[0]);
  if (dot(s, normal_hint) < 0) s = -s;
  g.area_vector = s;
  g.area = norm(s);
  double cross_sum = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (!(rad[k] > 0)) continue;
    const Vec3& prev = pts[(k + n - 1) % n];
    const Vec3& next = pts[(k + 1) % n];
    g.cross_section[k] = 0.5 * rad[k] * rad[k] * angle_between(prev - pts[k], next - pts[k]);
    cross_sum += g.cross_section[k];
  }
  g.fluid_area = g.area - cross_sum;
  // throat region: the two pyramids with the facet as base and the pore centres as apexes
  double vol = 0, vsolid = 0, ssolid = 0;
  for (const Vec3& apex : {c1, c2}) {
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const std::array<std::size_t, 3> t = {0, i, i + 1};
      vol += std::abs(dot(pts[t[1]] - pts[t[0]], cross(pts[t[2]] - pts[t[0]], apex - pts[t[0]]))) / 6.0;
      for (std::size_t a = 0; a < 3; ++a) {
        const std::size_t k = t[a];
        if (!(rad[k] > 0)) continue;
        const Vec3& p = pts[k];
        const double om = solid_angle(pts[t[(a + 1) % 3]] - p, pts[t[(a + 2) % 3]] - p, apex - p);
        g.solid_surface[k] += om * rad[k] * rad[k];
        vsolid += om * rad[k] * rad[k] * rad[k] / 3.0;
      }
    }
  }
  // wall surface: faces (q_a, q_b, apex) of the pyramids lying in the wall plane, i.e. a polygon
  // edge between two projection points and an apex on the same plane (a wall pore's centre)
  for (const Vec3& apex : {c1, c2}) {
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t j = (i + 1) % n;
      if (rad[i] > 0 || rad[j] > 0) continue;
      const double tol = 1e-9 * (std::abs(pts[i].y) + norm(pts[j] - pts[i]));
      if (std::abs(apex.y - pts[i].y) > tol || std::abs(apex.y - pts[j].y) > tol) continue;
      g.wall_surface += 0.5 * norm(cross(pts[j] - pts[i], apex - pts[i]));
    }
  }
  for (double x : g.solid_surface) ssolid += x;
  ssolid += g.wall_surface;
  g.fluid_volume = vol - vsolid;
  g.hydraulic_radius = ssolid > 0 ? g.fluid_volume / ssolid : 0.0;
  return g;
}

Geometry build_geometry(const Mesh& mesh, std::span<const Vec3> centers,
                        std::span<const double> radii, double lx, double lz, double top,
                        const FlowParams& params) {
  Geometry g;
  const std::size_t nc = mesh.size();
  const int nthreads = params.threads > 0 ? params.threads : omp_get_max_threads();
  g.vertex = mesh.vertex;
  g.volume_gradient.assign(nc, {});
  g.center.assign(nc, Vec3{});
  g.volume.assign(nc, 0.0);
  g.fluid_volume.assign(nc, 0.0);
  g.kind.assign(nc, PoreKind::interior);
  g.bottom_triangle.assign(nc, {});
  g.bottom_area.assign(nc, 0.0);

  auto position = [&](std::size_t c, std::size_t k) {
    const auto id = static_cast<std::size_t>(mesh.vertex[c][k]);
    return centers[id] + Vec3{mesh.sx[c][k] * lx, 0.0, mesh.sz[c][k] * lz};
  };

  // --- pores ---
#pragma omp parallel for schedule(static) num_threads(nthreads)
  for (long lc = 0; lc < static_cast<long>(nc); ++lc) {
    const auto c = static_cast<std::size_t>(lc);
    const auto& v = mesh.vertex[c];
    int nbot = 0, ntop = 0;
    std::array<Vec3, 4> p{};
    std::array<double, 4> r{};
    std::array<std::size_t, 4> real{};
    std::size_t nreal = 0;
    for (std::size_t k = 0; k < 4; ++k) {
      if (v[k] == kBottom) { ++nbot; continue; }
      if (v[k] == kTop) { ++ntop; continue; }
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
      double solid = 0;
      for (std::size_t k = 0; k < 4; ++k) {
        const std::size_t a = (k + 1) % 4, b = (k + 2) % 4, e = (k + 3) % 4;
        solid += solid_angle(p[a] - p[k], p[b] - p[k], p[e] - p[k]) * r[k] * r[k] * r[k] / 3.0;
      }
      g.fluid_volume[c] = g.volume[c] - solid;
    } else if (nreal == 3) {
      // prism between the three spheres' triangle and the wall plane
      const double yw = nbot > 0 ? 0.0 : top;
      const double sigma = nbot > 0 ? 1.0 : -1.0;  // dh/dy
      const Vec3 &a = p[real[0]], &b = p[real[1]], &e = p[real[2]];
      const double a2 = 0.5 * ((b.x - a.x) * (e.z - a.z) - (b.z - a.z) * (e.x - a.x));
      const double sa = a2 >= 0 ? 1.0 : -1.0;
      const double ha = sigma * (a.y - yw), hb = sigma * (b.y - yw), he = sigma * (e.y - yw);
      const double hbar = (ha + hb + he) / 3.0;
      g.volume[c] = std::abs(a2) * hbar;
      auto& gr = g.volume_gradient[c];
      const double ay = std::abs(a2) * sigma / 3.0;
      gr[real[0]] = Vec3{sa * hbar * 0.5 * (b.z - e.z), ay, sa * hbar * 0.5 * (e.x - b.x)};
      gr[real[1]] = Vec3{sa * hbar * 0.5 * (e.z - a.z), ay, sa * hbar * 0.5 * (a.x - e.x)};
      gr[real[2]] = Vec3{sa * hbar * 0.5 * (a.z - b.z), ay, sa * hbar * 0.5 * (b.x - a.x)};
      const Vec3 down{0.0, -sigma, 0.0};
      double solid = 0;
      for (std::size_t i = 0; i < 3; ++i) {
        const std::size_t k = real[i], k1 = real[(i + 1) % 3], k2 = real[(i + 2) % 3];
        solid += solid_angle(p[k1] - p[k], p[k2] - p[k], down) * r[k] * r[k] * r[k] / 3.0;
      }
      g.fluid_volume[c] = g.volume[c] - solid;
      Vec3 cc;
      if (!power_center_on_plane({a, b, e}, {r[real[0]] * r[real[0]], r[real[1]] * r[real[1]],
                                             r[real[2]] * r[real[2]]}, yw, cc))
        cc = Vec3{(a.x + b.x + e.x) / 3.0, yw, (a.z + b.z + e.z) / 3.0};
      g.center[c] = cc;
      if (nbot > 0) {
        g.bottom_triangle[c] = {Vec3{a.x, 0, a.z}, Vec3{b.x, 0, b.z}, Vec3{e.x, 0, e.z}};
        g.bottom_area[c] = std::abs(a2);
      }
    } else {
      // two walls (a one-sphere-thick column): no volume; centre between the planes
      Vec3 s{};
      for (std::size_t i = 0; i < nreal; ++i) s += p[real[i]];
      if (nreal > 0) s /= static_cast<double>(nreal);
      g.center[c] = Vec3{s.x, 0.5 * top, s.z};
    }
  }

  // --- throats: list once (i < j), skip facets between two p = 0 pores ---
  struct Raw { int c, k, n; };
  std::vector<Raw> raw;
  raw.reserve(nc * 2);
  for (std::size_t c = 0; c < nc; ++c) {
    for (int k = 0; k < 4; ++k) {
      const int n = mesh.neighbor[c][static_cast<std::size_t>(k)];
      if (n <= static_cast<int>(c)) continue;
      if (g.kind[c] == PoreKind::top && g.kind[static_cast<std::size_t>(n)] == PoreKind::top) continue;
      int walls = 0;
      for (int j = 0; j < 4; ++j)
        if (j != k && mesh.vertex[c][static_cast<std::size_t>(j)] < 0) ++walls;
      if (walls > 1) continue;  // facet with two wall vertices: no area
      raw.push_back({static_cast<int>(c), k, n});
    }
  }
  const std::size_t nt = raw.size();
  g.throat_pore.resize(nt);
  g.throat_sphere.resize(nt);
  g.throat_force.assign(nt, {});
  g.throat_torque.assign(nt, {});
  g.throat_wall_force.assign(nt, Vec3{});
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
    // polygon of the facet opposite vertex k
    std::array<Vec3, 4> pts{};
    std::array<double, 4> rad{};
    std::array<int, 4> ids{-1, -1, -1, -1};
    std::size_t np = 0;
    int wall = 0;
    std::array<std::size_t, 3> fv{};
    std::size_t nf = 0;
    for (std::size_t j = 0; j < 4; ++j)
      if (j != k) fv[nf++] = j;
    for (std::size_t j : fv)
      if (mesh.vertex[c][j] < 0) wall = mesh.vertex[c][j];
    Vec3 hint;
    const int vk = mesh.vertex[c][k];
    if (wall == 0) {
      for (std::size_t j : fv) {
        pts[np] = position(c, j);
        rad[np] = radii[static_cast<std::size_t>(mesh.vertex[c][j])];
        ids[np] = mesh.vertex[c][j];
        ++np;
      }
    } else {
      const double yw = wall == kBottom ? 0.0 : top;
      std::array<std::size_t, 2> rv{};
      std::size_t nr = 0;
      for (std::size_t j : fv)
        if (mesh.vertex[c][j] >= 0) rv[nr++] = j;
      const Vec3 pa = position(c, rv[0]), pb = position(c, rv[1]);
      pts = {pa, pb, Vec3{pb.x, yw, pb.z}, Vec3{pa.x, yw, pa.z}};
      rad = {radii[static_cast<std::size_t>(mesh.vertex[c][rv[0]])],
             radii[static_cast<std::size_t>(mesh.vertex[c][rv[1]])], 0.0, 0.0};
      ids = {mesh.vertex[c][rv[0]], mesh.vertex[c][rv[1]], -1, -1};
      np = 4;
    }
    Vec3 centroid{};
    for (std::size_t i = 0; i < np; ++i) centroid += pts[i];
    centroid /= static_cast<double>(np);
    if (vk >= 0) {
      hint = centroid - position(c, k);
    } else {
      hint = Vec3{0.0, vk == kBottom ? 1.0 : -1.0, 0.0};  // away from the opposite wall
    }
    const ThroatGeometry tg = throat_geometry(std::span<const Vec3>(pts.data(), np),
                                              std::span<const double>(rad.data(), np),
                                              g.center[c], cn, hint);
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
    if (ssum > 0) g.throat_wall_force[t] = (tg.fluid_area * tg.wall_surface / ssum) * nrm;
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
  return g;
}

}  // namespace fluidize::pfv::detail
