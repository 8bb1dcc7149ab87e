#include "io/checkpoint.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <utility>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "core/binary.hpp"
#include "core/error.hpp"
#include "core/version.hpp"

namespace fluidize::io {

namespace {

constexpr char kMagic[8] = {'F', 'L', 'Z', 'C', 'K', 'P', 'T', '1'};

void write_all(int fd, const std::string& data, const std::filesystem::path& temp, const std::filesystem::path& target) {
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : EIO;
      ::close(fd);
      std::error_code ec;
      std::filesystem::remove(temp, ec);
      throw std::runtime_error(fmt::format("cannot write {}: {}", target.string(), std::strerror(err)));
    }
    done += static_cast<std::size_t>(n);
  }
}

std::string text_of(const nlohmann::json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

}  // namespace

std::uint32_t crc32(std::string_view data, std::uint32_t crc) {
  // zlib's, which reads several bytes per step (the byte-at-a-time table took 14 ms of a 5.7 MB
  // checkpoint); zlib takes lengths as uInt, so a long buffer goes in pieces
  uLong c = crc;
  const auto* p = reinterpret_cast<const Bytef*>(data.data());
  std::size_t left = data.size();
  constexpr std::size_t kPiece = std::size_t{1} << 30;
  while (left > 0) {
    const std::size_t n = std::min(left, kPiece);
    c = ::crc32(c, p, static_cast<uInt>(n));
    p += n;
    left -= n;
  }
  return static_cast<std::uint32_t>(c);
}

std::uint64_t fnv1a64(std::string_view data) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (const char ch : data) {
    h ^= static_cast<unsigned char>(ch);
    h *= 0x100000001b3ull;
  }
  return h;
}

std::uint64_t scenario_hash(const nlohmann::json& record) {
  return fnv1a64(record.contains("values") ? record["values"].dump() : record.dump());
}

std::string encode_checkpoint(const Checkpoint& c) {
  ByteWriter w;
  for (const char ch : kMagic) w.put(ch);
  w.put<std::uint32_t>(c.format);
  w.put_string(c.version);
  w.put<std::uint64_t>(c.scenario_hash);
  w.put_string(c.scenario.dump());
  w.put_string(c.state);
  const std::uint32_t crc = crc32(w.bytes());
  w.put(crc);
  return w.take();
}

void commit_checkpoint(const std::filesystem::path& path, const std::string& data) {
  const std::filesystem::path temp = path.string() + fmt::format(".tmp{}", ::getpid());
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(fmt::format("cannot write {}: {}", path.string(), std::strerror(errno)));
  write_all(fd, data, temp, path);
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const int err = errno;
    std::error_code ec;
    std::filesystem::remove(temp, ec);
    throw std::runtime_error(fmt::format("cannot write {}: {}", path.string(), std::strerror(err)));
  }
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    std::filesystem::remove(temp, ec);
    throw std::runtime_error(fmt::format("cannot rename {} to {}: {}", temp.string(), path.string(), ec.message()));
  }
  // the rename itself reaches the disk with the folder
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    (void)::fsync(dfd);
    ::close(dfd);
  }
}

std::size_t write_checkpoint(const std::filesystem::path& path, const Checkpoint& c) {
  const std::string data = encode_checkpoint(c);
  commit_checkpoint(path, data);
  return data.size();
}

CheckpointWriter::~CheckpointWriter() {
  if (thread_.joinable()) thread_.join();
}

void CheckpointWriter::wait() {
  if (thread_.joinable()) {
    thread_.join();
    background_s_ += last_s_;
  }
  if (error_) {
    std::exception_ptr e = std::exchange(error_, nullptr);
    std::rethrow_exception(e);
  }
}

