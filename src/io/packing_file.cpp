#include "io/packing_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace fluidize::io {

namespace {

constexpr double kMaxBottomOverlap = 0.01;  // fraction of the radius

double parse_number(const std::string& file, int line, const std::string& what,
                    std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r'))
    text.remove_suffix(1);
  double v = 0.0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || ptr != text.data() + text.size() || !std::isfinite(v))
    throw bad_input(file, fmt::format("line {} {}", line, what), std::string(text),
                    "must be a finite number");
  return v;
}

double header_value(const std::string& file, const std::string& header, const std::string& key) {
  const auto pos = header.find(key + "=");
  if (pos == std::string::npos)
    throw bad_input(file, "line 1 " + key, "(missing)",
                    "the first line must be '# fluidize packing v1 period_x=<l> period_z=<s>'");
  const auto start = pos + key.size() + 1;
  const auto end = header.find_first_of(" \t\r", start);
  const double v = parse_number(file, 1, key, std::string_view(header).substr(start, end - start));
  if (!(v > 0)) throw bad_input(file, "line 1 " + key, fmt::format("{}", v), "must be > 0 m");
  return v;
}

}  // namespace

Packing read_packing(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path);
  if (!in) throw bad_input(file, "packing", file, "must be a readable file");
  std::string line;
  if (!std::getline(in, line) || line.rfind("# fluidize packing v1", 0) != 0)
    throw bad_input(file, "line 1", line.substr(0, 60),
                    "must be '# fluidize packing v1 period_x=<l> period_z=<s>' (for an 'x y z r' "
                    "file, use 'fluidize import')");
  Packing p;
  p.period_x = header_value(file, line, "period_x");
  p.period_z = header_value(file, line, "period_z");
  if (const auto w = line.find(" walls="); w != std::string::npos) {
    const auto start = w + 7;
    const auto end = line.find_first_of(" \t\r", start);
    const std::string axes = line.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (axes != "x" && axes != "z" && axes != "xz")
      throw bad_input(file, "line 1 walls", axes, "must be x, z or xz (the axes bounded by walls)");
    p.periodic_x = axes.find('x') == std::string::npos;
    p.periodic_z = axes.find('z') == std::string::npos;
  }
  int lineno = 1;
  bool have_columns = false;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#' || line == "\r") continue;
    if (!have_columns) {
      std::string l = line;
      l.erase(std::remove(l.begin(), l.end(), '\r'), l.end());
      if (l != "x,y,z,radius")
        throw bad_input(file, fmt::format("line {}", lineno), l, "must be the header 'x,y,z,radius'");
      have_columns = true;
      continue;
    }
    std::string_view v(line);
    double vals[4];
    const char* names[4] = {"x", "y", "z", "radius"};
    for (int k = 0; k < 4; ++k) {
      const auto comma = v.find(',');
      if (k < 3 && comma == std::string_view::npos)
        throw bad_input(file, fmt::format("line {}", lineno), line, "must have 4 comma-separated values x,y,z,radius");
      vals[k] = parse_number(file, lineno, names[k], v.substr(0, k < 3 ? comma : v.size()));
      if (k < 3) v.remove_prefix(comma + 1);
    }
    if (!(vals[3] > 0))
      throw bad_input(file, fmt::format("line {} radius", lineno), fmt::format("{}", vals[3]), "must be > 0 m");
    if (vals[0] < 0 || vals[0] >= p.period_x)
      throw bad_input(file, fmt::format("line {} x", lineno), fmt::format("{}", vals[0]),
                      fmt::format("must be in [0, period_x={})", p.period_x));
    if (vals[2] < 0 || vals[2] >= p.period_z)
      throw bad_input(file, fmt::format("line {} z", lineno), fmt::format("{}", vals[2]),
                      fmt::format("must be in [0, period_z={})", p.period_z));
    // A settled layer presses on the bottom: its elastic overlap (a fraction of a percent of a
    // radius) is accepted; a sphere sunk deeper is a defect of the file.
    if (vals[1] < (1.0 - kMaxBottomOverlap) * vals[3])
      throw bad_input(file, fmt::format("line {} y", lineno), fmt::format("{}", vals[1]),
                      fmt::format("must be >= {} x radius ({}): spheres rest on the bottom y = 0 "
                                  "with an overlap of at most {} % of their radius",
                                  1.0 - kMaxBottomOverlap, vals[3], 100 * kMaxBottomOverlap));
    p.centers.push_back({vals[0], vals[1], vals[2]});
    p.radii.push_back(vals[3]);
  }
  if (!have_columns || p.centers.empty())
    throw bad_input(file, "spheres", "0", "the file must hold at least one sphere row");
  return p;
}

