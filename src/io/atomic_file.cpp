#include "io/atomic_file.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "core/error.hpp"

namespace fluidize::io {

AtomicFile::AtomicFile(std::filesystem::path target) : target_(std::move(target)) {
  temp_ = target_;
  temp_ += fmt::format(".tmp{}", static_cast<long>(getpid()));
  out_.open(temp_, std::ios::binary | std::ios::trunc);
  if (!out_) throw std::runtime_error(fmt::format("cannot open {} for writing", temp_.string()));
  out_.precision(17);
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::error_code ec;
    std::filesystem::remove(temp_, ec);
  }
}

void AtomicFile::commit() {
  out_.flush();
  if (!out_) throw std::runtime_error(fmt::format("write error on {}", temp_.string()));
  out_.close();
  std::error_code ec;
  std::filesystem::rename(temp_, target_, ec);
  if (ec)
    throw std::runtime_error(
        fmt::format("cannot rename {} to {}: {}", temp_.string(), target_.string(), ec.message()));
  committed_ = true;
}

void write_text_atomic(const std::filesystem::path& target, const std::string& text) {
  AtomicFile f(target);
  f.stream() << text;
  f.commit();
}

void write_json_atomic(const std::filesystem::path& target, const nlohmann::json& j) {
  write_text_atomic(target, j.dump(2) + "\n");
}

void ensure_output_dir(const std::filesystem::path& dir, const std::string& option) {
  std::error_code ec;
  if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec))
    throw bad_input("option", option, dir.string(), "must be a folder (it names a file)");
  std::filesystem::create_directories(dir, ec);
  if (ec || access(dir.c_str(), W_OK) != 0)
    throw bad_input("option", option, dir.string(), "must be a writable folder");
}

}  // namespace fluidize::io
