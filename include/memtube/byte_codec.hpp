#pragma once
// Numbers, strings and arrays of numbers packed into bytes and back, for messages between the
// ranks of one run (same machine type and build on every rank, so native layout). Pure C++.
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace memtube {

class ByteWriter {
 public:
  template <class T>
  ByteWriter& put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const unsigned char*>(&value);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
    return *this;
  }
  template <class T>
  ByteWriter& put_vector(const std::vector<T>& values) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<std::uint64_t>(values.size());
    const auto* p = reinterpret_cast<const unsigned char*>(values.data());
    bytes_.insert(bytes_.end(), p, p + values.size() * sizeof(T));
    return *this;
  }
  ByteWriter& put_string(const std::string& text) {
    return put_vector(std::vector<char>(text.begin(), text.end()));
  }
  const std::vector<unsigned char>& bytes() const { return bytes_; }

 private:
  std::vector<unsigned char> bytes_;
};

// Throws std::runtime_error when the message is shorter than what is read from it.
class ByteReader {
 public:
  explicit ByteReader(const std::vector<unsigned char>& bytes) : bytes_(bytes) {}
  explicit ByteReader(std::vector<unsigned char>&&) = delete;  // it keeps a reference
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T value;
    std::memcpy(&value, take(sizeof(T)), sizeof(T));
    return value;
  }
  template <class T>
  std::vector<T> get_vector() {
    const auto count = get<std::uint64_t>();
    if (count > (bytes_.size() - offset_) / sizeof(T))
      throw std::runtime_error("byte message: truncated array");
    std::vector<T> values(count);
    if (count > 0) std::memcpy(values.data(), take(count * sizeof(T)), count * sizeof(T));
    return values;
  }
  std::string get_string() {
    const auto chars = get_vector<char>();
    return std::string(chars.begin(), chars.end());
  }

 private:
  const unsigned char* take(std::size_t n) {
    if (n > bytes_.size() - offset_) throw std::runtime_error("byte message: truncated");
    const unsigned char* p = bytes_.data() + offset_;
    offset_ += n;
    return p;
  }
  const std::vector<unsigned char>& bytes_;
  std::size_t offset_ = 0;
};

}  // namespace memtube
