#include "memtube/atomic_file.hpp"

#include <vector>

#include "hdf5_io.hpp"

namespace memtube {

void write_file_atomically(const std::string& path, const std::string& text) {
  try {
    hdf5::write_bytes_atomically(path, std::vector<unsigned char>(text.begin(), text.end()));
  } catch (const std::runtime_error& error) {
    throw FileWriteError(error.what());
  }
}

}  // namespace memtube
