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

// Serialises the setup of runs in one folder (flock on the folder, held for the lifetime of the
// object): between the checks of an output's files and taking its lock, no other memtube run can
// take a lock there, so two runs started together on r.h5 and r.hdf5 (which share r.log and
// r.snapshots/) cannot both pass. Best effort where the file system has no flock.
class FolderSetupLock {
 public:
  explicit FolderSetupLock(const std::string& output);
  ~FolderSetupLock();
  FolderSetupLock(const FolderSetupLock&) = delete;
  FolderSetupLock& operator=(const FolderSetupLock&) = delete;

 private:
  int descriptor_ = -1;
};

// Whether another process holds the lock file `lock_path` (fcntl F_GETLK; false when absent).
bool lock_is_held(const std::string& lock_path);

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
