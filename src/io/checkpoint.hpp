// Checkpoint files of an injection run (`checkpoint.bin` in its --out folder), from which
// `fluidize inject --resume` continues.
//
// Layout (format version kCheckpointFormat; integers little-endian, as the machine's):
//   8 bytes  magic "FLZCKPT1"
//   u32      format version
//   u64 + n  fluidize version that wrote it (the state is this build's memory layout: another
//            version refuses it)
//   u64      scenario hash (FNV-1a 64 of the scenario's values as JSON)
//   u64 + n  the scenario record (JSON text, io::Scenario::record())
//   u64 + n  the run state (coupling: loop, models, measures, tables)
//   u32      CRC-32 (IEEE 802.3, the zlib/PNG polynomial) of every byte before it
// Written to `checkpoint.bin.tmp<pid>`, fsync'ed, renamed over the previous checkpoint, then the
// folder is fsync'ed: the previous checkpoint stays whole until the new one is.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

namespace fluidize::io {

// 1: first layout; 2: the run state also holds the pore solver's fill-reducing ordering (kept
// across remeshes, so a resumed factor needs it to stay bit for bit).
inline constexpr std::uint32_t kCheckpointFormat = 4;  // 4: the solve's carried product (2026-12-24)
inline constexpr const char* kCheckpointName = "checkpoint.bin";

struct Checkpoint {
  std::uint32_t format = kCheckpointFormat;
  std::string version;          ///< fluidize version that wrote it
  std::uint64_t scenario_hash = 0;
  nlohmann::json scenario;      ///< the scenario record
  std::string state;            ///< the run state (opaque here)
};

/// CRC-32 (reflected polynomial 0xEDB88320, initial and final xor 0xFFFFFFFF).
std::uint32_t crc32(std::string_view data, std::uint32_t crc = 0);
/// FNV-1a 64-bit hash.
std::uint64_t fnv1a64(std::string_view data);
/// The hash a checkpoint records for a scenario record (of its "values").
std::uint64_t scenario_hash(const nlohmann::json& record);

/// Writes `c` atomically to `path` (see the top of this file). Returns the bytes written.
/// Throws std::runtime_error naming the file and the reason (e.g. "No space left on device").
std::size_t write_checkpoint(const std::filesystem::path& path, const Checkpoint& c);

/// Reads and verifies a checkpoint: size, checksum, magic, format version, fluidize version,
/// scenario hash. Any failure throws InputError naming the file and what is wrong ("truncated or
/// corrupted: checksum ..."); nothing of a refused file is returned.
Checkpoint read_checkpoint(const std::filesystem::path& path);

/// The first key whose value differs between two scenario records ("values" maps), in key order,
/// with both values as text; nullopt when they agree. Keys in `ignore` are skipped; two path
/// strings naming the same existing file are equal.
struct KeyDifference {
  std::string key, recorded, given;
};
std::optional<KeyDifference> first_difference(const nlohmann::json& recorded, const nlohmann::json& given,
                                              const std::vector<std::string>& ignore = {});

}  // namespace fluidize::io
