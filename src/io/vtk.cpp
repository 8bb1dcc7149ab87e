#include "io/vtk.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "io/atomic_file.hpp"

namespace fluidize::io {

namespace {

void append_values(std::string& out, const std::vector<double>& v, const std::string& name) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) throw std::runtime_error("VTK array " + name + ": non-finite value");
    fmt::format_to(std::back_inserter(out), "{:.9g}{}", v[i], (i % 9 == 8) ? '\n' : ' ');
  }
  out += '\n';
}

void append_array(std::string& out, const VtkArray& a) {
  fmt::format_to(std::back_inserter(out),
                 "<DataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"ascii\">\n",
                 a.name, a.components);
  append_values(out, a.values, a.name);
  out += "</DataArray>\n";
}

}  // namespace

void write_vtp(const std::filesystem::path& path, const VtkPolyData& d) {
  const std::size_t np = d.points.size(), nl = d.lines.size();
  for (const auto& a : d.point_data)
    if (a.values.size() != np * static_cast<std::size_t>(a.components))
      throw std::runtime_error("VTK point array " + a.name + " has the wrong size");
  for (const auto& a : d.line_data)
    if (a.values.size() != nl * static_cast<std::size_t>(a.components))
      throw std::runtime_error("VTK line array " + a.name + " has the wrong size");

  std::string out;
  out.reserve(64 * (np + nl) + 1024);
  out += "<?xml version=\"1.0\"?>\n";
  out += "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n";
  if (!d.field_data.empty()) {
    out += "<FieldData>\n";
    for (const auto& [name, v] : d.field_data) {
      if (!std::isfinite(v)) throw std::runtime_error("VTK field " + name + ": non-finite value");
      fmt::format_to(std::back_inserter(out),
                     "<DataArray type=\"Float64\" Name=\"{}\" NumberOfTuples=\"1\" format=\"ascii\">{:.17g}</DataArray>\n",
                     name, v);
    }
    out += "</FieldData>\n";
  }
  fmt::format_to(std::back_inserter(out),
                 "<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"{}\" "
                 "NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n",
                 np, np, nl);
  out += "<PointData>\n";
  for (const auto& a : d.point_data) append_array(out, a);
  out += "</PointData>\n<CellData>\n";
  for (const auto& a : d.line_data) {
    // Vertex cells come first in VTK's cell order: pad them with zeros.
    VtkArray padded{a.name, a.components, std::vector<double>(np * a.components, 0.0)};
    padded.values.insert(padded.values.end(), a.values.begin(), a.values.end());
    append_array(out, padded);
  }
  out += "</CellData>\n<Points>\n";
  std::vector<double> xyz;
  xyz.reserve(3 * np);
  for (const auto& p : d.points) { xyz.push_back(p.x); xyz.push_back(p.y); xyz.push_back(p.z); }
  append_array(out, VtkArray{"Points", 3, std::move(xyz)});
  out += "</Points>\n<Verts>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < np; ++i) fmt::format_to(std::back_inserter(out), "{}\n", i);
  out += "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < np; ++i) fmt::format_to(std::back_inserter(out), "{}\n", i + 1);
  out += "</DataArray>\n</Verts>\n<Lines>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (const auto& l : d.lines) {
    if (l[0] < 0 || l[1] < 0 || static_cast<std::size_t>(l[0]) >= np || static_cast<std::size_t>(l[1]) >= np)
      throw std::runtime_error("VTK line refers to a missing point");
    fmt::format_to(std::back_inserter(out), "{} {}\n", l[0], l[1]);
  }
  out += "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < nl; ++i) fmt::format_to(std::back_inserter(out), "{}\n", 2 * (i + 1));
  out += "</DataArray>\n</Lines>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  write_text_atomic(path, out);
}

void write_network_vtp(const std::filesystem::path& path, const PoreNetwork& net,
                       const std::vector<std::pair<std::string, double>>& extra) {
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
  write_vtp(path, d);
}

void PvdWriter::add(double time, const std::string& relative_file) {
  entries_.emplace_back(time, relative_file);
  std::string out = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (const auto& [t, f] : entries_)
    out += fmt::format("<DataSet timestep=\"{:.9g}\" part=\"0\" file=\"{}\"/>\n", t, f);
  out += "</Collection>\n</VTKFile>\n";
  write_text_atomic(path_, out);
}

}  // namespace fluidize::io
