// The coupling interfaces (models.hpp) over the public APIs of the dem module (dem::System) and
// of the pfv module (pfv::FlowSolver). Nothing here reaches into either module's internals.
#pragma once

#include <exception>
#include <memory>
#include <thread>
#include <vector>

#include "coupling/models.hpp"
#include "dem/system.hpp"
#include "pfv/flow.hpp"

namespace fluidize::coupling {

class DemGranular final : public GranularModel {
 public:
  DemGranular(const Packing& packing, const dem::SystemConfig& config);
  [[nodiscard]] std::size_t size() const override { return sys_.size(); }
  [[nodiscard]] double time_step() const override { return sys_.dt(); }
  [[nodiscard]] double period_x() const override { return sys_.period_x(); }
  [[nodiscard]] double period_z() const override { return sys_.period_z(); }
  [[nodiscard]] bool periodic_x() const override { return periodic_x_; }
  [[nodiscard]] bool periodic_z() const override { return periodic_z_; }
  [[nodiscard]] std::span<const Vec3> positions() const override { return sys_.positions(); }
  [[nodiscard]] std::span<const Vec3> velocities() const override { return sys_.velocities(); }
  [[nodiscard]] std::span<const double> radii() const override { return sys_.radii(); }
  [[nodiscard]] std::span<const Vec3> spins() const override { return sys_.angular_velocities(); }
  void set_external(std::span<const Vec3> force, std::span<const Vec3> torque) override;
  void step() override { sys_.step(); }
  [[nodiscard]] double kinetic_energy() const override { return sys_.kinetic_energy(); }
  void save_state(ByteWriter& w) const override { sys_.save_state(w); }
  void load_state(ByteReader& r) override { sys_.load_state(r); }
  [[nodiscard]] dem::System& system() { return sys_; }
  [[nodiscard]] const dem::System& system() const { return sys_; }

 private:
  dem::System sys_;
  bool periodic_x_, periodic_z_;
};

class PfvFlow final : public FlowModel {
 public:
  /// `inlet` gives the shape, centre and width; its flux is replaced by set_injection(). `box`
  /// gives the periods or wall distances and which axes are walled; its top is ignored (the
  /// free top follows the packing at each remesh).
  PfvFlow(const pfv::FlowParams& params, const pfv::Injection& inlet, const pfv::FlowBox& box);
  ~PfvFlow() override;  ///< waits for a mesh still in build (and drops it)
  PfvFlow(const PfvFlow&) = delete;
  PfvFlow& operator=(const PfvFlow&) = delete;
  void remesh(std::span<const Vec3> positions, std::span<const double> radii) override;
  /// Builds the next mesh on a std::thread of its own (pfv::FlowSolver::build on a copy of the
  /// spheres, its geometry on one OpenMP thread: the loop keeps the others) while this object
  /// goes on solving on the current mesh; finish_remesh joins it and commits the mesh. An error
  /// of the build is thrown by finish_remesh.
  void start_remesh(std::span<const Vec3> positions, std::span<const double> radii) override;
  void finish_remesh(std::span<const Vec3> positions, std::span<const double> radii) override;
  void set_injection(double Q) override;
  double solve(std::span<const Vec3> positions, std::span<const Vec3> velocities) override;
  void forces(std::vector<Vec3>& force, std::vector<Vec3>& torque) override;
  [[nodiscard]] double mass_residual() const override;
  [[nodiscard]] std::size_t cells() const override { return flow_.pores(); }
  void write_network_vtk(const std::filesystem::path& network_vtp, const std::filesystem::path& pores_vtu,
                         bool ascii) const override;
  void save_state(ByteWriter& w) const override;
  void load_state(ByteReader& r, std::span<const Vec3> positions_at_remesh, std::span<const double> radii) override;
  [[nodiscard]] pfv::FlowSolver& solver() { return flow_; }
  [[nodiscard]] const pfv::FlowSolver& solver() const { return flow_; }
  /// Times the ghost band had to be widened at a remesh, and the band now used (pfv's policy).
  [[nodiscard]] int ghost_widenings() const { return flow_.ghost_widenings(); }
  [[nodiscard]] double ghost_band() const { return flow_.ghost_band(); }
  /// CPU seconds of the remeshes so far by phase, and how many kept the last ordering.
  struct RemeshSplit {
    double triangulate_cpu_s = 0.0, geometry_cpu_s = 0.0, factorize_cpu_s = 0.0, analyse_cpu_s = 0.0;
    long remeshes = 0, orderings_reused = 0;
  };
  [[nodiscard]] const RemeshSplit& remesh_split() const { return split_; }

 private:
  pfv::FlowSolver flow_;
  void count_remesh(const pfv::FlowTimings& t);
  void join_build();
  RemeshSplit split_;
  std::thread worker_;           // the build in progress, if any
  pfv::FlowMesh built_;          // its result
  std::exception_ptr failed_;    // or its error
  std::vector<Vec3> build_positions_;
  std::vector<double> build_radii_;
  pfv::Injection inlet_;
  pfv::FlowBox box_;
};

}  // namespace fluidize::coupling
