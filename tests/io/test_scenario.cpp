#include <gtest/gtest.h>

#include "io/scenario.hpp"

using namespace fluidize;

namespace {
Schema schema() {
  return {{"fluid", "Pore fluid",
           {real_param("fluid.viscosity", "Pa.s", 0.0183, 0.0, 10.0, "dynamic viscosity mu", true),
            int_param("fluid.steps", 10, 1, 1000, "steps")}},
          {"injection", "Inlet",
           {string_param("injection.shape", "band", {"band", "disc"}, "aperture shape"),
            ParamSpec{}}}};
}
Schema fixed() {
  auto s = schema();
  s[1].params.pop_back();
  auto levels = real_param("injection.levels", "-", 0, 0, 1, "q* levels");
  levels.kind = ParamSpec::Kind::RealArray;
  s[1].params.push_back(levels);
  return s;
}
std::string message_of(const std::string& text) {
  try {
    (void)io::Scenario::from_string(text, "run.toml", fixed());
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Scenario, DefaultsAndValues) {
  const auto s = io::Scenario::from_string("[fluid]\nviscosity = 1e-3\n[injection]\nlevels=[0.1, 0.2]\n",
                                           "run.toml", fixed());
  EXPECT_DOUBLE_EQ(s.real("fluid.viscosity"), 1e-3);
  EXPECT_EQ(s.integer("fluid.steps"), 10) << "absent key takes its default";
  EXPECT_EQ(s.str("injection.shape"), "band");
  EXPECT_EQ(s.reals("injection.levels").size(), 2u);
  EXPECT_TRUE(s.given("fluid.viscosity"));
  EXPECT_FALSE(s.given("fluid.steps"));
}

TEST(Scenario, ErrorsNameFileKeyValueAndRange) {
  EXPECT_EQ(message_of("[fluid]\nviscosity = -1.0\n"),
            "run.toml: fluid.viscosity = -1.0: must be a finite number in (0, 10] Pa.s");
  EXPECT_EQ(message_of("[fluid]\nviscosty = 1.0\n"),
            "run.toml: fluid.viscosty = 1.0: unknown key (see --help-scenario for the accepted keys)");
  EXPECT_EQ(message_of("[injection]\nshape = \"square\"\n"),
            "run.toml: injection.shape = \"square\": must be one of band|disc");
  EXPECT_EQ(message_of("[fluid]\nsteps = 2.5\n"),
            "run.toml: fluid.steps = 2.5: must be an integer in [1, 1000]");
  EXPECT_NE(message_of("viscosity = 1.0\n").find("did you mean fluid.viscosity"), std::string::npos)
      << "a key in the wrong table gets a hint";
  EXPECT_NE(message_of("[fluid\n").find("TOML syntax error"), std::string::npos);
  EXPECT_NE(message_of("[fluid]\nviscosity = nan\n").find("must be a finite number"), std::string::npos)
      << "NaN refused";
}
