#include "hdf5_io.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace memtube::hdf5 {

namespace {

// HDF5 prints its error stack by default; memtube reports errors itself.
void silence_hdf5() {
  static const bool silenced = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)silenced;
}

void fsync_path(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

// FNV-1a of a text: stored next to every string dataset (strings are not chunked, so the
// Fletcher-32 filter cannot guard them).
std::uint64_t text_hash(const std::string& text) {
  return bytes_hash(reinterpret_cast<const unsigned char*>(text.data()), text.size());
}

// RAII for property lists and other plain hid_t handles.
struct Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  ~Handle() {
    if (id >= 0) close(id);
  }
};

constexpr std::size_t kChunkBytes = std::size_t(1) << 20;

// Creation properties of a dataset or group without modification times, so that the same content
// gives the same file bytes (HDF5 stamps objects with the time by default).
hid_t untimed_properties(hid_t property_class) {
  const hid_t id = H5Pcreate(property_class);
  if (id >= 0 && H5Pset_obj_track_times(id, false) < 0) {
    H5Pclose(id);
    return -1;
  }
  return id;
}

// Bob Jenkins' lookup3 hashlittle, the checksum of HDF5's version-2 superblock.
std::uint32_t lookup3(const unsigned char* k, std::size_t length) {
  auto rot = [](std::uint32_t x, int r) { return (x << r) | (x >> (32 - r)); };
  auto word = [](const unsigned char* p) {
    return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 |
           std::uint32_t(p[3]) << 24;
  };
  std::uint32_t a, b, c;
  a = b = c = 0xdeadbeef + static_cast<std::uint32_t>(length);
  while (length > 12) {
    a += word(k);
    b += word(k + 4);
    c += word(k + 8);
    a -= c, a ^= rot(c, 4), c += b;
    b -= a, b ^= rot(a, 6), a += c;
    c -= b, c ^= rot(b, 8), b += a;
    a -= c, a ^= rot(c, 16), c += b;
    b -= a, b ^= rot(a, 19), a += c;
    c -= b, c ^= rot(b, 4), b += a;
    length -= 12;
    k += 12;
  }
  if (length == 0) return c;
  unsigned char tail[12] = {};
  std::memcpy(tail, k, length);
  a += word(tail);
  b += word(tail + 4);
  c += word(tail + 8);
  c ^= b, c -= rot(b, 14);
  a ^= c, a -= rot(c, 11);
  b ^= a, b -= rot(a, 25);
  c ^= b, c -= rot(b, 16);
  a ^= c, a -= rot(c, 4);
  b ^= a, b -= rot(a, 14);
  c ^= b, c -= rot(b, 24);
  return c;
}

// HDF5 1.10 hands out the image of a file open for writing with the superblock's "open" flag
// cleared but the checksum of the flagged superblock, so the image fails its own check when
// opened. The checksum is recomputed here for the cleared flags.
void fix_superblock_checksum(std::vector<unsigned char>& image) {
  if (image.size() < 12 || (image[8] != 2 && image[8] != 3)) return;
  const std::size_t length = 12 + 4 * std::size_t(image[9]);  // signature .. root address
  if (image.size() < length + 4) return;
  const std::uint32_t sum = lookup3(image.data(), length);
  for (int i = 0; i < 4; ++i) image[length + i] = static_cast<unsigned char>(sum >> (8 * i));
}

}  // namespace

Location Location::create_in_memory(const std::string& name) {
  silence_hdf5();
  // The 1.8 file format and later checksum the superblock and every object header (hence every
  // attribute): a flipped metadata byte makes the file unreadable, never silently different.
  const Handle access{H5Pcreate(H5P_FILE_ACCESS), H5Pclose};
  if (access.id < 0 || H5Pset_libver_bounds(access.id, H5F_LIBVER_V18, H5F_LIBVER_V18) < 0 ||
      H5Pset_fapl_core(access.id, std::size_t(1) << 20, 0) < 0)
    throw std::runtime_error("cannot set up the HDF5 file for " + name);
  // A name no file on disk has (the core driver never touches it without a backing store).
  const std::string memory_name = name + ".in-memory";
  const Handle create{untimed_properties(H5P_FILE_CREATE), H5Pclose};  // the root group's too
  const hid_t id = H5Fcreate(memory_name.c_str(), H5F_ACC_TRUNC, create.id, access.id);
  if (id < 0) throw std::runtime_error("cannot create the HDF5 file for " + name + " in memory");
  return Location(id, name, true);
}

