#include "io/vtk.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <type_traits>
#include <unordered_map>
#include <bit>

#include "io/atomic_file.hpp"

namespace fluidize::io {

namespace {

static_assert(std::endian::native == std::endian::little, "the VTK files are written little-endian");

/// The DataArray elements of one file: inline text (ascii) or blocks of the appended section
/// (binary: each block is its byte count as UInt64, then the raw values).
class Arrays {
 public:
  explicit Arrays(VtkFormat f) : format_(f) {}

  /// A Float64 array; non-finite values are refused.
  std::string float64(const std::string& name, int components, const std::vector<double>& v,
                      const char* extra = "") {
    for (double x : v)
      if (!std::isfinite(x)) throw std::runtime_error("VTK array " + name + ": non-finite value");
    std::string head = fmt::format("<DataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"{}\"{}", name,
                                   components, extra);
    if (format_ == VtkFormat::binary) return head + block(v.data(), v.size() * sizeof(double));
    head += " format=\"ascii\">\n";
    for (std::size_t i = 0; i < v.size(); ++i)
      fmt::format_to(std::back_inserter(head), "{:.9g}{}", v[i], (i % 9 == 8) ? '\n' : ' ');
    return head + "\n</DataArray>\n";
  }
  /// An integer array (connectivity, offsets, ids), written as Int32 (checked to fit).
  std::string ints(const std::string& name, const std::vector<std::int64_t>& v, int components = 1) {
    std::string head = fmt::format("<DataArray type=\"Int32\" Name=\"{}\" NumberOfComponents=\"{}\"", name, components);
    if (format_ == VtkFormat::binary) {
      std::vector<std::int32_t> w(v.size());
      for (std::size_t i = 0; i < v.size(); ++i) {
        if (v[i] < INT32_MIN || v[i] > INT32_MAX) throw std::runtime_error("VTK array " + name + ": value beyond Int32");
        w[i] = static_cast<std::int32_t>(v[i]);
      }
      return head + block(w.data(), w.size() * sizeof(std::int32_t));
    }
    head += " format=\"ascii\">\n";
    for (std::size_t i = 0; i < v.size(); ++i)
      fmt::format_to(std::back_inserter(head), "{}{}", v[i], (i % 12 == 11) ? '\n' : ' ');
    return head + "\n</DataArray>\n";
  }
  /// A UInt8 array (cell types).
  std::string uint8(const std::string& name, const std::vector<std::uint8_t>& v) {
    std::string head = fmt::format("<DataArray type=\"UInt8\" Name=\"{}\"", name);
    if (format_ == VtkFormat::binary) return head + block(v.data(), v.size());
    head += " format=\"ascii\">\n";
    for (std::size_t i = 0; i < v.size(); ++i)
      fmt::format_to(std::back_inserter(head), "{}{}", static_cast<int>(v[i]), (i % 24 == 23) ? '\n' : ' ');
    return head + "\n</DataArray>\n";
  }
  /// The VTKFile element's attributes and, after the data set, the appended section.
  [[nodiscard]] std::string file_attributes() const {
    return format_ == VtkFormat::binary ? " byte_order=\"LittleEndian\" header_type=\"UInt64\""
                                        : " byte_order=\"LittleEndian\"";
  }
  [[nodiscard]] std::string appended() const {
    if (format_ != VtkFormat::binary) return {};
    return "<AppendedData encoding=\"raw\">\n_" + data_ + "\n</AppendedData>\n";
  }

