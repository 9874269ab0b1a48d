#include "output_guard.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "memtube/results_file.hpp"

namespace memtube {

namespace fs = std::filesystem;

void require_regular_file(const std::string& path, const std::string& what) {
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  if (error || !fs::exists(status)) throw PathError(what + " " + path + ": no such file");
  if (fs::is_directory(status)) throw PathError(what + " " + path + ": is a directory, not a file");
  if (!fs::is_regular_file(status))
    throw PathError(what + " " + path + ": not a regular file (a FIFO, socket or device)");
  if (::access(path.c_str(), R_OK) != 0)
    throw PathError(what + " " + path + ": not readable (" + std::strerror(errno) + ")");
}

void check_output_path(const std::string& output, const std::string& config_path, bool resume, bool force) {
  std::error_code error;
  const fs::path folder = fs::absolute(output, error).parent_path();
  if (!fs::is_directory(folder, error))
    throw PathError("output file " + output + ": the folder " + folder.string() + " does not exist");
  if (::access(folder.c_str(), W_OK) != 0)
    throw PathError("output file " + output + ": the folder " + folder.string() + " is not writable");
  const fs::file_status link = fs::symlink_status(output, error);
  if (!error && fs::is_symlink(link))
    throw PathError("output " + output + ": is a symbolic link; give the file it points to");
  if (error || !fs::exists(link)) {
    if (resume) throw PathError("--resume: no results file " + output);
    return;
  }
  if (fs::is_directory(link))
    throw PathError("output " + output + ": is a directory; give a file name in it");
  if (!fs::is_regular_file(link))
    throw PathError("output " + output + ": not a regular file (a FIFO, socket or device)");
  if (fs::equivalent(output, config_path, error))
    throw PathError("output " + output + ": is the config file itself; give another --output");
  if (!is_results_file(output))
    throw PathError("output " + output + ": exists and is not a memtube results file; not overwritten");
  if (!resume && !force)
    throw PathError("output " + output +
                    ": holds a memtube run; continue it with --resume or replace it with --force");
}

FolderSetupLock::FolderSetupLock(const std::string& output) {
  std::error_code error;
  const fs::path folder = fs::absolute(output, error).parent_path();
  descriptor_ = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (descriptor_ >= 0 && ::flock(descriptor_, LOCK_EX) != 0) {
    ::close(descriptor_);
    descriptor_ = -1;
  }
}

FolderSetupLock::~FolderSetupLock() {
  if (descriptor_ >= 0) ::close(descriptor_);  // closing releases the flock
}

bool lock_is_held(const std::string& lock_path) {
  const int descriptor = ::open(lock_path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
  if (descriptor < 0) return false;
  struct flock probe {};
  probe.l_type = F_WRLCK;
  probe.l_whence = SEEK_SET;
  const bool held = ::fcntl(descriptor, F_GETLK, &probe) == 0 && probe.l_type != F_UNLCK;
  ::close(descriptor);
  return held;
}

OutputLock::OutputLock(const std::string& output) : path_(output + ".lock") {
  // O_NOFOLLOW: a link in place of the lock would make the pid overwrite its target.
  descriptor_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (descriptor_ < 0) throw PathError("cannot create the lock " + path_ + ": " + std::strerror(errno));
  struct flock lock {};
  lock.l_type = F_WRLCK;
  lock.l_whence = SEEK_SET;
  if (::fcntl(descriptor_, F_SETLK, &lock) != 0) {
    char text[32] = {};
    const ssize_t got = ::pread(descriptor_, text, sizeof text - 1, 0);
    ::close(descriptor_);
    descriptor_ = -1;
    const std::string holder = got > 0 ? std::string(text, static_cast<std::size_t>(got)) : std::string("?");
    throw PathError("output " + output + ": in use by another memtube process (pid " + holder + ", lock " +
                    path_ + ")");
  }
  const std::string pid = std::to_string(::getpid());
  if (::ftruncate(descriptor_, 0) != 0 || ::pwrite(descriptor_, pid.data(), pid.size(), 0) < 0) {
    // The lock holds without the pid; only the message of a second process is poorer.
  }
}

OutputLock::~OutputLock() {
  if (descriptor_ < 0) return;
  ::unlink(path_.c_str());
  ::close(descriptor_);
}

}  // namespace memtube
