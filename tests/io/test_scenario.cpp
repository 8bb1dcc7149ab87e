#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "io/scenario.hpp"

using namespace fluidize;

namespace {
// A small schema: fluid.viscosity, fluid.steps, injection.shape, injection.levels, injection.file.
const ParamSection& fluid_section() {
  static const ParamSection s{
      "fluid", "Pore fluid",
      {real_param("fluid.viscosity", "Pa.s", 0.0183, 0.0, 10.0, "dynamic viscosity mu", true),
       int_param("fluid.steps", 10, 1, 1000, "steps")}};
  return s;
}
const ParamSection& injection_section() {
  static const ParamSection s = [] {
    auto levels = real_param("injection.levels", "-", 0, 0, 1, "q* levels");
    levels.kind = ParamSpec::Kind::RealArray;
    auto file = string_param("injection.file", "", {}, "a file");
    file.path = true;
    return ParamSection{"injection", "Inlet",
                        {string_param("injection.shape", "band", {"band", "disc"}, "aperture shape"), levels, file}};
  }();
  return s;
}
Schema fixed() { return {&fluid_section(), &injection_section()}; }

std::string message_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    (void)io::Scenario::from_string(text, "run.toml", fixed(), sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

/// A fresh folder under the build tree for scenario files.
std::filesystem::path scratch(const char* name) {
  const auto d = std::filesystem::path(FLUIDIZE_BINARY_DIR) / "tests/io/scenarios" / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}
void write(const std::filesystem::path& f, const std::string& text) {
  std::filesystem::create_directories(f.parent_path());
  std::ofstream(f) << text;
}
std::string load_message(const std::filesystem::path& f, const std::vector<std::string>& sets = {}) {
  try {
    (void)io::Scenario(f, fixed(), sets);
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
            "run.toml: fluid.viscosty = 1.0: unknown key (did you mean fluid.viscosity?)")
      << "a misspelt key gets the nearest accepted key (edit distance 1)";
  EXPECT_EQ(message_of("[fluid]\nfoo_bar_baz = 1.0\n"),
            "run.toml: fluid.foo_bar_baz = 1.0: unknown key (see --help-scenario for the accepted keys)")
      << "no suggestion when no key is close";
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

TEST(Scenario, NumbersInMessagesAreShortestRoundTrip) {
  EXPECT_EQ(message_of("[fluid]\nviscosity = 20.2\n"),
            "run.toml: fluid.viscosity = 20.2: must be a finite number in (0, 10] Pa.s")
      << "20.2, not 20.199999999999999";
  EXPECT_EQ(format_number(0.2), "0.2");
  EXPECT_EQ(format_number(0.1 + 0.2), "0.30000000000000004") << "distinct doubles stay distinct";
  EXPECT_EQ(format_number(1e-10), "1e-10");
  const auto s = io::Scenario::from_string("[fluid]\nviscosity = 0.2\n", "run.toml", fixed());
  EXPECT_EQ(s.error("fluid.viscosity", "rule").what(), std::string("run.toml: fluid.viscosity = 0.2: rule"));
}

TEST(Scenario, SetOverridesFileAndIsNamedInErrors) {
  const auto s = io::Scenario::from_string("[fluid]\nviscosity = 1e-3\n", "run.toml", fixed(),
                                           {"fluid.viscosity=2e-2", "injection.shape=disc", "injection.levels=[0.5]"});
  EXPECT_DOUBLE_EQ(s.real("fluid.viscosity"), 2e-2) << "--set replaces the file's value";
  EXPECT_EQ(s.str("injection.shape"), "disc") << "text that is not TOML is a string";
  ASSERT_EQ(s.reals("injection.levels").size(), 1u);
  EXPECT_EQ(s.origin("fluid.viscosity"), "--set");
  EXPECT_EQ(s.origin("fluid.steps"), "run.toml") << "a default is the scenario file's";
  EXPECT_EQ(message_of("", {"fluid.viscosty=1"}),
            "--set: fluid.viscosty = 1: unknown key (did you mean fluid.viscosity?)")
      << "--set of an unknown key names --set and suggests the nearest key";
  EXPECT_EQ(message_of("", {"fluid.viscosity=-3"}), "--set: fluid.viscosity = -3: must be a finite number in (0, 10] Pa.s");
  EXPECT_NE(message_of("", {"viscosity"}).find("must be section.key=value"), std::string::npos);
}

TEST(Scenario, ExtendsChainOfThreeFiles) {
  const auto d = scratch("chain");
  write(d / "bases/base.toml", "[fluid]\nviscosity = 1.0\nsteps = 5\n[injection]\nfile = \"data/p.csv\"\n");
  write(d / "bases/middle.toml", "extends = \"base.toml\"\n[fluid]\nviscosity = 2.0\n[injection]\nshape = \"disc\"\n");
  write(d / "top.toml", "extends = \"bases/middle.toml\"\n[fluid]\nviscosity = 3.0\n");
  const io::Scenario s(d / "top.toml", fixed(), {"fluid.steps=7"});
  EXPECT_DOUBLE_EQ(s.real("fluid.viscosity"), 3.0) << "the file named on the command line wins";
  EXPECT_EQ(s.str("injection.shape"), "disc") << "from the middle file";
  EXPECT_EQ(s.integer("fluid.steps"), 7) << "--set wins over every file";
  EXPECT_EQ(std::filesystem::path(s.str("injection.file")), (d / "bases/data/p.csv").lexically_normal())
      << "a path is relative to the file that writes it";
  EXPECT_EQ(s.origin("injection.shape"), (d / "bases/middle.toml").string());
  ASSERT_EQ(s.files().size(), 3u);
  EXPECT_EQ(s.files()[0], (d / "top.toml").string()) << "files: the scenario first, then its bases";
  EXPECT_EQ(s.files()[2], (d / "bases/base.toml").string());
  const auto rec = s.record();
  EXPECT_EQ(rec["values"]["fluid.viscosity"], 3.0) << "record: every key with its merged value";
  EXPECT_EQ(rec["values"].size(), 5u);
  EXPECT_EQ(rec["set"][0], "fluid.steps=7");
  EXPECT_EQ(rec["files"].size(), 3u);
}

TEST(Scenario, ExtendsCycleIsRefusedNamingBothFiles) {
  const auto d = scratch("cycle");
  write(d / "a.toml", "extends = \"b.toml\"\n[fluid]\nviscosity = 1.0\n");
  write(d / "b.toml", "extends = \"a.toml\"\n");
  const std::string m = load_message(d / "a.toml");
  EXPECT_NE(m.find((d / "b.toml").string() + ": extends = \"a.toml\": is a cycle"), std::string::npos) << m;
  EXPECT_NE(m.find((d / "a.toml").string() + " -> " + (d / "b.toml").string() + " -> " + (d / "a.toml").string()),
            std::string::npos)
      << "the message names both files of the cycle: " << m;
  write(d / "self.toml", "extends = \"self.toml\"\n");
  EXPECT_NE(load_message(d / "self.toml").find("is a cycle"), std::string::npos) << "a file extending itself";
  write(d / "lost.toml", "extends = \"nowhere.toml\"\n");
  EXPECT_NE(load_message(d / "lost.toml").find("lost.toml: extends = \"nowhere.toml\": must name a readable TOML file"),
            std::string::npos);
}

TEST(Scenario, ErrorFromABaseFileNamesTheBaseFile) {
  const auto d = scratch("origin");
  write(d / "base.toml", "[fluid]\nviscosity = 50.0\nsteps = 0\n");
  write(d / "child.toml", "extends = \"base.toml\"\n[fluid]\nsteps = 3\n");
  EXPECT_EQ(load_message(d / "child.toml"),
            (d / "base.toml").string() + ": fluid.viscosity = 50.0: must be a finite number in (0, 10] Pa.s")
      << "the key set in the base file is reported against the base file";
  EXPECT_EQ(load_message(d / "child.toml", {"fluid.viscosity=5"}), "")
      << "validation runs on the merged scenario: the base's bad values are overridden";
  write(d / "typo.toml", "[fluid]\nviscosty = 1.0\n");
  write(d / "uses_typo.toml", "extends = \"typo.toml\"\n");
  EXPECT_EQ(load_message(d / "uses_typo.toml"),
            (d / "typo.toml").string() + ": fluid.viscosty = 1.0: unknown key (did you mean fluid.viscosity?)");
}

TEST(Scenario, KeyDistanceCountsEditsAndSwaps) {
  EXPECT_EQ(io::key_distance("fluid.viscosty", "fluid.viscosity"), 1u) << "one deletion";
  EXPECT_EQ(io::key_distance("deposit.frictoin_deg", "deposit.friction_deg"), 1u) << "one swap of neighbours";
  EXPECT_EQ(io::key_distance("abc", "abc"), 0u);
  EXPECT_EQ(io::key_distance("", "abc"), 3u);
}

TEST(Scenario, NonAsciiOutsideStringsIsASyntaxError) {
  // found by bench/fuzz/run (tests/io/fuzz_cases/scenario/toml_unreachable_U+01FA): these two bytes
  // made Debian's toml++ reach an unreachable point (undefined behaviour, UBSan)
  EXPECT_EQ(message_of("\xC7\xBA"), "run.toml: line 1 column 1: TOML syntax error: a character outside the ASCII "
                                    "set is allowed only in strings and comments");
  EXPECT_NE(message_of("[fluid]\nviscosit\xC3\xA9 = 1.0\n").find("line 2 column 9"), std::string::npos);
  EXPECT_EQ(message_of("# d\xC3\xA9j\xC3\xA0 vu\n[injection]\nfile = \"caf\xC3\xA9.csv\" # \xC3\xA9\n"), "")
      << "non-ASCII in comments and strings is fine";
  EXPECT_EQ(message_of("", {"injection.file=caf\xC3\xA9.csv"}), "") << "--set text with non-ASCII is a string";
}
