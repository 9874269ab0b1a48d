#pragma once
// A whole file written at once: the bytes go to `path`.tmp (never through a symbolic link), are
// synced and renamed over `path`, so a reader sees the old or the new file, never a part. A failed
// write (a full disk, a file-size limit) removes the .tmp and throws FileWriteError with the
// reason ("No space left on device"). Used for every table `memtube analyze` writes.
#include <stdexcept>
#include <string>

namespace memtube {

class FileWriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace memtube
