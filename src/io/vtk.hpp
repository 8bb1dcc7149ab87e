// VTK XML output for ParaView and Python (vtk's XMLPolyDataReader / XMLUnstructuredGridReader):
// `.vtp` PolyData for particles and pore networks, `.vtu` UnstructuredGrid for the pores as
// tetrahedra, `.pvd` collections for time series. Arrays are Float64 (ids and connectivity
// Int32), written as raw binary in the file's appended section by default (little-endian, UInt64
// block sizes; exact, and 0.74-0.77 of the ASCII size for the 1000-sphere pore network of
// tests/outputs) or as ASCII text on request (9 significant digits). Every point of a .vtp is also a vertex cell so ParaView shows it without
// a filter. Written atomically.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/pore_network.hpp"
#include "core/vec3.hpp"

namespace fluidize::io {

/// Encoding of the data arrays (the scenario keys output.vtk_format, deposit.vtk_format).
enum class VtkFormat { binary, ascii };

struct VtkArray {
  std::string name;
  int components = 1;          ///< 1 scalar, 3 vector
  std::vector<double> values;  ///< size = components * count
};

struct VtkPolyData {
  std::vector<Vec3> points;
  std::vector<std::array<long, 2>> lines;  ///< optional segments between points (throats)
  std::vector<VtkArray> point_data;        ///< one value (tuple) per point
  std::vector<VtkArray> line_data;         ///< one value per line; written as cell data
  std::vector<std::pair<std::string, double>> field_data;  ///< e.g. {"time", t}
};

/// Writes `data` to `path`. Throws std::runtime_error on a non-finite value or a size mismatch.
/// Cells are the vertices (one per point) followed by the lines; the cell data of vertex cells is
/// 0 for line arrays, so a line array has one value per line in the second block.
void write_vtp(const std::filesystem::path& path, const VtkPolyData& data,
               VtkFormat format = VtkFormat::binary);

/// The pore network as a `.vtp` (every program that writes one uses this): points = pore
/// centres with `pressure_Pa`, `volume_m3`, `fluid_volume_m3`, `kind` (0 interior, 1 bottom,
/// 2 top); lines = throats (those drawn across a period are left out) with
/// `conductance_m3_per_Pa_s` and `flux_m3_per_s`; field data `top_m` and the `extra` values
/// (e.g. {"time", t}).
void write_network_vtp(const std::filesystem::path& path, const PoreNetwork& network,
                       const std::vector<std::pair<std::string, double>>& extra = {},
                       VtkFormat format = VtkFormat::binary);

/// The pores as tetrahedra, a `.vtu` to slice and contour in ParaView (as YADE's saveVtk): one
/// VTK_TETRA cell per pore on its four corners (PoreNetwork::pore_corner; shared corners are one
/// point), cell data `pressure_Pa`, `volume_m3`, `fluid_volume_m3`, `kind`, `pore_id`; field
/// data `top_m` and `extra`. Throws std::runtime_error when the network has no corners.
void write_pores_vtu(const std::filesystem::path& path, const PoreNetwork& network,
                     const std::vector<std::pair<std::string, double>>& extra = {},
                     VtkFormat format = VtkFormat::binary);

/// A `.pvd` collection: a list of (time, file relative to the .pvd) rewritten on each add.
class PvdWriter {
 public:
  explicit PvdWriter(std::filesystem::path path) : path_(std::move(path)) {}
  void add(double time, const std::string& relative_file);  ///< rewrites the .pvd atomically
  /// The entries so far, and putting them back (a resumed run); restore() rewrites the file,
  /// or removes it when there is no entry.
  [[nodiscard]] const std::vector<std::pair<double, std::string>>& entries() const { return entries_; }
  void restore(std::vector<std::pair<double, std::string>> entries);

 private:
  void write() const;
  std::filesystem::path path_;
  std::vector<std::pair<double, std::string>> entries_;
};

}  // namespace fluidize::io
