#include "io/packing_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace fluidize::io {

namespace {

constexpr double kMaxBottomOverlap = 0.01;  // fraction of the radius

/// Strips a UTF-8 byte order mark (editors on Windows write one) from the first line.
void strip_bom(std::string& line) {
  if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
}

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
  if (!(v > 0)) throw bad_input(file, "line 1 " + key, format_number(v), "must be > 0 m");
  return v;
}

}  // namespace

Packing read_packing(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path);
  if (!in) throw bad_input(file, "packing", file, "must be a readable file");
  std::string line;
  const bool got = static_cast<bool>(std::getline(in, line));
  strip_bom(line);
  if (!got || line.rfind("# fluidize packing v1", 0) != 0)
    throw bad_input(file, "line 1", line.substr(0, 60),
                    "must be '# fluidize packing v1 period_x=<l> period_z=<s>' (for a YADE 'x y z r' "
                    "file, convert it with 'fluidize import FILE --period-x L --period-z S --out packing.csv')");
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
      throw bad_input(file, fmt::format("line {} radius", lineno), format_number(vals[3]), "must be > 0 m");
    if (vals[0] < 0 || vals[0] >= p.period_x)
      throw bad_input(file, fmt::format("line {} x", lineno), format_number(vals[0]),
                      fmt::format("must be in [0, period_x={})", format_number(p.period_x)));
    if (vals[2] < 0 || vals[2] >= p.period_z)
      throw bad_input(file, fmt::format("line {} z", lineno), format_number(vals[2]),
                      fmt::format("must be in [0, period_z={})", format_number(p.period_z)));
    // A settled layer presses on the bottom: its elastic overlap (a fraction of a percent of a
    // radius) is accepted; a sphere sunk deeper is a defect of the file.
    if (vals[1] < (1.0 - kMaxBottomOverlap) * vals[3])
      throw bad_input(file, fmt::format("line {} y", lineno), format_number(vals[1]),
                      fmt::format("must be >= {} x radius ({}): spheres rest on the bottom y = 0 "
                                  "with an overlap of at most {} % of their radius",
                                  1.0 - kMaxBottomOverlap, vals[3], 100 * kMaxBottomOverlap));
    p.centers.push_back({vals[0], vals[1], vals[2]});
    p.radii.push_back(vals[3]);
  }
  if (!have_columns || p.centers.empty())
    throw bad_input(file, "spheres", "0", "the file must hold at least one sphere row");
  validate_packing(p, file);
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
    if (lineno == 1) strip_bom(line);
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
  validate_packing(p, file);
  return p;
}

