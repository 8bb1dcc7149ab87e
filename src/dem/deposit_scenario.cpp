// The deposit's scenario tables and their reading into DepositParams (the engine's own tables are
// in params.cpp; the protocol in deposit.cpp).
#include <fmt/format.h>

#include <cmath>
#include <utility>

#include "core/run.hpp"
#include "dem/deposit.hpp"
#include "dem/params.hpp"

namespace fluidize::dem {

const ParamTable<DepositParams>& cloud_table() {
  static const auto t = ParamTable<DepositParams>("particles", "The spheres of the layer.")
      .integer("count", &DepositParams::count, closed(1, 1e7), "number of spheres")
      .real("diameter", &DepositParams::diameter, "m", positive(), "mean diameter D")
      .real("spread", &DepositParams::spread, "-", closed_open(0, 0.5), "diameters uniform in D (1 +- spread)")
      .integer("seed", &DepositParams::seed, closed(0, 9007199254740992.0), "seed of the random cloud");
  return t;
}

const ParamTable<DepositParams>& box_table() {
  static const auto t = [] {
    DepositParams d;
    d.system.boundaries.lid_height = 2.0;  // used only with box.lid
    return ParamTable<DepositParams>("box", "Box: periodic in x and z by default, bottom plane at y = 0.", d)
        .real("period_x", &DepositParams::period_x, "m", positive(), "width l along x (period or wall distance)")
        .real("period_z", &DepositParams::period_z, "m", positive(), "depth s along z (period or wall distance)")
        .flag("lid", [](auto& p) -> auto& { return p.system.boundaries.lid; },
              "frictional lid at y = box.lid_height")
        .real("lid_height", [](auto& p) -> auto& { return p.system.boundaries.lid_height; }, "m", positive(),
              "height of the lid (used when box.lid)");
  }();
  return t;
}

const ParamTable<DepositParams>& deposit_table() {
  static const auto t = ParamTable<DepositParams>("deposit", "Deposition protocol.")
      .real("friction_deg", &DepositParams::friction_deg, "deg", closed_open(0, 90), "friction angle during the fall")
      .real("local_damping", &DepositParams::local_damping, "-", closed_open(0, 1),
            "YADE-style local damping during deposition")
      .real("unbalanced", &DepositParams::unbalanced, "-", open_closed(0, 1),
            "equilibrium when the unbalanced force ratio is below this")
      .real("kinetic", &DepositParams::kinetic, "-", open_closed(0, 1),
            "and translational kinetic energy / (N <weight> D) below this")
      .real("cloud_fraction", &DepositParams::cloud_fraction, "-", open_closed(0, 0.35),
            "solid fraction of the initial random cloud")
      .real("max_time", &DepositParams::max_time, "s", open_closed(0, 1e4), "simulated time limit of each phase")
      .integer("check_interval", &DepositParams::check_interval, closed(1, 1e9),
               "steps between equilibrium checks and series rows")
      .integer("vtk_interval", &DepositParams::vtk_interval, closed(0, 1e12), "steps between VTK snapshots (0 = none)")
      .choice("vtk_format", &DepositParams::vtk_ascii, {{"binary", false}, {"ascii", true}},
              "encoding of the VTK arrays: binary (raw appended, exact, smaller) or ascii (text, 9 digits)");
  return t;
}

Schema deposit_schema() {
  return {&cloud_table(), &particles_table(), &box_table(), &walls_table(), &buoyancy_table(), &contact_table(),
          &time_table(), &neighbour_table(), &deposit_table(), &run_table()};
}

DepositParams deposit_params(const ParamSource& sc) {
  DepositParams p;
  p.system = system_config(sc);
  cloud_table().read(sc, p);
  box_table().read(sc, p);
  deposit_table().read(sc, p);

  const double dmax = p.diameter * (1.0 + p.spread);
  const double cutoff = dmax + p.system.skin * p.diameter;
  auto min_period = [&](const char* key, double v, bool periodic) {
    const double need = periodic ? 2.0 * cutoff : 2.0 * dmax;
    if (!(v > need))
      throw sc.error(key, fmt::format("must exceed {} m ({} the largest diameter plus the skin)",
                                      format_number(need), periodic ? "twice" : "twice just"));
  };
  min_period("box.period_x", p.period_x, p.system.boundaries.periodic_x);
  min_period("box.period_z", p.period_z, p.system.boundaries.periodic_z);
  // sizes the engine can hold: the box and the cloud in cells of one diameter
  for (const auto& [key, v] : {std::pair{"box.period_x", p.period_x}, std::pair{"box.period_z", p.period_z}})
    if (!(v <= kMaxBoxDiameters * p.diameter))
      throw sc.error(key, fmt::format("must be at most {} mean diameters ({} m with particles.diameter = {} m)",
                                      format_number(kMaxBoxDiameters), format_number(kMaxBoxDiameters * p.diameter),
                                      format_number(p.diameter)));
  const double vsolid = static_cast<double>(p.count) * std::acos(-1.0) / 6.0 * p.diameter * p.diameter *
                        p.diameter * (1.0 + p.spread * p.spread);
  const double cloud_height = vsolid / (p.cloud_fraction * p.period_x * p.period_z);
  const double cells = (p.period_x / dmax) * (p.period_z / dmax) * (cloud_height / dmax + 1.0);
  if (!(cells <= kMaxCloudCells))
    throw sc.error("particles.count",
                   fmt::format("makes a cloud {} m high in this box ({} cells of one diameter, more than {}): "
                               "widen the box or raise deposit.cloud_fraction",
                               format_number(cloud_height), format_number(std::round(cells)),
                               format_number(kMaxCloudCells)));
  // time step, number of steps and the layer's weight (H at a settled solid fraction of 0.6)
  const double layer = vsolid / (0.6 * p.period_x * p.period_z);
  if (!(layer <= kMaxBoxDiameters * p.diameter))
    throw sc.error("particles.count", fmt::format("would make a layer {} m high in this box ({} mean diameters, "
                                                  "more than {}): widen the box or use fewer spheres",
                                                  format_number(layer), format_number(std::round(layer / p.diameter)),
                                                  format_number(kMaxBoxDiameters)));
  const double rmin = 0.5 * p.diameter * (1.0 - p.spread);
  check_run_size(sc, p.system, rmin, p.diameter, vsolid / (0.6 * p.period_x * p.period_z), 2.0 * p.max_time,
                 "deposit.max_time");
  const double steps = 2.0 * p.max_time / estimated_time_step(p.system, rmin);
  if (p.vtk_interval > 0 && steps / static_cast<double>(p.vtk_interval) > kMaxOutputFiles)
    throw sc.error("deposit.vtk_interval",
                   fmt::format("would write up to {} VTK files ({} steps at most); at most {}: raise it to {} or more",
                               format_number(std::round(steps / static_cast<double>(p.vtk_interval))),
                               format_number(std::round(steps)), format_number(kMaxOutputFiles),
                               format_number(std::ceil(steps / kMaxOutputFiles))));
  if (steps / static_cast<double>(p.check_interval) > kMaxSeriesRows)
    throw sc.error("deposit.check_interval",
                   fmt::format("would write up to {} series.csv rows ({} steps at most); at most {}",
                               format_number(std::round(steps / static_cast<double>(p.check_interval))),
                               format_number(std::round(steps)), format_number(kMaxSeriesRows)));
  if (p.system.boundaries.lid) {
    const double vs = static_cast<double>(p.count) * std::acos(-1.0) / 6.0 * p.diameter *
                      p.diameter * p.diameter * (1.0 + p.spread * p.spread);
    const double cloud = vs / (p.cloud_fraction * p.period_x * p.period_z) + 2.0 * dmax;
    if (!(p.system.boundaries.lid_height > cloud))
      throw sc.error("box.lid_height",
                     fmt::format("must exceed the initial cloud height {} m (raise it or "
                                 "deposit.cloud_fraction)", format_number(cloud)));
  }
  return p;
}

}  // namespace fluidize::dem
