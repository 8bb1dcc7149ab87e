// `fluidize analytic ...` from the outside: exit status, messages, outputs.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace fs = std::filesystem;

namespace {

struct CliRun {
  int status;
  std::string out;  // stdout + stderr
};

CliRun run(const std::string& args) {
  const std::string cmd = std::string(FLUIDIZE_BINARY_DIR) + "/fluidize " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (p && fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int st = p ? pclose(p) : -1;
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(FLUIDIZE_BINARY_DIR) / "test_analytic_cli" / name;
  fs::remove_all(d);
  return d;
}

void expect_bad(const std::string& args, const std::string& option, const std::string& value,
                const std::string& range, const fs::path& out) {
  const CliRun r = run(args + " --out " + out.string());
  EXPECT_EQ(r.status, 2) << "exit status 2 for bad input: " << args << "\n" << r.out;
  EXPECT_NE(r.out.find(option), std::string::npos) << "message names the option " << option << ": " << r.out;
  EXPECT_NE(r.out.find(value), std::string::npos) << "message names the value " << value << ": " << r.out;
  if (!range.empty()) {
    EXPECT_NE(r.out.find(range), std::string::npos) << "message names the range: " << r.out;
  }
  EXPECT_FALSE(fs::exists(out)) << "nothing written on bad input: " << args;
}

}  // namespace

TEST(AnalyticCli, BadValuesExit2BeforeWriting) {
  const fs::path out = fresh_dir("bad");
  expect_bad("analytic field --aperture 0 --qk 1", "--aperture", "0", "(0, 1]", out);
  expect_bad("analytic field --aperture 1.5 --qk 1", "--aperture", "1.5", "(0, 1]", out);
  expect_bad("analytic field --aperture nan --qk 1", "--aperture", "nan", "(0, 1]", out);
  expect_bad("analytic field --aperture 0.1 --aspect -0.6 --qk 1", "--aspect", "-0.6", "[0.02, 50]", out);
  expect_bad("analytic field --aperture 0.1 --qk 1 --bogus 3", "--bogus", "3", "", out);
  expect_bad("analytic diagram --aspect -1", "--aspect", "-1", "[0.02, 50]", out);
  expect_bad("analytic cavity --geometry disc --orifice 0.5", "--orifice", "0.5", "(0, 0.08)", out);
  const CliRun r = run("analytic thresholds --aperture 0");
  EXPECT_EQ(r.status, 2) << "thresholds: a* = 0 refused\n" << r.out;
}

TEST(AnalyticCli, HelpListsUnitsAndRanges) {
  for (const char* verb : {"field", "thresholds", "diagram", "cavity"}) {
    const CliRun r = run(std::string("analytic ") + verb + " --help");
    EXPECT_EQ(r.status, 0) << verb << " --help";
    EXPECT_NE(r.out.find("(0, 1]"), std::string::npos) << verb << " --help shows the a* range";
  }
  EXPECT_NE(run("analytic cavity --help").out.find("[m]"), std::string::npos) << "cavity --help shows units";
}

TEST(AnalyticCli, FieldWritesCsvAndJson) {
  const fs::path out = fresh_dir("field");
  const CliRun r = run("analytic field --aperture 0.1 --aspect 0.6 --qk 1 --nx 11 --ny 6 --json --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.out;
  std::ifstream csv(out / "field.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "x_star,y_star,p_star,sigma_star") << "field.csv columns";
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 66) << "nx * ny rows";
  const auto j = nlohmann::json::parse(std::ifstream(out / "field.json"));
  EXPECT_NEAR(j.at("qk_star").get<double>(), 1.0, 1e-15) << "summary echoes q*_k";
  EXPECT_GT(j.at("inlet_p_star").get<double>(), 0.6) << "inlet p* above the homogeneous value H/l";
}

TEST(AnalyticCli, ThresholdsJson) {
  const CliRun r = run("analytic thresholds --aperture 1 --aspect 0.5 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j.at("cavity_qk_star").get<double>(), 2.0, 1e-9) << "a* = 1: q*_k = l/H";
  EXPECT_NEAR(j.at("chimney_qk_star").get<double>(), 2.0, 1e-9) << "a* = 1: q*_k = l/H";
}
