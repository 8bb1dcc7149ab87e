// One spec per parameter: every key of every verb is written in exactly one module table, the
// verbs compose those tables (not copies), and the keys that had drifted between the deposit and
// inject scenarios and the library structs have one default and one range.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>
#include <vector>

#include "analytic/disc.hpp"
#include "core/run.hpp"
#include "measure/level.hpp"
#include "coupling/config.hpp"
#include "dem/deposit.hpp"
#include "dem/params.hpp"
#include "dem/system.hpp"
#include "io/scenario.hpp"
#include "pfv/flow.hpp"
#include "pfv/params.hpp"

using namespace fluidize;

namespace {

/// Every parameter table of the program, by module.
std::vector<const ParamSection*> all_tables() {
  return {&dem::particles_table(), &dem::buoyancy_table(), &dem::contact_table(), &dem::damping_table(),
          &dem::time_table(),      &dem::neighbour_table(), &dem::cloud_table(),  &dem::box_table(),
          &dem::walls_table(),
          &dem::deposit_table(),   &pfv::fluid_table(),     &pfv::model_table(),  &coupling::packing_table(),
          &coupling::injection_table(), &coupling::schedule_table(), &coupling::remesh_table(),
          &coupling::measure_table(),   &measure::measure_table(),   &coupling::output_table(),
          &run_table()};
}

std::map<std::string, Schema> verbs() {
  return {{"deposit", dem::deposit_schema()}, {"inject", coupling::inject_schema()}};
}

/// The section of `schema` that holds `key` (nullptr if none).
const ParamSection* owner(const Schema& schema, const std::string& key) {
  for (const ParamSection* s : schema)
    for (const auto& p : s->params())
      if (p.key == key) return s;
  return nullptr;
}

const ParamSpec& spec(const Schema& schema, const std::string& key) {
  const ParamSection* s = owner(schema, key);
  if (!s) throw std::logic_error("no key " + key);
  for (const auto& p : s->params())
    if (p.key == key) return p;
  throw std::logic_error("no key " + key);
}

}  // namespace

TEST(ParamTables, EveryKeyIsWrittenInExactlyOneTable) {
  std::map<std::string, std::set<const ParamSection*>> tables_of;
  for (const ParamSection* t : all_tables())
    for (const auto& p : t->params()) {
      tables_of[p.key].insert(t);
      EXPECT_EQ(p.key.rfind(t->name() + ".", 0), 0u) << p.key << " is in the table of its section " << t->name();
    }
  for (const auto& [key, tables] : tables_of) EXPECT_EQ(tables.size(), 1u) << key << " is written in one table";
  std::size_t keys = 0;
  for (const auto& [verb, schema] : verbs()) {
    std::map<std::string, int> seen;
    for (const ParamSection* s : schema) {
      bool known = false;
      for (const ParamSection* t : all_tables()) known = known || t == s;
      EXPECT_TRUE(known) << verb << ": section [" << s->name() << "] is a module table, not a copy";
      for (const auto& p : s->params()) ++seen[p.key];
    }
    for (const auto& [key, n] : seen) {
      EXPECT_EQ(n, 1) << verb << ": " << key << " in one section of the verb";
      EXPECT_EQ(tables_of.count(key), 1u) << verb << ": " << key << " comes from a module table";
    }
    keys += seen.size();
  }
  EXPECT_GT(keys, 70u) << "both verbs walked (deposit 29 keys, inject 45)";
  // a key both verbs take comes from the same table object
  const auto d = dem::deposit_schema(), i = coupling::inject_schema();
  std::size_t shared = 0;
  for (const ParamSection* s : d)
    for (const auto& p : s->params())
      if (const ParamSection* o = owner(i, p.key)) {
        EXPECT_EQ(o, s) << p.key << ": deposit and inject compose the same table";
        ++shared;
      }
  EXPECT_GE(shared, 9u) << "particles.density, fluid.density, contact (4), time, neighbour, run";
}