std::vector<unsigned char> Location::image() const {
  if (H5Fflush(id_, H5F_SCOPE_GLOBAL) < 0) throw std::runtime_error(path_ + ": cannot flush the file image");
  const ssize_t size = H5Fget_file_image(id_, nullptr, 0);
  if (size <= 0) throw std::runtime_error(path_ + ": cannot size the file image");
  std::vector<unsigned char> bytes(static_cast<std::size_t>(size));
  if (H5Fget_file_image(id_, bytes.data(), bytes.size()) != size)
    throw std::runtime_error(path_ + ": cannot copy the file image");
  fix_superblock_checksum(bytes);
  return bytes;
}

void Location::write_raw(const std::string& name, const std::vector<hsize_t>& dims, hid_t type,
                         const void* data) const {
  hsize_t total = 1;
  for (hsize_t d : dims) total *= d;
  if (total == 0 || dims.empty()) {
    // Empty or scalar: contiguous.
    const Handle space{dims.empty() ? H5Screate(H5S_SCALAR)
                                    : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                       H5Sclose};
    const Handle create{untimed_properties(H5P_DATASET_CREATE), H5Pclose};
    if (space.id < 0 || create.id < 0) fail(name, "cannot set up the dataset");
    const Handle dataset{H5Dcreate2(id_, name.c_str(), type, space.id, H5P_DEFAULT, create.id, H5P_DEFAULT),
                         H5Dclose};
    if (dataset.id < 0) fail(name, "cannot create dataset");
    if (total > 0)
      check(H5Dwrite(dataset.id, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), name, "cannot write dataset");
    return;
  }
  // Chunks of at most ~1 MiB: whole trailing dimensions, as many leading rows as fit.
  std::vector<hsize_t> chunk = dims;
  const std::size_t element = H5Tget_size(type);
  hsize_t row = element;
  for (std::size_t i = 1; i < dims.size(); ++i) row *= dims[i];
  chunk[0] = std::max<hsize_t>(1, std::min<hsize_t>(dims[0], kChunkBytes / std::max<hsize_t>(row, 1)));
  if (dims.size() > 1 && row > kChunkBytes)
    for (std::size_t i = 1; i < dims.size(); ++i) chunk[i] = std::min<hsize_t>(dims[i], 1024);
  const Handle space{H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose};
  const Handle create{untimed_properties(H5P_DATASET_CREATE), H5Pclose};
  if (space.id < 0 || create.id < 0 ||
      H5Pset_chunk(create.id, static_cast<int>(chunk.size()), chunk.data()) < 0 ||
      H5Pset_fletcher32(create.id) < 0)
    fail(name, "cannot set up the dataset");
  const Handle dataset{H5Dcreate2(id_, name.c_str(), type, space.id, H5P_DEFAULT, create.id, H5P_DEFAULT),
                       H5Dclose};
  if (dataset.id < 0) fail(name, "cannot create dataset");
  check(H5Dwrite(dataset.id, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), name, "cannot write dataset");
}

Location Location::open_file(const std::string& path) {
  silence_hdf5();
  if (!std::filesystem::exists(path)) throw std::runtime_error("no such file: " + path);
  // A FIFO or device would block or stream forever; a directory is not a file.
  if (!std::filesystem::is_regular_file(path)) throw std::runtime_error(path + " is not a regular file");
  if (H5Fis_hdf5(path.c_str()) <= 0) throw std::runtime_error(path + " is not an HDF5 file");
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) throw std::runtime_error("cannot open HDF5 file " + path);
  return Location(id, path, true);
}

Location Location::open_image(const std::vector<unsigned char>& bytes, const std::string& name) {
  silence_hdf5();
  if (bytes.empty()) throw std::runtime_error(name + ": empty file image");
  const hid_t id = H5LTopen_file_image(const_cast<unsigned char*>(bytes.data()), bytes.size(), 0);
  if (id < 0) throw std::runtime_error(name + ": not an HDF5 file image");
  return Location(id, name, true);
}

bool Location::has_attribute(const std::string& name) const { return H5Aexists(id_, name.c_str()) > 0; }

Location Location::create_group(const std::string& name) const {
  const Handle create{untimed_properties(H5P_GROUP_CREATE), H5Pclose};
  const hid_t id = H5Gcreate2(id_, name.c_str(), H5P_DEFAULT, create.id, H5P_DEFAULT);
  if (id < 0) fail(name, "cannot create group");
  return Location(id, path_ + "/" + name, false);
}

