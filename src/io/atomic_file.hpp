// Outputs are written to a temporary name beside the target and renamed when complete, so a
// crash or an error never leaves a half-written file and never damages an existing one.
#pragma once

#include <filesystem>
#include <sstream>
#include <string>

#include <nlohmann/json_fwd.hpp>

namespace fluidize::io {

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path target);
  ~AtomicFile();  ///< removes the temporary file unless commit() was called
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// The text goes to memory; commit() writes it to the temporary file with plain write(2), so a
  /// failure is reported with its reason (a full disk: "No space left on device").
  std::ostream& stream() { return out_; }
  /// Writes, closes and renames onto the target. Throws std::runtime_error naming the target and
  /// the reason on I/O failure (the temporary is removed).
  void commit();
  [[nodiscard]] const std::filesystem::path& target() const { return target_; }

 private:
  std::filesystem::path target_, temp_;
  std::ostringstream out_;
  bool committed_ = false;
};

void write_text_atomic(const std::filesystem::path& target, const std::string& text);
/// Pretty-printed JSON (2-space indent) with a trailing newline.
void write_json_atomic(const std::filesystem::path& target, const nlohmann::json& j);
/// Creates `dir` (and parents); throws InputError naming `option` if it is not a writable folder.
void ensure_output_dir(const std::filesystem::path& dir, const std::string& option = "--out");

/// Removes the temporaries AtomicFile leaves when a process is killed before its rename
/// (`NAME.tmp<pid>`) in `dir` and its subfolders; returns how many.
std::size_t remove_stale_temporaries(const std::filesystem::path& dir);

/// True for a name a run writes in its folder (levels.csv, particles_NNNN.vtp, checkpoint.bin, a
/// NAME.tmp<pid> temporary, ...): what --force removes and nothing else.
bool is_run_output(const std::string& name);

/// The output folder of a run: created when missing; an existing non-empty folder is refused
/// (InputError naming `option`, what it holds, and --force) unless `force`, which removes the
/// files a run writes (the patterns `run_outputs` lists, their temporaries) and nothing else.
void prepare_run_dir(const std::filesystem::path& dir, bool force, const std::string& option = "--out");
/// The refusal of prepare_run_dir alone (nothing removed or created): for the checks before any work.
void check_run_dir(const std::filesystem::path& dir, bool force, const std::string& option = "--out");

}  // namespace fluidize::io