TEST(ParamTables, DriftedKeysHaveOneDefaultAndOneRange) {
  const auto d = dem::deposit_schema(), i = coupling::inject_schema();
  // the keys both verbs take: the same spec (default and rule) in both
  for (const char* key : {"contact.young", "particles.density", "fluid.density", "run.threads"}) {
    EXPECT_EQ(spec(d, key).rule(), spec(i, key).rule()) << key << ": one range";
    EXPECT_EQ(spec(d, key).default_text(), spec(i, key).default_text()) << key << ": one default";
  }
  // the defaults are the library's own
  EXPECT_EQ(spec(i, "contact.young").def, dem::ContactParams{}.young) << "contact.young = ContactParams' default";
  EXPECT_EQ(spec(i, "particles.density").def, dem::SystemConfig{}.density) << "particles.density = SystemConfig's";
  EXPECT_EQ(spec(i, "fluid.pcg_tolerance").def, pfv::FlowParams{}.pcg_tolerance) << "fluid.pcg_tolerance = FlowParams'";
  EXPECT_EQ(spec(i, "fluid.viscosity").def, pfv::FlowParams{}.viscosity) << "fluid.viscosity = FlowParams'";
  EXPECT_EQ(pfv::FlowParams{}.viscosity, kPaperViscosity);
  EXPECT_EQ(analytic::DiscSetup{}.mu, kPaperViscosity) << "the analytic disc model has the same paper viscosity";
  // a scenario without the keys reads to those defaults
  const auto sc = io::Scenario::from_string("[packing]\nfile = \"p.csv\"\n", "run.toml", i);
  const auto c = coupling::read_inject_config(sc);
  EXPECT_EQ(c.granular.contact.young, dem::ContactParams{}.young);
  EXPECT_EQ(c.granular.density, dem::SystemConfig{}.density);
  EXPECT_EQ(c.flow.pcg_tolerance, pfv::FlowParams{}.pcg_tolerance);
  EXPECT_EQ(c.flow.viscosity, pfv::FlowParams{}.viscosity);
  // the scenario refuses what the library refuses, with the same rule
  auto scenario_message = [&](const std::string& text) {
    try {
      (void)io::Scenario::from_string("[packing]\nfile = \"p.csv\"\n" + text, "run.toml", i);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  pfv::FlowParams fp;
  fp.pcg_tolerance = 1.0;
  try {
    pfv::FlowSolver f{fp};
    ADD_FAILURE() << "pcg_tolerance 1 must be refused by FlowSolver";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(": " + spec(i, "fluid.pcg_tolerance").rule()), std::string::npos) << e.what();
  }
  EXPECT_NE(scenario_message("[fluid]\npcg_tolerance = 1.0\n").find(spec(i, "fluid.pcg_tolerance").rule()),
            std::string::npos);
  Packing two{0.1, 0.1, true, true, {{0.02, 0.02, 0.02}, {0.06, 0.02, 0.06}}, {0.01, 0.01}};
  dem::SystemConfig sc_bad;
  sc_bad.contact.young = 2e12;  // above the old inject cap 1e12, accepted by both now
  EXPECT_NO_THROW(dem::System(two, sc_bad)) << "contact.young has no arbitrary cap";
  EXPECT_EQ(scenario_message("[contact]\nyoung = 2e12\n"), "") << "the scenario accepts what the engine accepts";
  sc_bad.contact.young = -1.0;
  try {
    dem::System s(two, sc_bad);
    ADD_FAILURE() << "young < 0 must be refused by System";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("contact.young = -1: " + spec(d, "contact.young").rule()), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(scenario_message("[particles]\ndensity = 2e5\n"), "")
      << "particles.density has no arbitrary cap (the old inject one was 1e5): (0, inf) as the engine";
  EXPECT_NE(scenario_message("[particles]\ndensity = 0\n").find(spec(d, "particles.density").rule()), std::string::npos);
}

// One column dictionary (io/columns.hpp): the records and rows the writers produce have one value
// per dictionary column, in its order.
#include "coupling/records.hpp"
#include "io/columns.hpp"
#include "io/snapshot.hpp"

TEST(OutputColumns, RecordsFillEveryDictionaryColumn) {
  coupling::LevelRecord lr;
  lr.p_inlet_pa = 123.0;
  lr.height = 0.05;
  EXPECT_EQ(coupling::level_values(lr).size(), io::columns::levels().columns.size());
  EXPECT_EQ(coupling::level_columns(), io::columns::levels().names());
  const auto lv = coupling::level_values(lr);
  const auto& names = coupling::level_columns();
  auto at = [&](const std::vector<double>& v, const std::vector<std::string>& n, const std::string& name) {
    for (std::size_t i = 0; i < n.size(); ++i)
      if (n[i] == name) return v[i];
    return -999.0;
  };
  EXPECT_EQ(at(lv, names, "p_inlet_Pa"), 123.0) << "p_inlet_Pa holds the inlet pressure";
  EXPECT_EQ(at(lv, names, "height_m"), 0.05) << "height_m holds the height";
  coupling::SeriesRecord sr;
  sr.kinetic_energy_j = 7.0;
  EXPECT_EQ(coupling::series_values(sr).size(), io::columns::series().columns.size());
  EXPECT_EQ(at(coupling::series_values(sr), coupling::series_columns(), "kinetic_energy_J"), 7.0);
  measure::LevelMeasures m;
  io::Snapshot s;
  EXPECT_EQ(measure::summary_row(m, s, 0, 0.0, false).size(), io::columns::measure_summary().columns.size());
  EXPECT_EQ(measure::summary_columns(), io::columns::measure_summary().names());
}
