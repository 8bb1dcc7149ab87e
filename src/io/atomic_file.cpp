#include "io/atomic_file.hpp"

#include <fmt/format.h>
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <nlohmann/json.hpp>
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

}  // namespace fluidize::io
