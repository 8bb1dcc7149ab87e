// A byte buffer for checkpoints: the state of a run written field by field in a fixed order and
// read back in the same order. Values are stored as their bytes (the machine's own layout,
// little-endian doubles on every platform fluidize builds on); a checkpoint is read back by the
// same build that wrote it, which io/checkpoint.hpp enforces through its header. A read past the
// end throws std::runtime_error (a checkpoint whose checksum matched but whose content does not
// fit this build's layout), so a bad file is refused, never half loaded.
#pragma once

#include <cstdint>
#include <cstring>
#include <deque>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace fluidize {

class ByteWriter {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const char*>(&v);
    buf_.append(p, sizeof(T));
  }
  template <class T>
  void put_vector(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<std::uint64_t>(v.size());
    if (!v.empty()) buf_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void put_string(std::string_view s) {
    put<std::uint64_t>(s.size());
    buf_.append(s.data(), s.size());
  }
  template <class A, class B>
  void put_pairs(const std::deque<std::pair<A, B>>& d) {
    put<std::uint64_t>(d.size());
    for (const auto& [a, b] : d) {
      put(a);
      put(b);
    }
  }
  [[nodiscard]] const std::string& bytes() const { return buf_; }
  std::string take() { return std::move(buf_); }

 private:
  std::string buf_;
};

class ByteReader {
 public:
  explicit ByteReader(std::string_view data) : data_(data) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    std::memcpy(&v, take(sizeof(T)), sizeof(T));
    return v;
  }
  template <class T>
  void get(T& v) { v = get<T>(); }
  template <class T>
  std::vector<T> get_vector() {
    const auto n = get<std::uint64_t>();
    if (n > (data_.size() - pos_) / sizeof(T)) throw std::runtime_error("checkpoint: array longer than the data left");
    std::vector<T> v(static_cast<std::size_t>(n));
    if (n) std::memcpy(v.data(), take(static_cast<std::size_t>(n) * sizeof(T)), static_cast<std::size_t>(n) * sizeof(T));
    return v;
  }
  template <class T>
  void get_vector(std::vector<T>& v) { v = get_vector<T>(); }
  std::string get_string() {
    const auto n = get<std::uint64_t>();
    if (n > data_.size() - pos_) throw std::runtime_error("checkpoint: text longer than the data left");
    return std::string(take(static_cast<std::size_t>(n)), static_cast<std::size_t>(n));
  }
  template <class A, class B>
  void get_pairs(std::deque<std::pair<A, B>>& d) {
    const auto n = get<std::uint64_t>();
    if (n > (data_.size() - pos_) / (sizeof(A) + sizeof(B))) throw std::runtime_error("checkpoint: list longer than the data left");
    d.clear();
    for (std::uint64_t k = 0; k < n; ++k) {
      A a = get<A>();
      B b = get<B>();
      d.emplace_back(a, b);
    }
  }
  /// The reader must be at the end (a section read whole).
  void expect_end() const {
    if (pos_ != data_.size()) throw std::runtime_error("checkpoint: unread bytes after the state");
  }
  [[nodiscard]] std::size_t left() const { return data_.size() - pos_; }

 private:
  const char* take(std::size_t n) {
    if (n > data_.size() - pos_) throw std::runtime_error("checkpoint: state shorter than this build expects");
    const char* p = data_.data() + pos_;
    pos_ += n;
    return p;
  }
  std::string_view data_;
  std::size_t pos_ = 0;
};

}  // namespace fluidize
