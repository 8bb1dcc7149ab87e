// Checkpoint files (io/checkpoint.hpp): the CRC-32 against its published check value, the
// round trip, and the refusals of a truncated, corrupted or foreign file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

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

TEST(Checkpoint, Crc32InPiecesEqualsTheWholeAndTheBytewiseSum) {
  // the incremental form: crc(a + b) = crc32(b, crc32(a)); and against the bitwise definition
  // (reflected polynomial 0xEDB88320) on a buffer with every byte value
  std::string data;
  for (int k = 0; k < 3000; ++k) data.push_back(static_cast<char>((k * 131 + 7) & 0xFF));
  std::uint32_t bitwise = 0xFFFFFFFFu;
  for (const char ch : data) {
    bitwise ^= static_cast<unsigned char>(ch);
    for (int b = 0; b < 8; ++b) bitwise = (bitwise & 1u) ? 0xEDB88320u ^ (bitwise >> 1) : bitwise >> 1;
  }
  bitwise ^= 0xFFFFFFFFu;
  EXPECT_EQ(crc32(data), bitwise) << "CRC-32 = the bit-by-bit division by 0xEDB88320";
  const std::string_view v(data);
  EXPECT_EQ(crc32(v.substr(1234), crc32(v.substr(0, 1234))), bitwise) << "crc32(b, crc32(a)) = crc32(a + b)";
}

TEST(Checkpoint, BackgroundWriterLeavesTheSameFileAndReportsAFailedWrite) {
  const auto d = temp_dir("writer");
  Checkpoint c = sample();
  const std::string direct = encode_checkpoint(c);
  {
    CheckpointWriter w;
    EXPECT_EQ(w.submit(d / kCheckpointName, c), direct.size()) << "submit returns the file size";
    c.state += "changed after submit";  // the writer holds its own bytes
    w.wait();
    EXPECT_EQ(slurp(d / kCheckpointName), direct) << "the background write = encode_checkpoint's bytes";
    (void)w.submit(d / kCheckpointName, c);  // a second one replaces the first
    w.wait();
    EXPECT_EQ(read_checkpoint(d / kCheckpointName).state, c.state) << "the second checkpoint is the file";
    EXPECT_GE(w.background_seconds(), 0.0);
  }
  for (const auto& e : std::filesystem::directory_iterator(d))
    EXPECT_EQ(e.path().filename(), kCheckpointName) << "no temporary left beside the checkpoint";
  // a folder that does not exist: the write fails on the thread and wait() throws it, naming the file
  CheckpointWriter w;
  const auto missing = d / "no_such_folder" / kCheckpointName;
  (void)w.submit(missing, c);
  try {
    w.wait();
    FAIL() << "a write into a missing folder must fail";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(w.wait()) << "the error is thrown once";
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