void validate_packing(const Packing& p, const std::string& file) {
  const std::size_t n = p.size();
  if (n == 0) throw bad_input(file, "spheres", "0", "the file must hold at least one sphere");
  double rmin = 1e300, rmax = 0.0, rsum = 0.0;
  std::size_t imin = 0, imax = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = p.radii[i];
    const Vec3 c = p.centers[i];
    if (!std::isfinite(r) || !std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(c.z))
      throw bad_input(file, fmt::format("sphere {}", i + 1), "nan/inf", "must have finite coordinates and radius");
    if (!(r >= kMinRadius && r <= kMaxRadius))
      throw bad_input(file, fmt::format("sphere {} radius", i + 1), format_number(r),
                      fmt::format("must be in [{}, {}] m", format_number(kMinRadius), format_number(kMaxRadius)));
    if (r < rmin) { rmin = r; imin = i; }
    if (r > rmax) { rmax = r; imax = i; }
    rsum += r;
  }
  if (rmax > kMaxRadiusRatio * rmin)
    throw bad_input(file, fmt::format("sphere {} radius", imin + 1), format_number(rmin),
                    fmt::format("must be at least 1/{} of the largest radius {} m (sphere {}): the time step is "
                                "set by the smallest sphere and the neighbour cells by the largest",
                                format_number(kMaxRadiusRatio), format_number(rmax), imax + 1));
  const double D = 2.0 * rsum / static_cast<double>(n);
  for (const auto& [key, period] : {std::pair{"period_x", p.period_x}, std::pair{"period_z", p.period_z}}) {
    if (!(period > 2.0 * 2.0 * rmax) || !std::isfinite(period))
      throw bad_input(file, std::string("line 1 ") + key, format_number(period),
                      fmt::format("must exceed twice the largest diameter, {} m", format_number(4.0 * rmax)));
    if (period > kMaxSizeInDiameters * D)
      throw bad_input(file, std::string("line 1 ") + key, format_number(period),
                      fmt::format("must be at most {} mean diameters ({} m)", format_number(kMaxSizeInDiameters),
                                  format_number(kMaxSizeInDiameters * D)));
  }
  // the layer: no sphere above 1000 diameters, no empty slab thicker than 10 diameters under a sphere
  std::vector<std::pair<double, double>> spans(n);  // (bottom, top) of each sphere
  for (std::size_t i = 0; i < n; ++i) {
    spans[i] = {p.centers[i].y - p.radii[i], p.centers[i].y + p.radii[i]};
    if (spans[i].second > kMaxSizeInDiameters * D)
      throw bad_input(file, fmt::format("sphere {} y", i + 1), format_number(p.centers[i].y),
                      fmt::format("must be at most {} mean diameters ({} m) above the bottom",
                                  format_number(kMaxSizeInDiameters), format_number(kMaxSizeInDiameters * D)));
  }
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return spans[a].first < spans[b].first; });
  double reach = spans[order[0]].second;
  for (std::size_t k = 1; k < n; ++k) {
    const auto [bot, top] = spans[order[k]];
    if (bot - reach > kMaxGapInDiameters * D)
      throw bad_input(file, fmt::format("sphere {} y", order[k] + 1), format_number(p.centers[order[k]].y),
                      fmt::format("floats {} m above the spheres below it: a layer has no empty slab thicker "
                                  "than {} mean diameters ({} m)",
                                  format_number(bot - reach), format_number(kMaxGapInDiameters),
                                  format_number(kMaxGapInDiameters * D)));
    reach = std::max(reach, top);
  }
  // overlaps between spheres, on a hash grid of cells one largest diameter wide
  const double cell = 2.0 * rmax;
  auto wrap = [](double d, double period, bool periodic) {
    return periodic ? d - period * std::floor(d / period + 0.5) : d;
  };
  const long nx = std::max(1L, static_cast<long>(p.period_x / cell));
  const long nz = std::max(1L, static_cast<long>(p.period_z / cell));
  auto key_of = [&](long cx, long cy, long cz) { return (cy * nz + cz) * nx + cx; };
  std::unordered_map<long, std::vector<std::size_t>> grid;
  // cell indices clamped as doubles before the cast: a centre far outside the period (x = -5.6e43,
  // found by bench/fuzz) would otherwise be a float-to-integer overflow
  auto index_of = [](double u, double hi) { return static_cast<long>(std::clamp(std::floor(u), 0.0, hi)); };
  auto cx_of = [&](double x) { return index_of(x / p.period_x * static_cast<double>(nx), static_cast<double>(nx - 1)); };
  auto cz_of = [&](double z) { return index_of(z / p.period_z * static_cast<double>(nz), static_cast<double>(nz - 1)); };
  auto cy_of = [&](double y) { return index_of(y / cell, kMaxSizeInDiameters * D / cell + 1.0); };
  for (std::size_t i = 0; i < n; ++i)
    grid[key_of(cx_of(p.centers[i].x), cy_of(p.centers[i].y), cz_of(p.centers[i].z))].push_back(i);
  for (std::size_t i = 0; i < n; ++i) {
    const long cx = cx_of(p.centers[i].x), cy = cy_of(p.centers[i].y), cz = cz_of(p.centers[i].z);
    for (long dy = -1; dy <= 1; ++dy)
      for (long dz = -1; dz <= 1; ++dz)
        for (long dx = -1; dx <= 1; ++dx) {
          if (cy + dy < 0) continue;
          const long xx = (cx + dx + nx) % nx, zz = (cz + dz + nz) % nz;
          if ((nx < 3 && dx != 0 && xx == cx) || (nz < 3 && dz != 0 && zz == cz)) continue;  // a cell seen twice
          const auto it = grid.find(key_of(xx, cy + dy, zz));
          if (it == grid.end()) continue;
          for (std::size_t j : it->second) {
            if (j <= i) continue;
            const double ddx = wrap(p.centers[j].x - p.centers[i].x, p.period_x, p.periodic_x);
            const double ddz = wrap(p.centers[j].z - p.centers[i].z, p.period_z, p.periodic_z);
            const double ddy = p.centers[j].y - p.centers[i].y;
            const double dist = std::sqrt(ddx * ddx + ddy * ddy + ddz * ddz);
            const double overlap = p.radii[i] + p.radii[j] - dist;
            const double rs = std::min(p.radii[i], p.radii[j]);
            if (overlap > kMaxOverlap * rs)
              throw bad_input(file, fmt::format("spheres {} and {}", i + 1, j + 1),
                              fmt::format("overlap {} m", format_number(overlap)),
                              fmt::format("must overlap by at most {} % of the smaller radius ({} m){}",
                                          format_number(100 * kMaxOverlap), format_number(kMaxOverlap * rs),
                                          dist < 1e-12 * rs ? " (a duplicated sphere)" : ""));
          }
        }
  }
}

}  // namespace fluidize::io
