#include "hdf5_io.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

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

}  // namespace

Location Location::create_file(const std::string& path) {
  silence_hdf5();
  const hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (id < 0) throw std::runtime_error("cannot create HDF5 file " + path);
  return Location(id, path, true);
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

Location Location::create_group(const std::string& name) const {
  const hid_t id = H5Gcreate2(id_, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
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
  // The lite API stores NUL-terminated strings; an empty text becomes a one-byte string.
  check(H5LTmake_dataset_string(id_, name.c_str(), text.c_str()), name, "cannot write string");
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
  hsize_t dims_unused[1] = {0};
  H5T_class_t type_class;
  std::size_t type_size = 0;
  check(H5LTget_dataset_info(id_, name.c_str(), dims_unused, &type_class, &type_size), name, "cannot read");
  if (type_class != H5T_STRING) fail(name, "not a string");
  std::string text(type_size, '\0');
  check(H5LTread_dataset_string(id_, name.c_str(), text.data()), name, "cannot read string");
  text.resize(std::strlen(text.c_str()));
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

std::string Location::string_attribute(const std::string& name) const {
  hsize_t dims_unused = 0;
  H5T_class_t type_class;
  std::size_t type_size = 0;
  check(H5LTget_attribute_info(id_, ".", name.c_str(), &dims_unused, &type_class, &type_size), name,
        "missing attribute");
  std::string text(type_size + 1, '\0');
  check(H5LTget_attribute_string(id_, ".", name.c_str(), text.data()), name, "cannot read attribute");
  text.resize(std::strlen(text.c_str()));
  return text;
}

double Location::real_attribute(const std::string& name) const {
  double v = 0;
  check(H5LTget_attribute_double(id_, ".", name.c_str(), &v), name, "missing attribute");
  return v;
}

std::int64_t Location::integer_attribute(const std::string& name) const {
  long long v = 0;
  check(H5LTget_attribute_long_long(id_, ".", name.c_str(), &v), name, "missing attribute");
  return v;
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
