#include "io/atomic_file.hpp"

#include <fmt/format.h>
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <vector>
#include <stdexcept>

#include "core/error.hpp"

namespace fluidize::io {

AtomicFile::AtomicFile(std::filesystem::path target) : target_(std::move(target)) {
  temp_ = target_;
  temp_ += fmt::format(".tmp{}", static_cast<long>(getpid()));
  out_.precision(17);
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ec;
    std::filesystem::remove(temp_, ec);
  }
}

void AtomicFile::commit() {
  const std::string text = out_.str();
  auto fail = [&](int err) {
    std::error_code ec;
    std::filesystem::remove(temp_, ec);
    committed_ = true;  // nothing left to remove
    throw std::runtime_error(fmt::format("cannot write {}: {}", target_.string(), std::strerror(err)));
  };
  const int fd = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail(errno);
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : EIO;
      ::close(fd);
      fail(err);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) fail(errno);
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

std::size_t remove_stale_temporaries(const std::filesystem::path& dir) {
  std::size_t n = 0;
  std::error_code ec;
  for (auto it = std::filesystem::recursive_directory_iterator(dir, ec); !ec && it != std::filesystem::end(it);
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const auto pos = name.rfind(".tmp");
    if (pos == std::string::npos || pos + 4 == name.size()) continue;
    if (name.find_first_not_of("0123456789", pos + 4) != std::string::npos) continue;
    std::error_code rm;
    if (std::filesystem::remove(it->path(), rm)) ++n;
  }
  return n;
}

/// What a run of fluidize writes in its folder (inject and deposit), by name or prefix.
bool is_run_output(const std::string& name) {
  static const char* exact[] = {"levels.csv", "series.csv", "summary.json", "packing.csv", "particles.pvd",
                                "network.pvd", "pores.pvd", "measure", "snapshots", "vtk", "inject_pq.png",
                                "inject_pqk.png", "inject_series.png", "checkpoint.bin"};
  for (const char* e : exact)
    if (name == e) return true;
  auto ends = [&](const char* suffix) {
    const std::size_t n = std::strlen(suffix);
    return name.size() > n && name.compare(name.size() - n, n, suffix) == 0;
  };
  for (const char* prefix : {"particles_", "network_"})
    if (name.rfind(prefix, 0) == 0 && ends(".vtp")) return true;
  if (name.rfind("pores_", 0) == 0 && ends(".vtu")) return true;
  const auto pos = name.rfind(".tmp");
  return pos != std::string::npos && pos + 4 < name.size() &&
         name.find_first_not_of("0123456789", pos + 4) == std::string::npos;
}

void check_run_dir(const std::filesystem::path& dir, bool force, const std::string& option) {
  std::error_code ec;
  if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec))
    throw bad_input("option", option, dir.string(), "must be a folder (it names a file)");
  if (force || !std::filesystem::is_directory(dir, ec) || std::filesystem::is_empty(dir, ec)) return;
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  std::string held;
  for (std::size_t k = 0; k < names.size() && k < 4; ++k) held += (k ? ", " : "") + names[k];
  if (names.size() > 4) held += fmt::format(", ... ({} entries)", names.size());
  const bool resumable = std::find(names.begin(), names.end(), "checkpoint.bin") != names.end();
  throw bad_input("option", option, dir.string(),
                  fmt::format("is not empty (it holds {}): a new run would mix its files with the old "
                              "ones; give a new folder, {}or --force to replace the run in it", held,
                              resumable ? "--resume to continue the interrupted run in it (it holds its checkpoint.bin), " : ""));
}

void prepare_run_dir(const std::filesystem::path& dir, bool force, const std::string& option) {
  check_run_dir(dir, force, option);
  std::error_code ec;
  if (std::filesystem::is_directory(dir, ec))
    for (const auto& e : std::filesystem::directory_iterator(dir, ec))
      if (is_run_output(e.path().filename().string())) std::filesystem::remove_all(e.path(), ec);
  ensure_output_dir(dir, option);
}

}  // namespace fluidize::io
