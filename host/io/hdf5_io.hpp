#pragma once
// Thin RAII layer over the HDF5 C API (and its lite API) for the results and snapshot files:
// contiguous datasets of native numbers and strings, string and number attributes. Every failure
// throws std::runtime_error naming the file and the object. Internal to host/io.
#include <hdf5.h>
#include <hdf5_hl.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace memtube::hdf5 {

template <class T>
hid_t native_type();
template <>
inline hid_t native_type<double>() {
  return H5T_NATIVE_DOUBLE;
}
template <>
inline hid_t native_type<int>() {
  return H5T_NATIVE_INT;
}
template <>
inline hid_t native_type<std::int64_t>() {
  return H5T_NATIVE_INT64;
}
template <>
inline hid_t native_type<std::uint32_t>() {
  return H5T_NATIVE_UINT32;
}

// An open file or group; closes it when it goes out of scope.
class Location {
 public:
  Location(hid_t id, std::string path, bool is_file) : id_(id), path_(std::move(path)), is_file_(is_file) {}
  Location(Location&& other) noexcept
      : id_(other.id_), path_(std::move(other.path_)), is_file_(other.is_file_) {
    other.id_ = -1;
  }
  Location(const Location&) = delete;
  Location& operator=(const Location&) = delete;
  ~Location() {
    if (id_ >= 0) is_file_ ? H5Fclose(id_) : H5Gclose(id_);
  }

  // An HDF5 file built in memory (core driver, no backing store): write_atomically puts its image
  // on disk with plain POSIX calls, so disk errors come back with their errno and HDF5 never holds
  // a half-written file.
  static Location create_in_memory(const std::string& name);
  // The bytes of a file built in memory (flushed first).
  std::vector<unsigned char> image() const;
  static Location open_file(const std::string& path);  // read-only
  // A file image made by image(), opened read-only in memory (the bytes are copied).
  static Location open_image(const std::vector<unsigned char>& bytes, const std::string& name);
  Location create_group(const std::string& name) const;
  Location open_group(const std::string& name) const;
  bool has(const std::string& name) const;  // a link of that name exists here
  bool has_attribute(const std::string& name) const;

  template <class T>
  void write(const std::string& name, const std::vector<T>& data, const std::vector<hsize_t>& dims) const {
    hsize_t total = 1;
    for (hsize_t d : dims) total *= d;
    if (total != data.size()) fail(name, "size does not match its dimensions");
    write_raw(name, dims, native_type<T>(), data.empty() ? nullptr : data.data());
  }
  template <class T>
  void write(const std::string& name, const std::vector<T>& data) const {
    write(name, data, {static_cast<hsize_t>(data.size())});
  }
  void write_string(const std::string& name, const std::string& text) const;

  std::vector<hsize_t> dims(const std::string& name) const;
  template <class T>
  std::vector<T> read(const std::string& name) const {
    hsize_t total = 1;
    for (hsize_t d : dims(name)) total *= d;
    std::vector<T> out(total);
    if (total > 0)
      check(H5LTread_dataset(id_, name.c_str(), native_type<T>(), out.data()), name, "cannot read");
    return out;
  }
  std::string read_string(const std::string& name) const;

  void set_attribute(const std::string& name, const std::string& value) const;
  void set_attribute(const std::string& name, double value) const;
  void set_attribute(const std::string& name, std::int64_t value) const;
  std::string string_attribute(const std::string& name) const;
  double real_attribute(const std::string& name) const;
  std::int64_t integer_attribute(const std::string& name) const;

  hid_t id() const { return id_; }
  const std::string& path() const { return path_; }

 private:
  // Numbers are stored chunked with the Fletcher-32 checksum filter, so a damaged data block fails
  // to read instead of giving other numbers; empty datasets have no data to protect.
  void write_raw(const std::string& name, const std::vector<hsize_t>& dims, hid_t type,
                 const void* data) const;
  // Rank and element count of an attribute of this location; fails unless it holds one value.
  void require_single_attribute(const std::string& name) const;

  [[noreturn]] void fail(const std::string& name, const std::string& what) const {
    throw std::runtime_error(path_ + "/" + name + ": " + what);
  }
  void check(herr_t status, const std::string& name, const std::string& what) const {
    if (status < 0) fail(name, what);
  }

  hid_t id_;
  std::string path_;
  bool is_file_;
};

// Writes through `write` into an in-memory file, puts its image into path + ".tmp", flushes that
// to disk and renames it over `path`, so a crash at any moment leaves either the old or the new
// complete file. A failed write removes the ".tmp" and says why ("No space left on device", ...).
// Returns the FNV-1a hash of the bytes written (bytes_hash), for a list that must notice a
// damaged or replaced file.
template <class Writer>
std::uint64_t write_atomically(const std::string& path, Writer&& write);
void write_bytes_atomically(const std::string& path, const std::vector<unsigned char>& bytes);
std::uint64_t bytes_hash(const unsigned char* data, std::size_t size);
// bytes_hash of a whole file; throws std::runtime_error when it cannot be read.
std::uint64_t file_hash(const std::string& path);
void sync_and_rename(const std::string& temporary, const std::string& path);

template <class Writer>
std::uint64_t write_atomically(const std::string& path, Writer&& write) {
  std::vector<unsigned char> bytes;
  {
    Location file = Location::create_in_memory(path);
    write(file);
    bytes = file.image();
  }
  write_bytes_atomically(path, bytes);
  return bytes_hash(bytes.data(), bytes.size());
}

}  // namespace memtube::hdf5
