#include <gtest/gtest.h>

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
  d.point_data[0].values.pop_back();
  EXPECT_THROW(io::write_vtp(path, d), std::runtime_error) << "size mismatch refused";
}
