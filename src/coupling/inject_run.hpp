// A whole localized-injection run from its configuration: read the packing, build the DEM and the
// PFV (through the adapters), run the schedule, write the outputs in `out`:
//   levels.csv, series.csv (coupling/records.hpp), summary.json (see inject_summary_json),
//   particles_NNNN.vtp + particles.pvd (position, radius, velocity, fluid force) and
//   network_NNNN.vtp + network.pvd (io::write_network_vtp) at the end of every k-th level.
// Used by `fluidize inject` and by the smoke tests.
#pragma once

#include "core/params.hpp"

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <nlohmann/json.hpp>

#include "coupling/adapters.hpp"
#include "coupling/config.hpp"
#include "coupling/dimensionless.hpp"
#include "coupling/loop.hpp"

namespace fluidize::coupling {

struct InjectOptions {
  std::filesystem::path out;  ///< output folder (created)
  bool quiet = false;         ///< no progress on stderr
  /// The merged scenario the configuration was read from (io::Scenario::record()), recorded in
  /// summary.json under "scenario" (null: not recorded).
  nlohmann::json scenario;
  /// Called every 100 steps (with the progress line); may throw to stop the run (the Python
  /// module raises KeyboardInterrupt through it on Ctrl-C). The outputs then hold the levels
  /// finished so far, each file complete; summary.json is not written.
  std::function<void()> poll;
  /// The scenario itself: with it, the run's size (steps, files, fluxes) is checked against the
  /// packing before any work and a bad value is reported naming its key and file (InputError).
  const ParamSource* source = nullptr;
  /// A non-empty `out` is refused (InputError) unless `force`: then the previous run's files go.
  bool force = false;
  /// Polled every few steps: a signal number (SIGINT, SIGTERM) ends the run after the current
  /// step with the files and summary.json so far ("complete": false), then InjectInterrupted.
  /// Polled also between the phases of the start-up (InjectInterrupted::startup).
  std::function<int()> poll_signal;
  /// Resume: the run state of a checkpoint (io::Checkpoint::state, read and checked by the
  /// caller against this scenario). The folder is then kept as it is (no --force, no refusal);
  /// the run continues from that state, rewriting the tables as they were at the checkpoint and
  /// removing the per-level files written after it. Empty: a new run.
  std::string resume_state;
};

/// Thrown by run_inject after an interrupted run has written its files and its checkpoint.
/// Thrown too when the signal comes during the start-up (reading, deposit, triangulation, the
/// permeability calibration), at the next phase boundary or deposit sample: then `startup` is set,
/// nothing was run and no run file (levels.csv, summary.json, checkpoint) was written.
struct InjectInterrupted {
  int signal = 0;
  int levels_done = 0;  ///< levels finished (in levels.csv)
  bool startup = false;
};

struct InjectResult {
  RunSummary summary;
  Scales scales;
  double aperture_star = 0.0;    ///< a* of the inlet (disc: diameter / l)
  double aspect = 0.0;           ///< H / l with the initial bed height
  double analytic_slope = 0.0;   ///< analytic inlet p* per unit q*_k (band, same a*, H/l)
  double kappa0_pfv = 0.0;       ///< K μ / D² of the initial packing by the PFV (uniform flux)
  double kappa0_kc = 0.0;        ///< Kozeny–Carman κ0 of the initial porosity above the inlet
  double round_trip_ns_start = 0.0;  ///< ThreadTeam::round_trip_ns at the start (two threads or more)
  std::size_t particles = 0;
  double dt = 0.0;
  nlohmann::json json;           ///< what summary.json holds
};

/// Reads the packing (InputError naming the file if unusable) and checks it against the
/// configuration before any output is written.
InjectResult run_inject(const InjectConfig& config, const InjectOptions& options);

/// What run_inject builds before the loop: the layer, the inlet, the loop settings, the two
/// models, the permeability calibration; `result` holds the scales and the figures known before
/// the run. Shared with InjectSession (coupling/session.hpp), so both run the same models.
/// `options.out` may be empty unless the layer is deposited (packing.deposit: it is written there).
struct InjectSetup {
  std::string packing_source;      ///< the packing file read or written
  nlohmann::json deposit_record;   ///< the deposit scenario's record (null for a file)
  pfv::Injection inlet;
  LoopSettings settings;
  std::unique_ptr<DemGranular> granular;
  std::unique_ptr<PfvFlow> flow;
  pfv::PermeabilityResult permeability;
  InjectResult result;
};
InjectSetup prepare_inject(const InjectConfig& config, const InjectOptions& options);

}  // namespace fluidize::coupling
