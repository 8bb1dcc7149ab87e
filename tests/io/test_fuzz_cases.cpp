// Replays every file of tests/io/fuzz_cases/ (the inputs bench/fuzz/run found, and hand-made
// hostile ones) through every reader of user files: the scenario reader with the deposit and the
// inject schemas and their rules between keys, the fluidize packing v1 reader and the YADE
// `x y z r` reader. Each input must end in values or in an InputError (exit 2 at the command line):
// a crash, a sanitizer finding (scripts/test --sanitize) or any other exception fails.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <typeinfo>
#include <vector>

#include "core/error.hpp"
#include "coupling/config.hpp"
#include "dem/deposit.hpp"
#include "io/packing_file.hpp"
#include "io/scenario.hpp"

using namespace fluidize;
namespace fs = std::filesystem;

namespace {

/// Every regular file under tests/io/fuzz_cases (all kinds: a case found for one reader is a
/// hostile input for the others too), sorted.
std::vector<fs::path> cases() {
  std::vector<fs::path> out;
  const fs::path root = fs::path(FLUIDIZE_SOURCE_DIR) / "tests/io/fuzz_cases";
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

std::string text_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Runs `read` on each case: refused (InputError) or accepted, nothing else. Returns the counts.
template <class Read>
std::pair<int, int> replay(const char* reader, Read read) {
  const auto all = cases();
  EXPECT_GE(all.size(), 5u) << "the corpus tests/io/fuzz_cases is there";
  int refused = 0, accepted = 0;
  for (const auto& p : all) {
    try {
      read(p);
      ++accepted;
    } catch (const InputError&) {
      ++refused;
    } catch (const std::exception& e) {
      ADD_FAILURE() << reader << " on " << p << ": " << typeid(e).name() << " '" << e.what()
                    << "' instead of an InputError (bad input must be refused as such)";
    }
  }
  std::printf("%s: %d case(s) refused, %d accepted\n", reader, refused, accepted);
  return {refused, accepted};
}

}  // namespace

TEST(FuzzCases, ScenarioReaderRefusesOrAccepts) {
  const Schema& dep = dem::deposit_schema();
  const Schema& inj = coupling::inject_schema();
  replay("scenario (deposit)", [&](const fs::path& p) {
    const auto sc = io::Scenario::from_string(text_of(p), p.filename().string(), dep, {}, p.parent_path());
    (void)dem::deposit_params(sc);
    (void)sc.record().dump();
  });
  replay("scenario (inject)", [&](const fs::path& p) {
    const auto sc = io::Scenario::from_string(text_of(p), p.filename().string(), inj, {}, p.parent_path());
    (void)coupling::read_inject_config(sc);
    (void)sc.record().dump();
  });
}

TEST(FuzzCases, PackingReadersRefuseOrAccept) {
  replay("packing v1", [](const fs::path& p) { (void)io::read_packing(p); });
  replay("x y z r", [](const fs::path& p) { (void)io::read_xyzr_text(p, 'z', 0.2, 0.1); });
  replay("x y z r (up y)", [](const fs::path& p) { (void)io::read_xyzr_text(p, 'y', 1e-3, 1e3); });
}
