// Level-end snapshots: exact round trip, atomic write, and every bad file named.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.hpp"
#include "io/snapshot.hpp"

using namespace fluidize;
namespace fs = std::filesystem;

namespace {

fs::path temp(const std::string& name) {
  auto d = fs::temp_directory_path() / ("fluidize_snapshot_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

io::Snapshot sample() {
  io::Snapshot s;
  s.level = 7;
  s.direction = -1;
  s.time_s = 1.25;
  s.q_star = 1.16e-3;
  s.p_star = 1.05;
  s.period_x = 0.53;
  s.period_z = 0.116;
  s.top = 0.31;
  s.height = 0.305;
  s.sigma0 = 2900.0;
  s.diameter = 0.0166;
  s.shape = "band";
  s.width = 0.053;
  s.x0 = 0.265;
  s.region_width = 0.053;
  for (int i = 0; i < 5; ++i) {
    s.position.push_back({0.1 * i, 0.01 + 0.02 * i, 0.05});
    s.radius.push_back(0.008 + 1e-5 * i);
    s.velocity.push_back({1e-3 * i, -2e-3, 0.0});
    s.mean_velocity.push_back({0.0, 1e-4 * i, 0.0});
    s.mean_speed.push_back(3e-3 * i);
    s.mean_moment_diag.push_back({1e-3 * i, 2e-3, 0.0});
    s.mean_moment_off.push_back({0.0, -1e-4 * i, 0.0});
    s.fluid_force.push_back({0.0, 0.01 * i, 0.0});
  }
  s.contact_i = {0, 1, 3};
  s.contact_j = {1, -1, 4};
  for (int k = 0; k < 3; ++k) {
    s.contact_force.push_back({0.1, -0.5 * k, 1.0 / 3.0});
    s.contact_branch.push_back({0.0, 0.016, 0.0});
    s.contact_point.push_back({0.1 * k, 0.02, 0.05});
  }
  for (int k = 0; k < 4; ++k) {
    s.pore_center.push_back({0.01 * k, 0.02, 0.03});
    s.pore_volume.push_back(1e-7 * (k + 1));
    s.pore_pressure.push_back(100.0 / (k + 1));
    s.pore_kind.push_back(k % 3);
  }
  return s;
}

}  // namespace

TEST(Snapshot, RoundTripIsExact) {
  const auto path = temp("a.snap");
  const io::Snapshot s = sample();
  io::write_snapshot(path, s);
  const io::Snapshot r = io::read_snapshot(path);
  EXPECT_EQ(r.level, 7) << "level";
  EXPECT_EQ(r.direction, -1) << "direction";
  EXPECT_EQ(r.shape, "band") << "inlet shape";
  EXPECT_EQ(r.q_star, s.q_star) << "doubles are stored bit for bit";
  EXPECT_EQ(r.region_width, s.region_width) << "region width";
  ASSERT_EQ(r.spheres(), 5u) << "spheres";
  ASSERT_EQ(r.contacts(), 3u) << "contacts";
  ASSERT_EQ(r.pores(), 4u) << "pores";
  EXPECT_EQ(r.contact_force[2].z, 1.0 / 3.0) << "vector arrays bit for bit";
  EXPECT_EQ(r.contact_j[1], -1) << "wall code";
  EXPECT_EQ(r.pore_kind[2], 2) << "int arrays";
  EXPECT_EQ(r.radius[4], s.radius[4]) << "scalar arrays";
  EXPECT_EQ(r.mean_speed[3], s.mean_speed[3]) << "mean speed";
  EXPECT_EQ(r.mean_moment_off[4].y, s.mean_moment_off[4].y) << "mean stress moment";
  for (const auto& e : fs::directory_iterator(path.parent_path()))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << "no temporary left: " << e.path();
}

TEST(Snapshot, InconsistentOrNonFiniteIsNotWritten) {
  const auto path = temp("b.snap");
  fs::remove(path);
  io::Snapshot s = sample();
  s.contact_j.pop_back();
  EXPECT_THROW(io::write_snapshot(path, s), std::runtime_error) << "contact arrays of different sizes";
  s = sample();
  s.pore_pressure[1] = std::nan("");
  EXPECT_THROW(io::write_snapshot(path, s), std::runtime_error) << "a NaN pressure";
  EXPECT_FALSE(fs::exists(path)) << "nothing written";
}

TEST(Snapshot, BadFilesAreNamed) {
  const auto path = temp("c.snap");
  {
    std::ofstream out(path);
    out << "x,y,z,radius\n";
  }
  try {
    (void)io::read_snapshot(path);
    FAIL() << "a CSV is not a snapshot";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string() + ": magic"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)io::read_snapshot(temp("missing.snap")), InputError) << "missing file";
  // truncate a valid file inside its data block
  io::write_snapshot(path, sample());
  const auto size = fs::file_size(path);
  fs::resize_file(path, size - 40);
  try {
    (void)io::read_snapshot(path);
    FAIL() << "a truncated snapshot";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
}
