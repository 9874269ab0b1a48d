// Where a run's files live beside its results file (run_driver.hpp): the snapshot folder, the
// text log and the XDMF sidecar, and which of the folder's files are the run's own.
#include <filesystem>
#include <regex>

#include "memtube/run_driver.hpp"

namespace memtube {

std::string snapshot_folder(const std::string& results_file) {
  std::filesystem::path p(results_file);
  return (p.parent_path() / (p.stem().string() + ".snapshots")).string();
}

bool is_snapshot_file_name(const std::string& name) {
  static const std::regex pattern("step_[0-9]{12}\\.h5(\\.tmp)?");
  return std::regex_match(name, pattern);
}

void remove_own_snapshots(const std::string& results_file) {
  const std::string folder = snapshot_folder(results_file);
  std::error_code error;
  if (!std::filesystem::is_directory(std::filesystem::symlink_status(folder, error))) return;
  bool others = false;
  for (const auto& entry : std::filesystem::directory_iterator(folder, error)) {
    if (is_snapshot_file_name(entry.path().filename().string()) &&
        std::filesystem::is_regular_file(entry.symlink_status(error)))
      std::filesystem::remove(entry.path(), error);
    else
      others = true;
  }
  if (!others) std::filesystem::remove(folder, error);  // only when that left it empty
}

std::string text_log_file(const std::string& results_file) {
  std::filesystem::path p(results_file);
  return (p.parent_path() / (p.stem().string() + ".log")).string();
}

std::string xdmf_file(const std::string& results_file) {
  std::filesystem::path p(results_file);
  return (p.parent_path() / (p.stem().string() + ".xdmf")).string();
}

}  // namespace memtube
