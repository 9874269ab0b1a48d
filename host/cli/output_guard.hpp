#pragma once
// What `memtube run` checks about its files before any work (docs/cli.md): the config is a
// regular file; the output is not the config, a directory, a symlink or another non-regular file,
// and an existing output is a memtube results file that --resume continues or --force replaces;
// and one process at a time writes an output (a lock next to it names the holder). Pure C++.
#include <stdexcept>
#include <string>

namespace memtube {

// A refusal: exit code 2, one line.
class PathError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws PathError unless `path` is an existing regular file (what: "config file", ...).
void require_regular_file(const std::string& path, const std::string& what);

// Throws PathError when the output may not be written (see above).
void check_output_path(const std::string& output, const std::string& config_path, bool resume, bool force);

// An exclusive lock on `<output>.lock` (fcntl, released by the kernel if the process dies), held
// for the lifetime of the object; the file holds the holder's pid. Throws PathError naming the pid
// when another process holds it.
class OutputLock {
 public:
  explicit OutputLock(const std::string& output);
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

 private:
  std::string path_;
  int descriptor_ = -1;
};

}  // namespace memtube
