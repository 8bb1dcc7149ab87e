// Checkpoint files (io/checkpoint.hpp): the CRC-32 against its published check value, the
// round trip, and the refusals of a truncated, corrupted or foreign file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/error.hpp"
#include "core/version.hpp"
#include "io/checkpoint.hpp"

namespace fluidize::io {
namespace {

std::filesystem::path temp_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("fluidize_test_checkpoint_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void spit(const std::filesystem::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

Checkpoint sample() {
  Checkpoint c;
  c.version = kVersion;
  c.scenario = {{"values", {{"fluid.viscosity", 0.0183}, {"schedule.levels", {1e-4, 2e-4}}}}};
  c.scenario_hash = scenario_hash(c.scenario);
  c.state = std::string("state\0with\0zeros", 16) + std::string(1000, 'x');
  return c;
}

TEST(Checkpoint, Crc32HasItsCheckValue) {
  // the check value of CRC-32/ISO-HDLC (zlib's crc32): "123456789" -> 0xCBF43926
  EXPECT_EQ(crc32("123456789"), 0xCBF43926u) << "CRC-32 of the standard check string";
  EXPECT_EQ(crc32(""), 0u) << "CRC-32 of nothing";
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ull) << "FNV-1a 64 offset basis";
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cull) << "FNV-1a 64 of a (published test vector)";
}

TEST(Checkpoint, RoundTripKeepsEveryField) {
  const auto d = temp_dir("roundtrip");
  const Checkpoint c = sample();
  const std::size_t bytes = write_checkpoint(d / kCheckpointName, c);
  EXPECT_EQ(bytes, std::filesystem::file_size(d / kCheckpointName)) << "bytes written = file size";
  const Checkpoint r = read_checkpoint(d / kCheckpointName);
  EXPECT_EQ(r.format, kCheckpointFormat);
  EXPECT_EQ(r.version, kVersion);
  EXPECT_EQ(r.scenario, c.scenario);
  EXPECT_EQ(r.scenario_hash, c.scenario_hash);
  EXPECT_EQ(r.state, c.state) << "the state comes back byte for byte";
  for (const auto& e : std::filesystem::directory_iterator(d))
    EXPECT_EQ(e.path().filename(), kCheckpointName) << "no temporary left beside the checkpoint";
}

TEST(Checkpoint, TruncatedCorruptedOrForeignFilesAreRefused) {
  const auto d = temp_dir("refused");
  const auto f = d / kCheckpointName;
  write_checkpoint(f, sample());
  const std::string good = slurp(f);
  auto refused = [&](const std::string& data, const std::string& words, const std::string& what) {
    spit(f, data);
    try {
      (void)read_checkpoint(f);
      ADD_FAILURE() << what << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << what << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find(f.string()), std::string::npos) << what << " names the file";
    }
  };
  for (const std::size_t keep : {std::size_t{0}, std::size_t{10}, good.size() / 2, good.size() - 1})
    refused(good.substr(0, keep), "truncated", "a checkpoint cut to " + std::to_string(keep) + " bytes");
  for (const std::size_t at : {std::size_t{9}, good.size() / 2, good.size() - 2}) {
    std::string bad = good;
    bad[at] = static_cast<char>(bad[at] ^ 0x01);
    refused(bad, at < 8 ? "magic" : "CRC-32", "one flipped bit at byte " + std::to_string(at));
  }
  std::string foreign = good;
  foreign[0] = 'X';
  refused(foreign, "magic", "a file without the magic");
  // another build's checkpoint (a valid file, another version): refused naming both versions
  Checkpoint old = sample();
  old.version = "0.0.1-other";
  write_checkpoint(f, old);
  try {
    (void)read_checkpoint(f);
    ADD_FAILURE() << "another version's checkpoint was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("0.0.1-other"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(kVersion), std::string::npos) << e.what();
  }
}

TEST(Checkpoint, FirstDifferenceNamesTheKeyAndBothValues) {
  const nlohmann::json a = {{"values", {{"a.x", 1.0}, {"b.y", "band"}, {"c.z", 3}}}};
  nlohmann::json b = a;
  EXPECT_FALSE(first_difference(a, b)) << "equal records";
  b["values"]["b.y"] = "disc";
  b["values"]["c.z"] = 4;
  const auto d = first_difference(a, b);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->key, "b.y") << "the first differing key in key order";
  EXPECT_EQ(d->recorded, "band");
  EXPECT_EQ(d->given, "disc");
  EXPECT_EQ(first_difference(a, b, {"b.y"})->key, "c.z") << "an ignored key is skipped";
  b["values"].erase("c.z");
  EXPECT_EQ(first_difference(a, b, {"b.y"})->given, "(absent)") << "a key missing on one side";
}

}  // namespace
}  // namespace fluidize::io
