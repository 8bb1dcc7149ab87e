// Tests of the pfv module with lateral walls (non-periodic x and/or z): the pores against one,
// two and three box planes (sides, box edges, box corners) tile the box, their volume gradients
// are the derivatives of their volumes, every solve conserves mass (no flux through a wall), and
// the fluid forces on the spheres and on every wall balance.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "core/constants.hpp"
#include "core/rng.hpp"
#include "pfv/flow.hpp"
#include "pfv/geometry.hpp"
#include "pfv/mesh.hpp"
#include "tests/pfv/packings.hpp"

namespace fluidize::pfv {
namespace {

constexpr double kD = 0.0166;

struct BoxCase {
  const char* name;
  bool walled_x, walled_z;
};
constexpr BoxCase kCases[] = {{"walls in x", true, false}, {"walls in z", false, true},
                              {"walls in x and z", true, true}};

Packing walled(const BoxCase& bc, std::uint64_t seed = 7) {
  return testing::fcc_walled_packing(5, 4, 3, kD, 1.06, 0.01, seed, bc.walled_x, bc.walled_z);
}

FlowBox box_of(const Packing& p, const BoxCase& bc) {
  FlowBox b{p.period_x, p.period_z, 0.0};
  b.periodic_x = !bc.walled_x;
  b.periodic_z = !bc.walled_z;
  return b;
}

double sphere_volume(const Packing& p) {
  double v = 0;
  for (double r : p.radii) v += 4.0 / 3.0 * kPi * r * r * r;
  return v;
}

TEST(PfvWalls, PowerCentreOnPlanes) {
  const std::array<Vec3, 3> p = {Vec3{0.1, 0.3, 0.2}, Vec3{0.5, 0.35, 0.1}, Vec3{0.3, 0.4, 0.6}};
  const std::array<double, 3> w = {0.01, 0.02, 0.015};
  const std::array<detail::Plane, 2> edge = {detail::Plane{1, 0.0, 1.0}, detail::Plane{0, 0.0, 1.0}};
  Vec3 c;
  ASSERT_TRUE(detail::power_center_on_planes(std::span<const Vec3>(p.data(), 2),
                                             std::span<const double>(w.data(), 2), edge, c))
      << "two points on a box edge";
  EXPECT_EQ(c.x, 0.0) << "on the plane x = 0";
  EXPECT_EQ(c.y, 0.0) << "on the plane y = 0";
  EXPECT_NEAR(norm2(c - p[0]) - w[0], norm2(c - p[1]) - w[1], 1e-14) << "equal power on the edge";
  const std::array<detail::Plane, 1> side = {detail::Plane{0, 0.0, 1.0}};
  ASSERT_TRUE(detail::power_center_on_planes(p, w, side, c)) << "three points on a side";
  EXPECT_EQ(c.x, 0.0) << "on the plane x = 0";
  EXPECT_NEAR(norm2(c - p[0]) - w[0], norm2(c - p[1]) - w[1], 1e-14) << "equal power 0-1";
  EXPECT_NEAR(norm2(c - p[0]) - w[0], norm2(c - p[2]) - w[2], 1e-14) << "equal power 0-2";
  Vec3 q;
  ASSERT_TRUE(detail::power_center_on_plane({p[0], p[1], p[2]}, w, 0.0, q)) << "bottom plane";
  const std::array<detail::Plane, 1> bottom = {detail::Plane{1, 0.0, 1.0}};
  ASSERT_TRUE(detail::power_center_on_planes(p, w, bottom, c)) << "bottom plane, general form";
  EXPECT_NEAR(norm(c - q), 0.0, 1e-14) << "the general form agrees with power_center_on_plane";
}

TEST(PfvWalls, TriangulationValidAndVolumesPartitionTheBox) {
  for (const BoxCase& bc : kCases) {
    const Packing p = walled(bc);
    FlowSolver flow(FlowParams{});
    flow.remesh(p.centers, p.radii, box_of(p, bc));
    EXPECT_TRUE(flow.triangulation_valid()) << bc.name << ": CGAL Regular_triangulation_3::is_valid()";
    const double box = p.period_x * p.period_z * flow.top();
    EXPECT_NEAR(flow.total_volume(), box, 1e-9 * box) << bc.name << ": pores tile l * s * H";
    EXPECT_NEAR(flow.porosity(), 1.0 - sphere_volume(p) / box, 1e-9)
        << bc.name << ": fluid volume (pores minus sphere sectors) = box - sphere volume";
  }
}

// The pore kinds of a walled mesh, by the planes among their vertices, and the volume gradient
// of each against a central difference of its volume with the combinatorics held fixed.
TEST(PfvWalls, EveryWallPoreTypeHasTheGradientOfItsVolume) {
  const BoxCase bc = kCases[2];
  const Packing p = walled(bc, 9);
  double dmax = 0;
  for (double r : p.radii) dmax = std::max(dmax, 2 * r);
  double top = 0;
  for (std::size_t i = 0; i < p.size(); ++i) top = std::max(top, p.centers[i].y + p.radii[i]);
  detail::Triangulator tri;
  const detail::Mesh mesh = tri.build(p.centers, p.radii, p.period_x, p.period_z, false, false, top, 2.5 * dmax);
  ASSERT_TRUE(tri.is_valid()) << "CGAL is_valid()";
  const FlowParams fp;
  const detail::Geometry g0 = detail::build_geometry(mesh, p.centers, p.radii, p.period_x, p.period_z, top, fp);
  // count pores by the number of planes (0..3) and whether the top is one of them
  int count[4][2] = {};
  for (std::size_t c = 0; c < g0.pores(); ++c) {
    int m = 0, t = 0;
    for (int v : mesh.vertex[c]) {
      m += v < 0;
      t += v == detail::kTop;
    }
    ++count[std::min(m, 3)][t > 0 ? 1 : 0];
  }
  for (int m = 1; m <= 3; ++m) {
    EXPECT_GT(count[m][0], 0) << "pores against " << m << " planes at the bottom or the sides";
    EXPECT_GT(count[m][1], 0) << "pores against " << m << " planes including the free top";
  }
  const double eps = 1e-7 * kD;
  double worst = 0.0, scale = 0.0;
  for (std::size_t s = 0; s < p.size(); s += 7) {
    for (int axis = 0; axis < 3; ++axis) {
      std::vector<Vec3> plus(p.centers), minus(p.centers);
      plus[s][axis] += eps;
      minus[s][axis] -= eps;
      const auto gp = detail::build_geometry(mesh, plus, p.radii, p.period_x, p.period_z, top, fp);
      const auto gm = detail::build_geometry(mesh, minus, p.radii, p.period_x, p.period_z, top, fp);
      for (std::size_t c = 0; c < g0.pores(); ++c) {
        double grad = 0.0;
        for (std::size_t k = 0; k < 4; ++k)
          if (mesh.vertex[c][k] == static_cast<int>(s)) grad += g0.volume_gradient[c][k][axis];
        const double fd = (gp.volume[c] - gm.volume[c]) / (2 * eps);
        worst = std::max(worst, std::abs(fd - grad));
        scale = std::max(scale, std::abs(grad));
      }
    }
  }
  EXPECT_GT(scale, 0.0) << "some gradient checked";
  EXPECT_LT(worst, 1e-6 * scale) << "dV/dx_k = central difference of V (prisms, box edges, corners)";
}

TEST(PfvWalls, MassBalanceWithMovingSpheresAndNoFluxThroughTheWalls) {
  for (const BoxCase& bc : kCases) {
    const Packing p = walled(bc);
    FlowSolver flow(FlowParams{});
    flow.remesh(p.centers, p.radii, box_of(p, bc));
    const double q = 2e-5;
    flow.set_injection({Aperture::disc, 0.5 * p.period_x, 0.5 * p.period_z, 0.3 * std::min(p.period_x, p.period_z), q});
    Rng rng(3);
    std::vector<Vec3> v(p.size());
    for (auto& x : v) x = Vec3{rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3)};
    flow.set_velocities(v);
    flow.solve();
    const MassBalance b = flow.mass_balance();
    EXPECT_NEAR(b.injected, q, 1e-18) << bc.name << ": injected flux = Q";
    EXPECT_NEAR(b.injected, b.outflow_top + b.volume_rate, 1e-10 * q)
        << bc.name << ": mass balance: sum Q = top outflow + sum dV/dt (nothing leaves by a wall)";
    EXPECT_LT(b.max_residual, 1e-10 * q) << bc.name << ": continuity residual of every pore";
    // the box is fixed: the rates of all pores (free and p = 0) sum to zero
    flow.set_injection({Aperture::none, 0, 0, 0, 0});
    flow.solve();
    const MassBalance b0 = flow.mass_balance();
    EXPECT_NEAR(b0.outflow_top + b0.volume_rate, 0.0, 1e-9 * q)
        << bc.name << ": no injection: top outflow balances the volume change";
  }
}

TEST(PfvWalls, UniformFluxCoversTheWholeBottom) {
  // the bottom faces of the prisms, box-edge and box-corner pores tile the bottom: a uniform
  // injection of Q puts Q into the bed, and a disc wider than the box gets the same share
  for (const BoxCase& bc : kCases) {
    const Packing p = walled(bc);
    FlowSolver flow(FlowParams{});
    flow.remesh(p.centers, p.radii, box_of(p, bc));
    flow.set_injection({Aperture::uniform, 0, 0, 0, 1e-5});
    flow.solve();
    const double p_uniform = flow.inlet_pressure();
    EXPECT_NEAR(flow.mass_balance().injected, 1e-5, 1e-18) << bc.name << ": uniform injection";
    // a disc centred in the box, covering it all (images only along periodic axes)
    const double big = 4 * std::max(p.period_x, p.period_z);
    flow.set_injection({Aperture::disc, 0.5 * p.period_x, 0.5 * p.period_z, big, 1e-5});
    flow.solve();
    EXPECT_NEAR(flow.inlet_pressure(), p_uniform, 1e-9 * p_uniform)
        << bc.name << ": a disc covering the whole bottom = uniform injection";
  }
}

TEST(PfvWalls, MomentumBalanceOfSpheresAndWalls) {
  for (const BoxCase& bc : kCases) {
    const Packing p = walled(bc);
    FlowSolver flow(FlowParams{});
    flow.remesh(p.centers, p.radii, box_of(p, bc));
    const double area = p.period_x * p.period_z;
    flow.set_injection({Aperture::disc, 0.4 * p.period_x, 0.5 * p.period_z, 0.4 * p.period_z, 1e-3 * area});
    flow.solve();
    flow.compute_forces();
    Vec3 spheres{};
    for (const Vec3& f : flow.forces()) spheres += f;
    Vec3 walls{};
    for (Wall w : {Wall::bottom, Wall::x0, Wall::x1, Wall::z0, Wall::z1}) walls += flow.wall_force(w);
    const double scale = std::abs(flow.bottom_wall_force().y);
    ASSERT_GT(scale, 0.0) << bc.name << ": the bottom is pushed";
    // the pressure and the viscous shares of every throat act on its spheres and walls in
    // proportions that sum to its area: the spheres and the walls receive no net force
    for (int a = 0; a < 3; ++a)
      EXPECT_NEAR(spheres[a] + walls[a], 0.0, 1e-9 * scale)
          << bc.name << ": sum of fluid forces on spheres and walls, component " << a;
    // pressure pushes each lateral wall outwards
    if (bc.walled_x) {
      EXPECT_LT(flow.wall_force(Wall::x0).x, 0.0) << bc.name << ": wall x = 0 pushed towards -x";
      EXPECT_GT(flow.wall_force(Wall::x1).x, 0.0) << bc.name << ": wall x = l pushed towards +x";
    } else {
      EXPECT_EQ(norm(flow.wall_force(Wall::x0)), 0.0) << bc.name << ": no wall on a periodic axis";
    }
    if (bc.walled_z) {
      EXPECT_LT(flow.wall_force(Wall::z0).z, 0.0) << bc.name << ": wall z = 0 pushed towards -z";
      EXPECT_GT(flow.wall_force(Wall::z1).z, 0.0) << bc.name << ": wall z = s pushed towards +z";
    } else {
      EXPECT_EQ(norm(flow.wall_force(Wall::z1)), 0.0) << bc.name << ": no wall on a periodic axis";
    }
  }
}

TEST(PfvWalls, UniformFlowPressesTheBedUpAndTheWallsFeelTheDrag) {
  // uniform flux q through the walled box: the spheres and the lateral walls' viscous shares carry
  // the pressure drop over the section, sum F_y(spheres) + F_y(lateral walls) = integral of p on
  // the bottom
  const BoxCase bc = kCases[2];
  const Packing p = walled(bc);
  FlowSolver flow(FlowParams{});
  flow.remesh(p.centers, p.radii, box_of(p, bc));
  const double area = p.period_x * p.period_z;
  flow.set_injection({Aperture::uniform, 0, 0, 0, 1e-3 * area});
  flow.solve();
  flow.compute_forces();
  double fy = 0;
  for (const Vec3& f : flow.forces()) fy += f.y;
  double lateral = 0;
  for (Wall w : {Wall::x0, Wall::x1, Wall::z0, Wall::z1}) lateral += flow.wall_force(w).y;
  const Vec3 bottom = flow.bottom_wall_force();
  EXPECT_NEAR(fy + lateral + bottom.y, 0.0, 1e-9 * std::abs(bottom.y))
      << "vertical balance: spheres + lateral walls' drag = bottom pressure";
  EXPECT_GT(lateral, 0.0) << "the upward flow drags the lateral walls upwards";
  EXPECT_LT(lateral, 0.2 * fy) << "the walls take a small share of the drag (5 x 4 x 3 cells)";
}

TEST(PfvWalls, BadSphereOutsideTheWallsIsRejected) {
  const BoxCase bc = kCases[0];
  Packing p = walled(bc);
  p.centers[3].x = p.period_x + 1e-3;
  FlowSolver flow(FlowParams{});
  EXPECT_THROW(flow.remesh(p.centers, p.radii, box_of(p, bc)), std::invalid_argument)
      << "a centre beyond a wall is an error, not wrapped";
}

}  // namespace
}  // namespace fluidize::pfv
