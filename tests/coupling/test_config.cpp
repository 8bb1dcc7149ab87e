#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "measure/level.hpp"
#include "coupling/config.hpp"
#include "io/scenario.hpp"

using namespace fluidize;
using namespace fluidize::coupling;

namespace {
InjectConfig parse(const std::string& text) {
  return read_inject_config(io::Scenario::from_string(text, "run.toml", inject_schema()));
}
std::string message_of(const std::string& text) {
  try {
    (void)parse(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(InjectConfig, DefaultsArePaperValues) {
  const auto c = parse("[packing]\nfile = \"p.csv\"\n");
  EXPECT_EQ(c.packing.file.filename(), "p.csv");
  EXPECT_DOUBLE_EQ(c.granular.density, 2230.0);
  EXPECT_DOUBLE_EQ(c.granular.fluid_density, 850.0);
  EXPECT_DOUBLE_EQ(c.flow.viscosity, 0.0183);
  EXPECT_DOUBLE_EQ(c.injection.a_star, 0.1);
  EXPECT_EQ(c.level_values().size(), 80u) << "paper cycle up to 2.3e-3 by 5.7e-5 and back";
  EXPECT_EQ(c.schedule.hold.mode, HoldSpec::Mode::Steady);
}

TEST(InjectConfig, ExplicitLevelsAndDurationMode) {
  const auto c = parse(
      "[packing]\nfile = \"p.csv\"\n[schedule]\nlevels = [1e-4, 2e-4, 0]\nhold = \"duration\"\n"
      "duration = 0.1\nwindow = 0.05\n");
  ASSERT_EQ(c.level_values().size(), 3u);
  EXPECT_DOUBLE_EQ(c.level_values()[1], 2e-4);
  EXPECT_EQ(c.schedule.hold.mode, HoldSpec::Mode::Duration);
}

TEST(InjectConfig, BadInputNamesFileKeyValueAndRule) {
  EXPECT_EQ(message_of(""), "run.toml: packing.file = \"\": give exactly one of packing.file (a packing) "
                            "and packing.deposit (a deposit scenario)");
  EXPECT_EQ(message_of("[packing]\nfile = \"p.csv\"\ndeposit = \"d.toml\"\n"),
            "run.toml: packing.file = \"p.csv\": give exactly one of packing.file (a packing) and "
            "packing.deposit (a deposit scenario)");
  EXPECT_EQ(message_of("[packing]\nfile = \"p.csv\"\n[injection]\na_star = 1.5\n"),
            "run.toml: injection.a_star = 1.5: must be a finite number in (0, 1]");
  EXPECT_EQ(message_of("[packing]\nfile = \"p.csv\"\n[schedule]\nhold = \"duration\"\nduration = 0.01\n"),
            "run.toml: schedule.window = 0.05: must be <= schedule.duration = 0.01 s");
  EXPECT_EQ(message_of("[packing]\nfile = \"p.csv\"\n[injection]\nshape = \"disc\"\n"),
            "run.toml: injection.diameter = 0: must be > 0 m when injection.shape = \"disc\"");
  EXPECT_EQ(message_of("[packing]\nfile = \"p.csv\"\n[fluid]\ndensity = 3000\n"),
            "run.toml: fluid.density = 3000: must be below particles.density = 2230 kg/m^3 (grains must sink)");
  EXPECT_EQ(message_of("[packing]\nfile = \"p.csv\"\n[schedule]\nstep = 0.01\n"),
            "run.toml: schedule.step = 0.01: must be <= schedule.max = 0.0023");
  EXPECT_EQ(message_of("[packing]\nfile = \"p.csv\"\n[remesh]\ninterval = 0\nmax_displacement = 0\n"),
            "run.toml: remesh.interval = 0: must be > 0 when remesh.max_displacement = 0 (some remesh "
            "trigger is needed)");
  EXPECT_EQ(message_of("[packing]\nfile = \"p.csv\"\n[remesh]\ninterval = 100\nbackground_lag = 100\n"),
            "run.toml: remesh.background_lag = 100: must be < remesh.interval = 100 (the mesh in build must be "
            "in use before the next remesh is due)");
}

TEST(InjectConfig, SchemaDocumentsEveryKey) {
  const std::string md = schema_markdown(inject_schema());
  for (const char* k : {"packing.file", "schedule.tolerance", "remesh.fluid_interval", "injection.a_star",
                        "measure.region_width", "output.vtk_levels"})
    EXPECT_NE(md.find(k), std::string::npos) << "schema markdown lists " << k;
}

TEST(InjectConfig, StudyScenariosAreValid) {
  const auto dir = std::filesystem::path(FLUIDIZE_SOURCE_DIR) / "studies/inject";
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".toml") continue;
    EXPECT_NO_THROW((void)load_inject_config(e.path())) << e.path();
    ++n;
  }
  EXPECT_GE(n, 5) << "smoke, paper, paper_a09 and the two viscosity variants";
  const auto a09 = load_inject_config(dir / "paper_a09.toml");
  EXPECT_DOUBLE_EQ(a09.injection.a_star, 0.9);
  EXPECT_EQ(load_inject_config(dir / "paper.toml").level_values().size(), 80u) << "paper cycle: 80 levels";
  const auto paper = load_inject_config(dir / "paper.toml");
  EXPECT_TRUE(paper.granular.boundaries.periodic_x && paper.granular.boundaries.periodic_z) << "box.periodic_x/z default to the periodic box";
  const auto exp = std::filesystem::path(FLUIDIZE_SOURCE_DIR) / "studies/experiment";
  for (const char* f : {"smoke.toml", "upscaled.toml", "real.toml", "real_short.toml"}) {
    const auto e = load_inject_config(exp / f);
    EXPECT_FALSE(e.granular.boundaries.periodic_x || e.granular.boundaries.periodic_z) << f << ": the experiment's box is walled in x and z";
    EXPECT_EQ(e.injection.shape, InletShape::disc) << f << ": disc orifice";
    EXPECT_DOUBLE_EQ(e.injection.diameter, 0.014) << f << ": the 14 mm orifice";
  }
  EXPECT_EQ(load_inject_config(exp / "real_short.toml").level_values().size(), 10u)
      << "the shortened real-size cycle: 5 levels up to 2.3e-4 m^3/s and 5 back";
  EXPECT_EQ(load_inject_config(exp / "real.toml").level_values().size(), 40u) << "the full real-size cycle";
}

TEST(InjectConfig, DocsScenarioHoldsTheGeneratedTable) {
  std::ifstream in(std::filesystem::path(FLUIDIZE_SOURCE_DIR) / "docs/scenario.md");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find(schema_markdown(inject_schema())), std::string::npos)
      << "docs/scenario.md must contain `fluidize inject --help-scenario` verbatim (regenerate it)";
}

/// A [measure] key of the level-end measures (issue 11), or nullptr.
const ParamSpec* added_measure_key(const std::string& key) {
  static const std::set<std::string> flags = {"measure.fields", "measure.snapshots"};
  for (const ParamSection* t : {static_cast<const ParamSection*>(&measure::measure_table()),
                                static_cast<const ParamSection*>(&measure_table())})
    for (const auto& p : t->params())
      if (p.key == key && (t == &measure::measure_table() || flags.count(key))) return &p;
  return nullptr;
}

TEST(InjectConfig, StudyScenariosMergeToTheirFormerValues) {
  // The study files were collapsed into bases and overrides (extends); each must still merge to
  // the values its standalone copy had (tests/coupling/data/study_scenarios_e6fd6fd.json: origin
  // and regeneration written in the file).
  const auto dir = std::filesystem::path(FLUIDIZE_SOURCE_DIR) / "studies/inject";
  std::ifstream in(std::filesystem::path(FLUIDIZE_SOURCE_DIR) / "tests/coupling/data/study_scenarios_e6fd6fd.json");
  ASSERT_TRUE(in.good());
  const auto ref = nlohmann::json::parse(in);
  // Keys whose default issue 10 unified with the owning module's (one spec per key): old inject
  // default -> pfv's. The tolerance is read by the pcg solver only, and every study uses cholmod.
  const std::map<std::string, std::pair<double, double>> unified = {{"fluid.pcg_tolerance", {1e-8, 1e-10}}};
  // Keys the old inject scenario did not have, with the value its run used (SystemConfig's skin).
  // keys the former runs used implicitly (the walled box came after the reference table)
  const std::map<std::string, nlohmann::json> implicit = {
      {"neighbour.skin", 0.1}, {"box.periodic_x", true}, {"box.periodic_z", true},
      {"schedule.sem_bound", 0.0}, {"schedule.sem_max_duration", 3.0}, {"schedule.sem_min_batches", 4},
      {"schedule.oscillation_std", 0.02}, {"schedule.sem_batch", 0.0},
      // checkpoints came later (issue 16); they change no result
      {"output.checkpoint_interval", 300.0},
      // an output encoding only (the former runs wrote ASCII VTK; the physics does not see it)
      {"output.vtk_format", "binary"},
      // issue 14's remesh floor came after the table; off in every former run
      {"remesh.min_displacement", 0.0},
      // issue 14's background remesh came after the table; off (in line) in every former run
      {"remesh.background_lag", 0},
      // issue 14's mixed-precision solve came after the table (below: its default is not what the
      // former runs used); the tolerance is unused by the double solve they made
      {"fluid.solve_tolerance", 1e-5}};
  int files = 0, composed = 0;
  for (const auto& [name, diff] : ref["scenarios"].items()) {
    const io::Scenario sc(dir / name, inject_schema());
    EXPECT_NO_THROW((void)read_inject_config(sc)) << name;
    const auto values = sc.record()["values"];
    for (const auto& [key, def] : ref["defaults"].items()) {
      nlohmann::json old = diff.contains(key) ? diff[key] : def;
      if ((key == "packing.file" || key == "packing.deposit") && !old.get<std::string>().empty())
        old = (dir / old.get<std::string>()).lexically_normal().string();  // relative to the file
      if (const auto u = unified.find(key); u != unified.end() && !diff.contains(key)) {
        EXPECT_EQ(old.get<double>(), u->second.first) << name << ": " << key << " old default";
        EXPECT_EQ(values[key].get<double>(), u->second.second) << name << ": " << key << " unified default";
        EXPECT_EQ(values["fluid.solver"], "cholmod") << name << ": " << key << " is unused by the cholmod solver";
        continue;
      }
      // issue 14: the triangulation widens the ghost band where a pore needs it, so the mesh no
      // longer depends on it and paper.toml dropped its 4.0 (tests/pfv/test_ghost_band.cpp)
      if (key == "fluid.ghost_band" && old == nlohmann::json(4.0)) {
        EXPECT_EQ(values[key].get<double>(), pfv::FlowParams{}.ghost_band) << name << ": " << key << " = the default now";
        continue;
      }
      EXPECT_EQ(values[key], old) << name << ": " << key << " merges to its former value";
    }
    for (const auto& [key, v] : values.items())
      if (!ref["defaults"].contains(key)) {
        // the level-end measures came after the reference table (issue 11): their defaults
        if (const ParamSpec* m = added_measure_key(key)) {
          if (v.is_boolean()) EXPECT_EQ(v.get<bool>(), m->def != 0.0) << name << ": " << key << " = its default";
          else EXPECT_EQ(v.get<double>(), m->def) << name << ": " << key << " = its default";
          continue;
        }
        // issue 14: the single-precision factor + double CG is the default; the former runs solved
        // with the double factor. Pressures per solve within 1e-8 relative (tests/pfv/
        // test_mixed_precision.cpp), level p* as a round-off perturbation moves them (docs/pfv.md)
        if (key == "fluid.factor_precision") {
          EXPECT_EQ(v, "single") << name << ": " << key << " = the default now (the former runs: double)";
          continue;
        }
        ASSERT_TRUE(implicit.count(key)) << name << ": new key " << key << " has no former value";
        EXPECT_EQ(v, implicit.at(key)) << name << ": " << key << " = the value the former run used";
      }
    ++files;
    if (sc.files().size() > 1) ++composed;
  }
  EXPECT_EQ(files, 21) << "every study scenario of the reference table";
  EXPECT_EQ(composed, 18) << "all but paper.toml (the base), smoke.toml and demo.toml extend another file";
}