 private:
  std::string block(const void* p, std::size_t bytes) {
    const std::string tag = fmt::format(" format=\"appended\" offset=\"{}\"/>\n", data_.size());
    const std::uint64_t n = bytes;
    data_.append(reinterpret_cast<const char*>(&n), sizeof n);
    data_.append(static_cast<const char*>(p), bytes);
    return tag;
  }
  VtkFormat format_;
  std::string data_;
};

std::string field_data(const std::vector<std::pair<std::string, double>>& fields) {
  if (fields.empty()) return {};
  std::string out = "<FieldData>\n";
  for (const auto& [name, v] : fields) {
    if (!std::isfinite(v)) throw std::runtime_error("VTK field " + name + ": non-finite value");
    fmt::format_to(std::back_inserter(out),
                   "<DataArray type=\"Float64\" Name=\"{}\" NumberOfTuples=\"1\" format=\"ascii\">{:.17g}</DataArray>\n",
                   name, v);
  }
  return out + "</FieldData>\n";
}

std::vector<double> flat(const std::vector<Vec3>& points) {
  std::vector<double> xyz;
  xyz.reserve(3 * points.size());
  for (const auto& p : points) xyz.insert(xyz.end(), {p.x, p.y, p.z});
  return xyz;
}

}  // namespace

void write_vtp(const std::filesystem::path& path, const VtkPolyData& d, VtkFormat format) {
  const std::size_t np = d.points.size(), nl = d.lines.size();
  for (const auto& a : d.point_data)
    if (a.values.size() != np * static_cast<std::size_t>(a.components))
      throw std::runtime_error("VTK point array " + a.name + " has the wrong size");
  for (const auto& a : d.line_data)
    if (a.values.size() != nl * static_cast<std::size_t>(a.components))
      throw std::runtime_error("VTK line array " + a.name + " has the wrong size");
  for (const auto& l : d.lines)
    if (l[0] < 0 || l[1] < 0 || static_cast<std::size_t>(l[0]) >= np || static_cast<std::size_t>(l[1]) >= np)
      throw std::runtime_error("VTK line refers to a missing point");

  Arrays arrays(format);
  std::string out;
  out.reserve(64 * (np + nl) + 1024);
  out += "<?xml version=\"1.0\"?>\n";
  out += "<VTKFile type=\"PolyData\" version=\"1.0\"" + arrays.file_attributes() + ">\n<PolyData>\n";
  out += field_data(d.field_data);
  fmt::format_to(std::back_inserter(out),
                 "<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"{}\" "
                 "NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n",
                 np, np, nl);
  out += "<PointData>\n";
  for (const auto& a : d.point_data) out += arrays.float64(a.name, a.components, a.values);
  out += "</PointData>\n<CellData>\n";
  for (const auto& a : d.line_data) {
    // Vertex cells come first in VTK's cell order: pad them with zeros.
    std::vector<double> padded(np * static_cast<std::size_t>(a.components), 0.0);
    padded.insert(padded.end(), a.values.begin(), a.values.end());
    out += arrays.float64(a.name, a.components, padded);
  }
  out += "</CellData>\n<Points>\n";
  out += arrays.float64("Points", 3, flat(d.points));
  std::vector<std::int64_t> conn, offs;
  for (std::size_t i = 0; i < np; ++i) {
    conn.push_back(static_cast<std::int64_t>(i));
    offs.push_back(static_cast<std::int64_t>(i + 1));
  }
  out += "</Points>\n<Verts>\n" + arrays.ints("connectivity", conn) + arrays.ints("offsets", offs);
  conn.clear();
  offs.clear();
  for (std::size_t i = 0; i < nl; ++i) {
    conn.insert(conn.end(), {d.lines[i][0], d.lines[i][1]});
    offs.push_back(static_cast<std::int64_t>(2 * (i + 1)));
  }
  out += "</Verts>\n<Lines>\n" + arrays.ints("connectivity", conn) + arrays.ints("offsets", offs);
  out += "</Lines>\n</Piece>\n</PolyData>\n" + arrays.appended() + "</VTKFile>\n";
  write_text_atomic(path, out);
}

void write_network_vtp(const std::filesystem::path& path, const PoreNetwork& net,
                       const std::vector<std::pair<std::string, double>>& extra, VtkFormat format) {
  VtkPolyData d;
  d.points = net.pore_center;
  VtkArray kind{"kind", 1, {}};
  for (int k : net.pore_kind) kind.values.push_back(k);
  d.point_data = {{"pressure_Pa", 1, net.pore_pressure},
                  {"volume_m3", 1, net.pore_volume},
                  {"fluid_volume_m3", 1, net.pore_fluid_volume},
                  kind};
  VtkArray g{"conductance_m3_per_Pa_s", 1, {}}, q{"flux_m3_per_s", 1, {}};
  for (std::size_t t = 0; t < net.throat_pores.size(); ++t) {
    if (t < net.throat_periodic.size() && net.throat_periodic[t]) continue;  // drawn across the box
    d.lines.push_back({net.throat_pores[t][0], net.throat_pores[t][1]});
    g.values.push_back(net.throat_conductance[t]);
    q.values.push_back(net.throat_flux[t]);
  }
  d.line_data = {g, q};
  d.field_data.emplace_back("top_m", net.top);
  d.field_data.insert(d.field_data.end(), extra.begin(), extra.end());
  write_vtp(path, d, format);
}

void write_pores_vtu(const std::filesystem::path& path, const PoreNetwork& net,
                     const std::vector<std::pair<std::string, double>>& extra, VtkFormat format) {
  const std::size_t nc = net.pore_pressure.size();
  if (net.pore_corner.size() != nc) throw std::runtime_error("VTK pores: the network has no pore corners");
  // shared corners: the same sphere copy gives bitwise the same coordinates
  struct Key {
    std::uint64_t a, b, c;
    bool operator==(const Key&) const = default;
  };
  struct Hash {
    std::size_t operator()(const Key& k) const {
      return static_cast<std::size_t>(k.a * 0x9E3779B97F4A7C15ull ^ (k.b + 0x632BE59BD9B4E019ull) * 31u ^ k.c);
    }
  };
  auto bits = [](double v) {
    std::uint64_t u;
    std::memcpy(&u, &v, sizeof u);
    return u;
  };
  std::unordered_map<Key, std::int64_t, Hash> index;
  index.reserve(2 * nc);
  std::vector<Vec3> points;
  std::vector<std::int64_t> conn, offs, ids;
  conn.reserve(4 * nc);
  for (std::size_t c = 0; c < nc; ++c) {
    for (const Vec3& q : net.pore_corner[c]) {
      const Key k{bits(q.x), bits(q.y), bits(q.z)};
      auto [it, fresh] = index.try_emplace(k, static_cast<std::int64_t>(points.size()));
      if (fresh) points.push_back(q);
      conn.push_back(it->second);
    }
    offs.push_back(static_cast<std::int64_t>(4 * (c + 1)));
    ids.push_back(static_cast<std::int64_t>(c));
  }
  std::vector<double> kind(net.pore_kind.begin(), net.pore_kind.end());
  Arrays arrays(format);
  std::vector<std::pair<std::string, double>> fields{{"top_m", net.top}};
  fields.insert(fields.end(), extra.begin(), extra.end());
  std::string out = "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\"" +
                    arrays.file_attributes() + ">\n<UnstructuredGrid>\n" + field_data(fields);
  fmt::format_to(std::back_inserter(out), "<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n<CellData>\n",
                 points.size(), nc);
  out += arrays.float64("pressure_Pa", 1, net.pore_pressure) + arrays.float64("volume_m3", 1, net.pore_volume) +
         arrays.float64("fluid_volume_m3", 1, net.pore_fluid_volume) + arrays.float64("kind", 1, kind) +
         arrays.ints("pore_id", ids);
  out += "</CellData>\n<Points>\n" + arrays.float64("Points", 3, flat(points)) + "</Points>\n<Cells>\n";
  out += arrays.ints("connectivity", conn) + arrays.ints("offsets", offs) +
         arrays.uint8("types", std::vector<std::uint8_t>(nc, 10));  // 10 = VTK_TETRA
  out += "</Cells>\n</Piece>\n</UnstructuredGrid>\n" + arrays.appended() + "</VTKFile>\n";
  write_text_atomic(path, out);
}

void PvdWriter::add(double time, const std::string& relative_file) {
  entries_.emplace_back(time, relative_file);
  write();
}

void PvdWriter::restore(std::vector<std::pair<double, std::string>> entries) {
  entries_ = std::move(entries);
  if (!entries_.empty()) {
    write();
  } else {  // a collection a killed run started after the checkpoint lists files that are gone
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
}

void PvdWriter::write() const {
  std::string out = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (const auto& [t, f] : entries_)
    out += fmt::format("<DataSet timestep=\"{:.9g}\" part=\"0\" file=\"{}\"/>\n", t, f);
  out += "</Collection>\n</VTKFile>\n";
  write_text_atomic(path_, out);
}

}  // namespace fluidize::io