void write_packing(const std::filesystem::path& path, const Packing& p) {
  AtomicFile f(path);
  auto& o = f.stream();
  const std::string walls = std::string(p.periodic_x ? "" : "x") + (p.periodic_z ? "" : "z");
  o << fmt::format("# fluidize packing v1 period_x={:.17g} period_z={:.17g}{}\n", p.period_x,
                   p.period_z, walls.empty() ? "" : " walls=" + walls);
  o << "x,y,z,radius\n";
  std::string buf;
  for (std::size_t i = 0; i < p.size(); ++i) {
    buf.clear();
    fmt::format_to(std::back_inserter(buf), "{:.17g},{:.17g},{:.17g},{:.17g}\n", p.centers[i].x,
                   p.centers[i].y, p.centers[i].z, p.radii[i]);
    o << buf;
  }
  f.commit();
}

void write_xyzr_text(const std::filesystem::path& path, const Packing& p) {
  AtomicFile f(path);
  auto& o = f.stream();
  std::string buf;
  for (std::size_t i = 0; i < p.size(); ++i) {  // z up: file (x, y, z) = fluidize (x, z, y)
    buf.clear();
    fmt::format_to(std::back_inserter(buf), "{:.17g} {:.17g} {:.17g} {:.17g}\n", p.centers[i].x, p.centers[i].z,
                   p.centers[i].y, p.radii[i]);
    o << buf;
  }
  f.commit();
}

Packing read_xyzr_text(const std::filesystem::path& path, char up_axis, double period_x,
                       double period_z, double bottom_gap) {
  const std::string file = path.string();
  if (up_axis != 'x' && up_axis != 'y' && up_axis != 'z')
    throw bad_input("option", "--up", std::string(1, up_axis), "must be x, y or z");
  std::ifstream in(path);
  if (!in) throw bad_input(file, "packing", file, "must be a readable file");
  const int up = up_axis - 'x';
  const int hx = (up + 1) % 3, hz = (up + 2) % 3;
  Packing p;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ss(line);
    std::string tok[4];
    double v[4];
    for (int k = 0; k < 4; ++k) {
      if (!(ss >> tok[k]))
        throw bad_input(file, fmt::format("line {}", lineno), line, "must hold 4 numbers 'x y z r'");
      v[k] = parse_number(file, lineno, k < 3 ? std::string(1, char('x' + k)) : "r", tok[k]);
    }
    if (!(v[3] > 0))
      throw bad_input(file, fmt::format("line {} r", lineno), tok[3], "must be > 0 m");
    p.centers.push_back({v[hx], v[up], v[hz]});
    p.radii.push_back(v[3]);
  }
  if (p.centers.empty()) throw bad_input(file, "spheres", "0", "the file must hold at least one sphere");
  double xmin = 1e300, xmax = -1e300, zmin = 1e300, zmax = -1e300, ybot = 1e300, rsum = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    xmin = std::min(xmin, p.centers[i].x); xmax = std::max(xmax, p.centers[i].x);
    zmin = std::min(zmin, p.centers[i].z); zmax = std::max(zmax, p.centers[i].z);
    ybot = std::min(ybot, p.centers[i].y - p.radii[i]);
    rsum += p.radii[i];
  }
  const double dmean = 2.0 * rsum / static_cast<double>(p.size());
  p.period_x = period_x > 0 ? period_x : (xmax - xmin) + dmean;
  p.period_z = period_z > 0 ? period_z : (zmax - zmin) + dmean;
  const double x0 = period_x > 0 ? 0.0 : xmin - 0.5 * dmean;
  const double z0 = period_z > 0 ? 0.0 : zmin - 0.5 * dmean;
  for (auto& c : p.centers) {
    c.y += bottom_gap - ybot;
    c.x = c.x - x0; c.x -= p.period_x * std::floor(c.x / p.period_x);
    c.z = c.z - z0; c.z -= p.period_z * std::floor(c.z / p.period_z);
    if (c.x >= p.period_x) c.x = 0.0;
    if (c.z >= p.period_z) c.z = 0.0;
  }
  return p;
}

}  // namespace fluidize::io
