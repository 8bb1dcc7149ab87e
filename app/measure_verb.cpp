// `fluidize measure RUN_DIR [--levels LIST] [--q-star LIST] [--out DIR] [--json] [--quiet]`: the
// paper's reading of a finished or interrupted inject run from its level-end snapshots
// (per-particle Laguerre porosity and Love-Weber stress, coarse-grained maps, fluidized zone,
// cavity height, regime, bubbling, comparison with the closed form). docs/measure.md.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app/plot.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "core/version.hpp"
#include "io/atomic_file.hpp"
#include "io/csv.hpp"
#include "io/snapshot.hpp"
#include "measure/level.hpp"
#include "measure/reading.hpp"

namespace fluidize::app {
namespace {

namespace fs = std::filesystem;

/// Level snapshots of a run directory: level index -> file.
std::map<int, fs::path> level_snapshots(const fs::path& dir) {
  std::map<int, fs::path> out;
  for (const auto& e : fs::directory_iterator(dir / "snapshots")) {
    const std::string name = e.path().filename().string();
    if (name.size() == 15 && name.rfind("level_", 0) == 0 && name.substr(10) == ".snap") {
      const std::string digits = name.substr(6, 4);
      if (digits.find_first_not_of("0123456789") == std::string::npos) out[std::stoi(digits)] = e.path();
    }
  }
  return out;
}

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

}  // namespace

void register_measure(CLI::App& parent, Action& action) {
  struct Opts {
    std::string run, out, levels, q_star;
    measure::MeasureParams params;
    bool json = false, quiet = false, plots = true;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = parent.add_subcommand(
      "measure",
      "The paper's reading of an inject run from its level-end snapshots: Laguerre porosity and "
      "Love-Weber effective stress per particle, coarse-grained (x, y) maps, fluidized zone, cavity "
      "height, regime, bubbling, error against the closed form. Writes measure.csv, "
      "fields_NNNN.csv, particles_NNNN.vtp, measure.json and figures in --out");
  cmd->add_option("run", o->run, "inject run directory (holds snapshots/, levels.csv, series.csv)")->required();
  cmd->add_option("--levels", o->levels, "comma-separated level indices (default: every level with a snapshot)");
  cmd->add_option("--q-star", o->q_star, "comma-separated q* values: the level of the nearest q* each (first on ties)");
  cmd->add_option("--out", o->out, "output folder (default RUN/measure)");
  cmd->add_option("--kernel-width", o->params.kernel_width, "Gaussian kernel deviation w [D]")
      ->check(in_range(0.0, 100.0, true, false, "D"))->capture_default_str();
  cmd->add_option("--grid-spacing", o->params.grid_spacing, "map cell size [D]")
      ->check(in_range(0.0, 100.0, true, false, "D"))->capture_default_str();
  cmd->add_option("--threshold", o->params.threshold, "fluidized where sigma'_yy / sigma'_yy,0 < threshold")
      ->check(in_range(0.0, 1.0, true, true))->capture_default_str();
  cmd->add_option("--chimney-margin", o->params.chimney_margin, "rows within this of the bed top are not evaluated [D]")
      ->check(in_range(0.0, 100.0, false, false, "D"))->capture_default_str();
  cmd->add_option("--motion-threshold", o->params.motion_threshold,
                  "grain-motion criterion: moving where the time-averaged grain speed exceeds this [m/s]")
      ->check(in_range(0.0, 100.0, true, false, "m/s"))->capture_default_str();
  cmd->add_flag("--no-plots", [o](std::int64_t) { o->plots = false; }, "no PNG figures");
  cmd->add_flag("--json", o->json, "print measure.json on stdout");
  cmd->add_flag("--quiet", o->quiet, "no progress on stderr");
  cmd->callback([o, &action] {
    action = [o] {
      // --- inputs, all checked before anything is written ----------------------------------------
      const fs::path run = o->run;
      if (!fs::is_directory(run / "snapshots") || !fs::exists(run / "snapshots" / "start.snap"))
        throw bad_input("option", "run", o->run,
                        "must be an inject run directory with snapshots/start.snap (measure.snapshots = true)");
      const auto snaps = level_snapshots(run);
      if (snaps.empty()) throw bad_input(o->run, "snapshots", "(no level_NNNN.snap)", "must hold at least one finished level");
      const std::string have = fmt::format("{}..{} ({} levels with a snapshot)", snaps.begin()->first,
                                           snaps.rbegin()->first, snaps.size());
      // q* of each level from levels.csv when present, else from the snapshots' headers
      std::map<int, double> qstar;
      std::map<int, double> p_std;
      if (fs::exists(run / "levels.csv")) {
        const io::CsvTable lv = io::read_csv(run / "levels.csv");
        const auto* lev = lv.column("level");
        const auto* q = lv.column("q_star");
        const auto* sd = lv.column("p_star_std");
        if (lev && q)
          for (std::size_t r = 0; r < lv.rows(); ++r) {
            qstar[static_cast<int>((*lev)[r])] = (*q)[r];
            if (sd) p_std[static_cast<int>((*lev)[r])] = (*sd)[r];
          }
      }
      std::vector<int> chosen;
      if (!o->levels.empty()) {
        for (const auto& item : split_list(o->levels)) {
          std::size_t used = 0;
          int v = -1;
          try {
            v = std::stoi(item, &used);
          } catch (...) {
            used = 0;
          }
          if (used != item.size() || !snaps.count(v))
            throw bad_input("option", "--levels", item, "must be a level of the run with a snapshot: " + have);
          chosen.push_back(v);
        }
      }
      if (!o->q_star.empty()) {
        for (const auto& item : split_list(o->q_star)) {
          std::size_t used = 0;
          double q = -1.0;
          try {
            q = std::stod(item, &used);
          } catch (...) {
            used = 0;
          }
          if (used != item.size() || !std::isfinite(q) || q < 0)
            throw bad_input("option", "--q-star", item, "must be a number >= 0");
          int best = -1;
          double dist = 0.0;
          for (const auto& [lev, file] : snaps) {
            double ql = 0.0;
            if (qstar.count(lev)) {
              ql = qstar[lev];
            } else {
              ql = io::read_snapshot(file).q_star;
              qstar[lev] = ql;
            }
            if (best < 0 || std::abs(ql - q) < dist) {
              best = lev;
              dist = std::abs(ql - q);
            }
          }
          chosen.push_back(best);
        }
      }
      if (chosen.empty())
        for (const auto& [lev, file] : snaps) chosen.push_back(lev);
      std::sort(chosen.begin(), chosen.end());
      chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());
      measure::validate(o->params, "option");
      // series.csv: the column porosity peak and p* of each level, for bubbling
      std::map<int, std::vector<double>> peaks, pseries;
      if (fs::exists(run / "series.csv")) {
        const io::CsvTable se = io::read_csv(run / "series.csv");
        const auto* lev = se.column("level");
        const auto* h = se.column("column_peak_height_m");
        const auto* ps = se.column("p_star");
        if (lev && h)
          for (std::size_t r = 0; r < se.rows(); ++r)
            if ((*h)[r] >= 0) peaks[static_cast<int>((*lev)[r])].push_back((*h)[r]);
        if (lev && ps)
          for (std::size_t r = 0; r < se.rows(); ++r) pseries[static_cast<int>((*lev)[r])].push_back((*ps)[r]);
      }
      const fs::path out = o->out.empty() ? run / "measure" : fs::path(o->out);
      io::ensure_output_dir(out);

      // --- the start of the run: the reference ------------------------------------------------
      Progress progress("measure", "levels", o->quiet);
      const io::Snapshot s0 = io::read_snapshot(run / "snapshots" / "start.snap");
      measure::MeasureParams params = o->params;
      const measure::LevelMeasures m0 = measure::measure_level(s0, nullptr, params);
      const measure::Reference ref = measure::reference_of(m0);
      measure::write_fields_csv(out / "fields_start.csv", m0);
      measure::write_particles_vtk(out / "particles_start.vtp", s0, m0.particles);
      measure::SummaryWriter summary(out / "measure.csv");
      nlohmann::json levels = nlohmann::json::array();
      double cavity_q = 0.0, chimney_q = 0.0, peak_p = 0.0, peak_q = 0.0, cells_s = 0.0, grid_s = 0.0;
      std::size_t done = 0;
      for (int lev : chosen) {
        const io::Snapshot s = io::read_snapshot(snaps.at(lev));
        const measure::LevelMeasures m = measure::measure_level(s, &ref, params);
        const auto it = peaks.find(lev);
        const int rises = it == peaks.end() ? 0
                                            : measure::count_rises(it->second, params.bubble_rise * m.height,
                                                                   params.bubble_slack * s.diameter);
        measure::BubbleParams bp;
        bp.min_p_std = params.bubble_p_std;
        const auto pit = pseries.find(lev);
        const double fluct = pit == pseries.end() ? 0.0 : measure::level_fluctuation(pit->second);
        const bool bubbling = measure::is_bubbling(m.zone.regime, rises, fluct, bp);
        const std::string tag = fmt::format("{:04}", lev);
        measure::write_fields_csv(out / ("fields_" + tag + ".csv"), m);
        measure::write_particles_vtk(out / ("particles_" + tag + ".vtp"), s, m.particles);
        summary.add(m, s, rises, fluct, bubbling);
        if (s.direction > 0) {
          if (cavity_q == 0.0 && m.zone.regime != measure::Regime::static_expansion) cavity_q = s.q_star;
          if (chimney_q == 0.0 && m.zone.regime == measure::Regime::chimney) chimney_q = s.q_star;
          if (s.p_star > peak_p) {
            peak_p = s.p_star;
            peak_q = s.q_star;
          }
        }
        cells_s += m.cells_s;
        grid_s += m.grid_s;
        levels.push_back({{"level", lev},
                          {"q_star", s.q_star},
                          {"direction", s.direction},
                          {"p_star", s.p_star},
                          {"regime", measure::regime_name(m.zone.regime)},
                          {"cavity_ratio", m.zone.cavity_ratio},
                          {"cavity_ratio_motion", m.motion.cavity_ratio},
                          {"regime_motion", measure::regime_name(m.motion.regime)},
                          {"bubbling", bubbling},
                          {"bubble_rises", rises},
                          {"p_star_fluctuation", fluct},
                          {"porosity_laguerre", m.porosity_laguerre},
                          {"porosity_laguerre_bulk", m.porosity_bulk}});
        ++done;
        progress.update(static_cast<double>(done), static_cast<int>(chosen.size()),
                        fmt::format("level {} q*={:.3e} {}", lev, s.q_star, measure::regime_name(m.zone.regime)));
      }
      summary.close();
      nlohmann::json j;
      j["fluidize_version"] = kVersion;
      j["run"] = run.string();
      j["levels_measured"] = done;
      j["cavity_onset_q_star"] = cavity_q;
      j["chimney_q_star"] = chimney_q;
      j["peak_p_star"] = peak_p;
      j["peak_q_star"] = peak_q;
      j["start_porosity_laguerre_bulk"] = m0.porosity_bulk;
      j["start_porosity_laguerre"] = m0.porosity_laguerre;
      j["kernel_width_d"] = params.kernel_width;
      j["grid_spacing_d"] = params.grid_spacing;
      j["threshold"] = params.threshold;
      j["chimney_margin_d"] = params.chimney_margin;
      j["motion_threshold_m_s"] = params.motion_threshold;
      j["zone_field"] = m0.zone_field;
      j["motion_field"] = m0.motion_field;
      j["cells_s_per_level"] = done ? cells_s / static_cast<double>(done) : 0.0;
      j["maps_s_per_level"] = done ? grid_s / static_cast<double>(done) : 0.0;
      j["levels"] = levels;
      io::write_json_atomic(out / "measure.json", j);
      progress.finish(fmt::format("{} levels; cavity onset q* = {:.3e}, chimney q* = {:.3e}, peak p* = {:.3f} at q* = {:.3e}",
                                  done, cavity_q, chimney_q, peak_p, peak_q));
      if (o->plots) (void)run_plot("measure_maps.py", {out.string()}, o->quiet);
      if (o->json) fmt::print("{}\n", j.dump(2));
      return 0;
    };
  });
}

}  // namespace fluidize::app
