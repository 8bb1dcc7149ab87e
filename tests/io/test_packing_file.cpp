#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "io/packing_file.hpp"

using namespace fluidize;
namespace fs = std::filesystem;

namespace {
fs::path temp(const std::string& name) {
  auto d = fs::temp_directory_path() / ("fluidize_io_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}
void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }
std::string message_of(const fs::path& p) {
  try {
    (void)io::read_packing(p);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(PackingFile, RoundTripIsExact) {
  Packing p;
  p.period_x = 0.5312;
  p.period_z = 0.1162;
  p.centers = {{0.1, 0.0083, 0.05}, {0.3 + 1e-13, 0.02, 0.1}};
  p.radii = {0.0083, 0.00812345678901234};
  const auto path = temp("roundtrip.csv");
  io::write_packing(path, p);
  const auto q = io::read_packing(path);
  ASSERT_EQ(q.size(), 2u);
  EXPECT_EQ(q.period_x, p.period_x) << "17 digits give the same double back";
  EXPECT_EQ(q.centers[1].x, p.centers[1].x);
  EXPECT_EQ(q.radii[1], p.radii[1]);
  EXPECT_FALSE(fs::exists(path.string() + ".tmp" + std::to_string(::getpid()))) << "no temporary left";
}

TEST(PackingFile, WalledBoxRoundTrip) {
  Packing p;
  p.period_x = 0.2;
  p.period_z = 0.08;
  p.periodic_x = false;
  p.centers = {{0.1, 0.0083, 0.05}};
  p.radii = {0.0083};
  const auto path = temp("walled.csv");
  io::write_packing(path, p);
  std::ifstream in(path);
  std::string head;
  std::getline(in, head);
  EXPECT_EQ(head, "# fluidize packing v1 period_x=0.20000000000000001 period_z=0.080000000000000002 walls=x")
      << "the walled axes are named in the header";
  auto q = io::read_packing(path);
  EXPECT_FALSE(q.periodic_x) << "walls in x read back";
  EXPECT_TRUE(q.periodic_z) << "z stays periodic";
  p.periodic_z = false;
  io::write_packing(path, p);
  q = io::read_packing(path);
  EXPECT_FALSE(q.periodic_x || q.periodic_z) << "walls=xz read back";
  p.periodic_x = p.periodic_z = true;
  io::write_packing(path, p);
  q = io::read_packing(path);
  EXPECT_TRUE(q.periodic_x && q.periodic_z) << "no walls= token: periodic";
  write(path, "# fluidize packing v1 period_x=1 period_z=1 walls=y\nx,y,z,radius\n0.5,0.5,0.5,0.1\n");
  EXPECT_EQ(message_of(path), path.string() + ": line 1 walls = y: must be x, z or xz (the axes bounded by walls)");
}

TEST(PackingFile, BadInputNamesFileLineAndRule) {
  const auto path = temp("bad.csv");
  write(path, "# fluidize packing v1 period_x=1 period_z=1\nx,y,z,radius\n0.5,0.5,0.5,-1\n");
  EXPECT_EQ(message_of(path), path.string() + ": line 3 radius = -1: must be > 0 m");
  write(path, "# fluidize packing v1 period_x=1 period_z=1\nx,y,z,radius\n1.5,0.5,0.5,0.1\n");
  EXPECT_EQ(message_of(path), path.string() + ": line 3 x = 1.5: must be in [0, period_x=1)");
  write(path, "# fluidize packing v1 period_x=1 period_z=1\nx,y,z,radius\n0.5,0.0995,0.5,0.1\n");
  EXPECT_EQ(message_of(path), "") << "an elastic bottom overlap of 0.5 % of a radius is accepted";
  write(path, "# fluidize packing v1 period_x=1 period_z=1\nx,y,z,radius\n0.5,0.098,0.5,0.1\n");
  EXPECT_NE(message_of(path).find("line 3 y = 0.098: must be >= 0.99 x radius"), std::string::npos)
      << "a sphere sunk by 2 % of its radius is refused";
  write(path, "1 2 3 4\n");
  EXPECT_NE(message_of(path).find("fluidize import"), std::string::npos);
  EXPECT_NE(message_of(temp("missing.csv")).find("must be a readable file"), std::string::npos);
}

TEST(PackingFile, ImportXyzrZUp) {
  const auto path = temp("yade.txt");
  // YADE text export: x y z r, z up.
  write(path, "# x y z r\n0.25 0.75 0.30 0.1\n1.25 -0.25 0.50 0.1\n");
  const auto p = io::read_xyzr_text(path, 'z', 1.0, 1.0, 0.0);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_NEAR(p.centers[0].y, 0.1, 1e-15) << "lowest sphere bottom moved to y = 0";
  EXPECT_NEAR(p.centers[1].y, 0.3, 1e-15) << "vertical offsets kept";
  EXPECT_NEAR(p.centers[1].x, 0.25, 1e-15) << "file x wrapped into [0, period_x)";
  EXPECT_NEAR(p.centers[1].z, 0.75, 1e-15) << "file y becomes z, wrapped into [0, period_z)";
}

TEST(PackingFile, ValidatedOnReading) {
  const auto path = temp("validate.csv");
  const std::string head = "# fluidize packing v1 period_x=1 period_z=1\nx,y,z,radius\n";
  write(path, "\xEF\xBB\xBF" + head + "0.5,0.1,0.5,0.1\n");
  EXPECT_EQ(message_of(path), "") << "a UTF-8 byte order mark before the header is accepted";
  write(path, head + "0.5,0.1,0.5,0.1\n0.5,0.1,0.5,0.1\n");
  EXPECT_EQ(message_of(path), path.string() + ": spheres 1 and 2 = overlap 0.2 m: must overlap by at most 5 % of the "
                                             "smaller radius (0.005000000000000001 m) (a duplicated sphere)");
  write(path, head + "0.5,0.1,0.5,0.1\n0.69,0.1,0.5,0.1\n");
  EXPECT_NE(message_of(path).find("spheres 1 and 2"), std::string::npos) << "an overlap of 10 % of a radius is refused";
  write(path, head + "0.5,0.1,0.5,0.1\n0.699,0.1,0.5,0.1\n");
  EXPECT_EQ(message_of(path), "") << "an overlap of 0.5 % of a radius (a settled layer's) is accepted";
  write(path, head + "0.95,0.1,0.5,0.1\n0.04,0.1,0.5,0.1\n");
  EXPECT_NE(message_of(path).find("spheres 1 and 2"), std::string::npos) << "overlaps across the period are seen";
  write(path, "# fluidize packing v1 period_x=0.3 period_z=1\nx,y,z,radius\n0.1,0.1,0.5,0.1\n");
  EXPECT_NE(message_of(path).find("line 1 period_x = 0.3: must exceed twice the largest diameter"), std::string::npos);
  write(path, head + "0.5,0.1,0.5,0.1\n0.2,5,0.5,0.1\n");
  EXPECT_NE(message_of(path).find("sphere 2 y = 5: floats"), std::string::npos) << "a sphere above an empty slab";
  write(path, head + "0.5,0.1,0.5,0.1\n0.2,0.1,0.5,0.001\n");
  EXPECT_NE(message_of(path).find("sphere 2 radius = 0.001: must be at least 1/10 of the largest"), std::string::npos);
  write(path, head + "0.5," + std::string(1000, '1') + ",0.5,0.1\n");
  const std::string m = message_of(path);
  EXPECT_LT(m.size(), 400u) << "a long value is cut in the message: " << m;
  EXPECT_NE(m.find("(1000 characters)"), std::string::npos) << m;
}