std::size_t CheckpointWriter::submit(const std::filesystem::path& path, const Checkpoint& c) {
  std::string data = encode_checkpoint(c);
  wait();
  const std::size_t bytes = data.size();
  thread_ = std::thread([this, path, data = std::move(data)] {
    const auto t0 = std::chrono::steady_clock::now();
    try {
      commit_checkpoint(path, data);
    } catch (...) {
      error_ = std::current_exception();
    }
    last_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  });
  return bytes;
}

Checkpoint read_checkpoint(const std::filesystem::path& path) {
  const std::string file = path.string();
  auto refuse = [&](const std::string& what) {
    return bad_input(file, "checkpoint", "refused",
                     what + "; it was not loaded (resume from another copy, or start over with --force)");
  };
  std::ifstream in(path, std::ios::binary);
  if (!in) throw bad_input(file, "checkpoint", "(unreadable)", "must be a readable checkpoint file");
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  constexpr std::size_t kMin = sizeof(kMagic) + 4 + 8 + 8 + 8 + 8 + 4;
  if (data.size() < kMin) throw refuse(fmt::format("truncated: {} bytes, fewer than a checkpoint's header", data.size()));
  std::uint32_t stored = 0;
  std::memcpy(&stored, data.data() + data.size() - 4, 4);
  const std::string_view body(data.data(), data.size() - 4);
  if (std::memcmp(data.data(), kMagic, sizeof(kMagic)) != 0)
    throw refuse("not a fluidize checkpoint (its first bytes are not the magic FLZCKPT1)");
  const std::uint32_t crc = crc32(body);
  if (crc != stored)
    throw refuse(fmt::format("truncated or corrupted: CRC-32 of its {} bytes is {:08x}, the file records {:08x}",
                             body.size(), crc, stored));
  Checkpoint c;
  try {
    ByteReader r(body);
    for (std::size_t k = 0; k < sizeof(kMagic); ++k) (void)r.get<char>();
    c.format = r.get<std::uint32_t>();
    if (c.format != kCheckpointFormat)
      throw refuse(fmt::format("format version {}; this build reads version {}", c.format, kCheckpointFormat));
    c.version = r.get_string();
    if (c.version != kVersion)
      throw refuse(fmt::format("written by fluidize {}; this is fluidize {} (a checkpoint holds one build's state)",
                               c.version, kVersion));
    c.scenario_hash = r.get<std::uint64_t>();
    c.scenario = nlohmann::json::parse(r.get_string());
    c.state = r.get_string();
    r.expect_end();
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw refuse(fmt::format("unreadable header ({})", e.what()));
  }
  if (scenario_hash(c.scenario) != c.scenario_hash) throw refuse("its scenario does not match its scenario hash");
  return c;
}

std::optional<KeyDifference> first_difference(const nlohmann::json& recorded, const nlohmann::json& given,
                                              const std::vector<std::string>& ignore) {
  static const nlohmann::json empty = nlohmann::json::object();
  const nlohmann::json& a = recorded.contains("values") ? recorded["values"] : empty;
  const nlohmann::json& b = given.contains("values") ? given["values"] : empty;
  std::vector<std::string> keys;
  for (auto it = a.begin(); it != a.end(); ++it) keys.push_back(it.key());
  for (auto it = b.begin(); it != b.end(); ++it) keys.push_back(it.key());
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  for (const auto& k : keys) {
    if (std::find(ignore.begin(), ignore.end(), k) != ignore.end()) continue;
    const bool ha = a.contains(k), hb = b.contains(k);
    if (ha && hb && a[k] == b[k]) continue;
    if (ha && hb && a[k].is_string() && b[k].is_string()) {
      std::error_code ec;
      const std::string pa = a[k].get<std::string>(), pb = b[k].get<std::string>();
      if (!pa.empty() && !pb.empty() && std::filesystem::equivalent(pa, pb, ec) && !ec) continue;
    }
    return KeyDifference{k, ha ? text_of(a[k]) : "(absent)", hb ? text_of(b[k]) : "(absent)"};
  }
  return std::nullopt;
}

}  // namespace fluidize::io