Location Location::open_group(const std::string& name) const {
  if (!has(name)) fail(name, "missing group");
  const hid_t id = H5Gopen2(id_, name.c_str(), H5P_DEFAULT);
  if (id < 0) fail(name, "cannot open group");
  return Location(id, path_ + "/" + name, false);
}

bool Location::has(const std::string& name) const { return H5Lexists(id_, name.c_str(), H5P_DEFAULT) > 0; }

void Location::write_string(const std::string& name, const std::string& text) const {
  // A NUL-terminated fixed-length string (what H5LTmake_dataset_string stores, without a time
  // stamp); an empty text becomes a one-byte string.
  const Handle type{H5Tcopy(H5T_C_S1), H5Tclose};
  const Handle space{H5Screate(H5S_SCALAR), H5Sclose};
  const Handle create{untimed_properties(H5P_DATASET_CREATE), H5Pclose};
  if (type.id < 0 || space.id < 0 || create.id < 0 || H5Tset_size(type.id, text.size() + 1) < 0 ||
      H5Tset_strpad(type.id, H5T_STR_NULLTERM) < 0)
    fail(name, "cannot set up the string");
  const Handle dataset{H5Dcreate2(id_, name.c_str(), type.id, space.id, H5P_DEFAULT, create.id, H5P_DEFAULT),
                       H5Dclose};
  if (dataset.id < 0) fail(name, "cannot create the string");
  check(H5Dwrite(dataset.id, type.id, H5S_ALL, H5S_ALL, H5P_DEFAULT, text.c_str()), name,
        "cannot write string");
  const long long hash = static_cast<long long>(text_hash(text));
  check(H5LTset_attribute_long_long(id_, name.c_str(), "fnv1a64", &hash, 1), name, "cannot write checksum");
}

std::vector<hsize_t> Location::dims(const std::string& name) const {
  if (!has(name)) fail(name, "missing dataset");
  int rank = 0;
  check(H5LTget_dataset_ndims(id_, name.c_str(), &rank), name, "cannot read rank");
  std::vector<hsize_t> out(rank);
  H5T_class_t type_class;
  std::size_t type_size = 0;
  check(H5LTget_dataset_info(id_, name.c_str(), out.data(), &type_class, &type_size), name,
        "cannot read shape");
  return out;
}

std::string Location::read_string(const std::string& name) const {
  if (!has(name)) fail(name, "missing dataset");
  int rank = -1;
  check(H5LTget_dataset_ndims(id_, name.c_str(), &rank), name, "cannot read rank");
  if (rank != 0) fail(name, "not a string (rank " + std::to_string(rank) + ")");
  H5T_class_t type_class;
  std::size_t type_size = 0;
  check(H5LTget_dataset_info(id_, name.c_str(), nullptr, &type_class, &type_size), name, "cannot read");
  if (type_class != H5T_STRING || type_size == 0 || type_size > (std::size_t(1) << 30))
    fail(name, "not a string");
  {
    // A variable-length string would make the lite reader write a pointer: refuse it.
    const Handle dataset{H5Dopen2(id_, name.c_str(), H5P_DEFAULT), H5Dclose};
    const Handle type{dataset.id >= 0 ? H5Dget_type(dataset.id) : -1, H5Tclose};
    if (type.id < 0 || H5Tis_variable_str(type.id) != 0) fail(name, "not a fixed-length string");
  }
  std::string text(type_size + 1, '\0');
  check(H5LTread_dataset_string(id_, name.c_str(), text.data()), name, "cannot read string");
  text.resize(std::strlen(text.c_str()));
  if (H5LTfind_attribute(Handle{H5Dopen2(id_, name.c_str(), H5P_DEFAULT), H5Dclose}.id, "fnv1a64") > 0) {
    long long hash = 0;
    int attribute_rank = -1;
    check(H5LTget_attribute_ndims(id_, name.c_str(), "fnv1a64", &attribute_rank), name,
          "cannot read checksum");
    hsize_t one[1] = {0};
    H5T_class_t hash_class;
    std::size_t hash_size = 0;
    if (attribute_rank > 1) fail(name, "damaged checksum");
    check(H5LTget_attribute_info(id_, name.c_str(), "fnv1a64", one, &hash_class, &hash_size), name,
          "cannot read checksum");
    if ((attribute_rank == 1 && one[0] != 1) || hash_class != H5T_INTEGER) fail(name, "damaged checksum");
    check(H5LTget_attribute_long_long(id_, name.c_str(), "fnv1a64", &hash), name, "cannot read checksum");
    if (static_cast<std::uint64_t>(hash) != text_hash(text))
      fail(name, "checksum mismatch: the text is damaged");
  }
  return text;
}

