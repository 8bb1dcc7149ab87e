// What the coupled time loop needs from the particle engine and from the flow solver, as two
// small interfaces. The loop (coupling/loop.hpp) only talks to these; the adapters in
// coupling/adapters.hpp implement them over the public APIs of the dem and pfv modules, and the
// tests implement them with closed-form stand-ins. Calls are per step or per remesh, never per
// particle, so the virtual dispatch costs nothing measurable.
#pragma once

#include <cstddef>
#include <filesystem>
#include <span>
#include <vector>

#include "core/vec3.hpp"

namespace fluidize {
class ByteWriter;
class ByteReader;
}  // namespace fluidize

namespace fluidize::coupling {

/// The particle side: spheres in the box periodic in x and z (or walled on either axis), bottom at
/// y = 0, gravity on the buoyant weight (the fluid solves the excess pressure).
class GranularModel {
 public:
  virtual ~GranularModel() = default;
  [[nodiscard]] virtual std::size_t size() const = 0;
  [[nodiscard]] virtual double time_step() const = 0;               ///< dt [s]
  [[nodiscard]] virtual double period_x() const = 0;                ///< l [m]
  [[nodiscard]] virtual double period_z() const = 0;                ///< s [m]
  /// false: walls at x = 0 and x = l instead of a period (positions are not wrapped)
  [[nodiscard]] virtual bool periodic_x() const { return true; }
  [[nodiscard]] virtual bool periodic_z() const { return true; }  ///< the same along z
  [[nodiscard]] virtual std::span<const Vec3> positions() const = 0;   ///< centres, wrapped [m]
  [[nodiscard]] virtual std::span<const Vec3> velocities() const = 0;  ///< [m/s]
  [[nodiscard]] virtual std::span<const double> radii() const = 0;     ///< [m]
  /// Angular velocities [rad/s] (empty: the model has none to report).
  [[nodiscard]] virtual std::span<const Vec3> spins() const { return {}; }
  /// Sets the external force and torque applied to every particle until the next call.
  virtual void set_external(std::span<const Vec3> force, std::span<const Vec3> torque) = 0;
  /// Advances one time step.
  virtual void step() = 0;
  /// Translational + rotational kinetic energy [J].
  [[nodiscard]] virtual double kinetic_energy() const = 0;
  /// Checkpoints: the whole dynamic state, so that a model built the same way that loads it
  /// steps on bit for bit. Default: std::logic_error (a model without checkpoints).
  virtual void save_state(ByteWriter& w) const;
  virtual void load_state(ByteReader& r);
};

/// The fluid side: the pore network of the current positions, an imposed total flux through the
/// bottom inlet, excess pressure p = 0 at the free top.
class FlowModel {
 public:
  virtual ~FlowModel() = default;
  /// Rebuilds the pore network on these spheres (triangulation, geometry, factorization) and finds
  /// the inlet cells again.
  virtual void remesh(std::span<const Vec3> positions, std::span<const double> radii) = 0;
  /// A remesh in two calls, for a mesh built while the current one is still used: start_remesh
  /// begins the pore network of these spheres (it may build it on another thread, from its own
  /// copy of them); the model goes on with its current mesh (solve, forces, set_injection) until
  /// finish_remesh, given the same spheres, puts the new one in use (waiting for it if needed).
  /// The result equals remesh() at the finish on the positions of the start. At most one remesh
  /// is in progress. Default: start does nothing, finish calls remesh().
  virtual void start_remesh(std::span<const Vec3> /*positions*/, std::span<const double> /*radii*/) {}
  virtual void finish_remesh(std::span<const Vec3> positions, std::span<const double> radii) {
    remesh(positions, radii);
  }
  /// Total injected flux Q [m³/s] from now on.
  virtual void set_injection(double Q) = 0;
  /// Pore volume rates from the sphere velocities, then the pressure solve; returns the inlet
  /// pressure [Pa] (flux-weighted mean over the inlet cells).
  virtual double solve(std::span<const Vec3> positions, std::span<const Vec3> velocities) = 0;
  /// Fluid force [N] and torque [N·m] on every sphere from the last solve.
  virtual void forces(std::vector<Vec3>& force, std::vector<Vec3>& torque) = 0;
  /// Relative mass-balance residual of the last solve: |Q_in − Q_out − Σ dV/dt| / max(|Q_in|, ε).
  [[nodiscard]] virtual double mass_residual() const = 0;
  /// Number of pores of the current mesh.
  [[nodiscard]] virtual std::size_t cells() const = 0;
  /// Writes the pore network with its pressures: the throat graph as a VTK .vtp file and the pores
  /// as tetrahedra as a .vtu file (io::write_network_vtp, io::write_pores_vtu; may do nothing).
  virtual void write_network_vtk(const std::filesystem::path& network_vtp, const std::filesystem::path& pores_vtu,
                                 bool ascii) const = 0;
  /// Checkpoints: what the mesh of `remesh` does not rebuild (the solution of the last solve, the
  /// model's own policy state). load_state remeshes on the positions of the last remesh, with the
  /// injection already set, then puts the solution back. Default: std::logic_error.
  virtual void save_state(ByteWriter& w) const;
  virtual void load_state(ByteReader& r, std::span<const Vec3> positions_at_remesh, std::span<const double> radii);
};

}  // namespace fluidize::coupling
