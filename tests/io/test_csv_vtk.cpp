#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "io/csv.hpp"
#include "io/vtk.hpp"

using namespace fluidize;
namespace fs = std::filesystem;

namespace {
fs::path temp(const std::string& name) {
  auto d = fs::temp_directory_path() / ("fluidize_io_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}
std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

TEST(Csv, HeaderRowsAndAtomicity) {
  const auto path = temp("t.csv");
  fs::remove(path);
  io::CsvWriter w(path, {"a", "b"});
  w.row({1.0, 0.1});
  EXPECT_FALSE(fs::exists(path)) << "nothing visible before close";
  EXPECT_THROW(w.row({1.0, std::numeric_limits<double>::quiet_NaN()}), std::runtime_error)
      << "NaN refused";
  w.close();
  EXPECT_EQ(slurp(path), "a,b\n1,0.10000000000000001\n");
}

TEST(Vtk, PolyDataLayout) {
  io::VtkPolyData d;
  d.points = {{0, 0, 0}, {1, 0, 0}};
  d.lines = {{0, 1}};
  d.point_data.push_back({"radius", 1, {0.5, 0.25}});
  d.line_data.push_back({"conductance", 1, {3.0}});
  const auto path = temp("t.vtp");
  io::write_vtp(path, d);
  const auto s = slurp(path);
  EXPECT_NE(s.find("NumberOfPoints=\"2\" NumberOfVerts=\"2\" NumberOfLines=\"1\""), std::string::npos);
  EXPECT_NE(s.find("Name=\"conductance\""), std::string::npos);
  EXPECT_NE(s.find("<AppendedData encoding=\"raw\">"), std::string::npos) << "binary appended by default";
  // the first appended block is the radius array: UInt64 byte count, then the doubles as written
  const std::size_t at = s.find("<AppendedData encoding=\"raw\">\n_") + 31;
  std::uint64_t bytes = 0;
  double r0 = 0.0, r1 = 0.0;
  std::memcpy(&bytes, s.data() + at, 8);
  std::memcpy(&r0, s.data() + at + 8, 8);
  std::memcpy(&r1, s.data() + at + 16, 8);
  EXPECT_EQ(bytes, 16u) << "block size of two Float64";
  EXPECT_EQ(r0, 0.5) << "raw values exact";
  EXPECT_EQ(r1, 0.25);
  io::write_vtp(path, d, io::VtkFormat::ascii);
  const auto a = slurp(path);
  EXPECT_EQ(a.find("AppendedData"), std::string::npos);
  EXPECT_NE(a.find("Name=\"radius\" NumberOfComponents=\"1\" format=\"ascii\">\n0.5 0.25"), std::string::npos) << a;
  d.point_data[0].values.pop_back();
  EXPECT_THROW(io::write_vtp(path, d), std::runtime_error) << "size mismatch refused";
}

TEST(Vtk, PoresAsTetrahedraShareCorners) {
  PoreNetwork net;
  // two tetrahedra on a common face (corners 1, 2, 3): 5 distinct points
  const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0, 1, 0}, e{0, 0, 1}, f{1, 1, 1};
  net.pore_corner = {{a, b, c, e}, {b, c, e, f}};
  net.pore_center = {{0.2, 0.2, 0.2}, {0.6, 0.6, 0.6}};
  net.pore_pressure = {10.0, 20.0};
  net.pore_volume = {1.0 / 6, 1.0 / 3};
  net.pore_fluid_volume = {0.1, 0.2};
  net.pore_kind = {0, 1};
  const auto path = temp("t.vtu");
  io::write_pores_vtu(path, net, {{"time", 1.5}}, io::VtkFormat::ascii);
  const auto s = slurp(path);
  EXPECT_NE(s.find("NumberOfPoints=\"5\" NumberOfCells=\"2\""), std::string::npos) << "shared corners are one point";
  EXPECT_NE(s.find("Name=\"pressure_Pa\" NumberOfComponents=\"1\" format=\"ascii\">\n10 20"), std::string::npos) << s;
  EXPECT_NE(s.find("Name=\"connectivity\" NumberOfComponents=\"1\" format=\"ascii\">\n0 1 2 3 1 2 3 4"), std::string::npos) << s;
  EXPECT_NE(s.find("Name=\"types\" format=\"ascii\">\n10 10"), std::string::npos) << "VTK_TETRA = 10";
  net.pore_corner.pop_back();
  EXPECT_THROW(io::write_pores_vtu(path, net), std::runtime_error) << "corners missing";
}
