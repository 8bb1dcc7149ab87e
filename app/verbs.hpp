// The bodies of the verbs that run a scenario, callable without the command line: the CLI's
// subcommands and the Python module (python/) call these same functions, so both write the same
// files from the same inputs.
#pragma once

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>

#include "core/packing.hpp"
#include "io/scenario.hpp"
#include "pfv/flow.hpp"

namespace fluidize::app {

/// Called now and then during a long run (every series row of a deposit, every 100 steps of an
/// injection); may throw to stop it. Files already written stay complete (temp + rename).
using Poll = std::function<void()>;

/// `fluidize deposit`: the scenario (validated against dem::deposit_schema()) deposited into
/// `out` (packing.csv, summary.json, series.csv, vtk/); returns summary.json.
nlohmann::json deposit_run(const io::Scenario& scenario, const std::filesystem::path& out, bool quiet,
                           const Poll& poll = {});

/// `fluidize inject`: the run of the scenario (validated against coupling::inject_schema()) into
/// `out`, with its figures when output.plots; returns summary.json.
nlohmann::json inject_run(const io::Scenario& scenario, const std::filesystem::path& out, bool quiet,
                          const Poll& poll = {});

/// `fluidize permeability --json`: what it prints for packing `p` and result `r`.
nlohmann::json permeability_json(const Packing& p, const pfv::PermeabilityResult& r, double viscosity);

}  // namespace fluidize::app