void Location::set_attribute(const std::string& name, const std::string& value) const {
  check(H5LTset_attribute_string(id_, ".", name.c_str(), value.c_str()), name, "cannot write attribute");
}

void Location::set_attribute(const std::string& name, double value) const {
  check(H5LTset_attribute_double(id_, ".", name.c_str(), &value, 1), name, "cannot write attribute");
}

void Location::set_attribute(const std::string& name, std::int64_t value) const {
  const long long v = value;
  check(H5LTset_attribute_long_long(id_, ".", name.c_str(), &v, 1), name, "cannot write attribute");
}

void Location::require_single_attribute(const std::string& name) const {
  int rank = -1;
  check(H5LTget_attribute_ndims(id_, ".", name.c_str(), &rank), name, "missing attribute");
  if (rank > 1) fail(name, "not a single value (rank " + std::to_string(rank) + ")");
  hsize_t count[1] = {1};
  H5T_class_t type_class;
  std::size_t type_size = 0;
  check(H5LTget_attribute_info(id_, ".", name.c_str(), count, &type_class, &type_size), name,
        "missing attribute");
  if (rank == 1 && count[0] != 1) fail(name, "not a single value");
}

std::string Location::string_attribute(const std::string& name) const {
  require_single_attribute(name);
  hsize_t dims_unused[1] = {1};
  H5T_class_t type_class;
  std::size_t type_size = 0;
  check(H5LTget_attribute_info(id_, ".", name.c_str(), dims_unused, &type_class, &type_size), name,
        "missing attribute");
  if (type_class != H5T_STRING || type_size > (std::size_t(1) << 20)) fail(name, "not a string attribute");
  {
    const Handle attribute{H5Aopen(id_, name.c_str(), H5P_DEFAULT), H5Aclose};
    const Handle type{attribute.id >= 0 ? H5Aget_type(attribute.id) : -1, H5Tclose};
    if (type.id < 0 || H5Tis_variable_str(type.id) != 0) fail(name, "not a fixed-length string attribute");
  }
  std::string text(type_size + 1, '\0');
  check(H5LTget_attribute_string(id_, ".", name.c_str(), text.data()), name, "cannot read attribute");
  text.resize(std::strlen(text.c_str()));
  return text;
}

double Location::real_attribute(const std::string& name) const {
  require_single_attribute(name);
  double v = 0;
  check(H5LTget_attribute_double(id_, ".", name.c_str(), &v), name, "missing attribute");
  return v;
}

std::int64_t Location::integer_attribute(const std::string& name) const {
  require_single_attribute(name);
  long long v = 0;
  check(H5LTget_attribute_long_long(id_, ".", name.c_str(), &v), name, "missing attribute");
  return v;
}

std::uint64_t bytes_hash(const unsigned char* data, std::size_t size) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < size; ++i) {
    h ^= data[i];
    h *= 1099511628211ull;
  }
  return h;
}

std::uint64_t file_hash(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw std::runtime_error(path + " is not a regular file");
  std::ifstream in(path, std::ios::binary);
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                         std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) throw std::runtime_error("cannot read " + path);
  return bytes_hash(bytes.data(), bytes.size());
}

void write_bytes_atomically(const std::string& path, const std::vector<unsigned char>& bytes) {
  const std::string temporary = path + ".tmp";
  // O_NOFOLLOW: a link in place of the temporary file would make the image overwrite its target.
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd < 0) throw std::runtime_error("cannot write " + temporary + ": " + std::strerror(errno));
  std::size_t written = 0;
  int error = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      error = n < 0 ? errno : ENOSPC;
      break;
    }
    written += static_cast<std::size_t>(n);
  }
  if (error == 0 && ::fsync(fd) != 0) error = errno;
  if (::close(fd) != 0 && error == 0) error = errno;
  if (error != 0) {
    ::unlink(temporary.c_str());  // a partial file would keep the disk full
    throw std::runtime_error("cannot write " + path + " (" + std::to_string(bytes.size()) +
                             " bytes): " + std::strerror(error));
  }
  sync_and_rename(temporary, path);
}

void sync_and_rename(const std::string& temporary, const std::string& path) {
  fsync_path(temporary);
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    throw std::runtime_error("cannot rename " + temporary + " to " + path + ": " + std::strerror(errno));
  }
  const auto folder = std::filesystem::absolute(path).parent_path();
  fsync_path(folder.string());  // the rename itself reaches the disk
}

}  // namespace memtube::hdf5
