// The column dictionary (io/columns.hpp): its naming convention holds for every table, and the
// unit suffix rule gives the names the documentation promises.
#include <gtest/gtest.h>

#include <set>

#include "io/columns.hpp"

using namespace fluidize::io;

TEST(Columns, ConventionHoldsForEveryTable) {
  const auto bad = check_column_names();
  std::string all;
  for (const auto& b : bad) all += b + "\n";
  EXPECT_TRUE(bad.empty()) << "column names breaking the convention of io/columns.hpp:\n" << all;
}

TEST(Columns, UnitSuffix) {
  EXPECT_EQ(unit_suffix("-"), "");
  EXPECT_EQ(unit_suffix("Pa"), "_Pa");
  EXPECT_EQ(unit_suffix("m^3/s"), "_m3_per_s");
  EXPECT_EQ(unit_suffix("m/s"), "_m_per_s");
  EXPECT_EQ(unit_suffix("l/h"), "_l_per_h");
  EXPECT_EQ(unit_suffix("m^3/(Pa s)"), "_m3_per_Pa_s");
}

TEST(Columns, ConventionCheckCatchesAViolation) {
  // the checker is not vacuous: the old names would fail it
  const ColumnTable old{"x.csv", "test",
                        {{"p_inlet_pa", "Pa", "d"}, {"porosity", "-", "d"}, {"height", "m", "d"}, {"Hc_m", "m", "d"},
                         {"time_s", "-", "d"}, {"q_star", "-", ""}, {"q_star", "-", "d"}}};
  const auto bad = check_column_names({&old});
  std::string all;
  for (const auto& b : bad) all += b + "\n";
  // p_inlet_pa, height: no unit suffix; porosity: no definition; Hc_m: upper case; time_s: a unit
  // suffix on a dimensionless column; q_star: an empty definition, then twice
  EXPECT_EQ(bad.size(), 7u) << all;
}

TEST(Columns, EveryTableHasUniqueNamesAndDefinitions) {
  ASSERT_EQ(columns::all().size(), 15u) << "ten CSV tables (levels, series, measure, fields, deposit, 4 analytic, permeability) and five VTK files";
  for (const ColumnTable* t : columns::all()) {
    std::set<std::string> names;
    for (const auto& c : t->columns) {
      EXPECT_TRUE(names.insert(std::string(c.name)).second) << t->file << ": " << c.name << " twice";
      EXPECT_FALSE(c.definition.empty()) << t->file << ": " << c.name;
    }
    EXPECT_EQ(t->names().size(), t->columns.size());
  }
  const std::string md = columns_markdown();
  EXPECT_NE(md.find("| `p_inlet_Pa` | Pa |"), std::string::npos) << "the Markdown dictionary lists p_inlet_Pa";
}
