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
// CheckpointWriter does that last part (write, fsync, rename) on a thread of its own, so that a
// run goes on while the disk syncs.
#pragma once

#include <cstdint>
#include <exception>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <thread>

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

/// CRC-32 (reflected polynomial 0xEDB88320, initial and final xor 0xFFFFFFFF): zlib's crc32,
/// `crc` the value of the bytes before `data` (0 for none).
std::uint32_t crc32(std::string_view data, std::uint32_t crc = 0);
/// FNV-1a 64-bit hash.
std::uint64_t fnv1a64(std::string_view data);
/// The hash a checkpoint records for a scenario record (of its "values").
std::uint64_t scenario_hash(const nlohmann::json& record);

/// The bytes of the checkpoint file of `c` (the layout at the top of this file), checksum last.
std::string encode_checkpoint(const Checkpoint& c);
/// Writes encoded bytes atomically to `path`: the temporary, fsync, rename, the folder's fsync.
/// Throws std::runtime_error naming the file and the reason (e.g. "No space left on device"); the
/// temporary is then removed and the previous checkpoint is untouched.
void commit_checkpoint(const std::filesystem::path& path, const std::string& bytes);
/// encode_checkpoint() then commit_checkpoint(). Returns the bytes written.
std::size_t write_checkpoint(const std::filesystem::path& path, const Checkpoint& c);

/// Checkpoints written in the background: submit() encodes on the caller's thread (the state is
/// copied into the bytes, so the run may change right after), waits for the write before it, then
/// hands the bytes to a thread that commits them (commit_checkpoint) and returns. One write is in
/// flight at most. A failed write is thrown (std::runtime_error, as commit_checkpoint's) by the next
/// submit() or by wait(); call wait() before relying on the file (an interrupted run's last
/// checkpoint, or before removing it). The destructor waits too and drops an error (the run is
/// already ending by another exception then).
class CheckpointWriter {
 public:
  CheckpointWriter() = default;
  CheckpointWriter(const CheckpointWriter&) = delete;
  CheckpointWriter& operator=(const CheckpointWriter&) = delete;
  ~CheckpointWriter();
  /// Returns the size of the file being written.
  std::size_t submit(const std::filesystem::path& path, const Checkpoint& c);
  /// Waits for the write in flight; throws its error, if any.
  void wait();
  /// Wall seconds the background thread spent in its writes so far (finished writes).
  [[nodiscard]] double background_seconds() const { return background_s_; }

 private:
  std::thread thread_;
  std::exception_ptr error_;
  double last_s_ = 0.0;  // written by the thread, read after its join
  double background_s_ = 0.0;
};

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
