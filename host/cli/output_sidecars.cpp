#include "output_sidecars.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <vector>

#include "memtube/results_file.hpp"
#include "memtube/run_driver.hpp"
#include "output_guard.hpp"

namespace memtube {

namespace fs = std::filesystem;

namespace {

// The first `size` bytes of a regular file ("" when it cannot be read).
std::string head_of(const fs::path& path, std::size_t size) {
  std::ifstream in(path, std::ios::binary);
  std::string text(size, '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  text.resize(static_cast<std::size_t>(std::max<std::streamsize>(in.gcount(), 0)));
  return text;
}

struct Sidecar {
  std::string path;
  const char* what;  // for the message
  bool (*ours)(const fs::path&);
};

bool lock_is_ours(const fs::path& p) {
  // OutputLock writes its pid; a killed run leaves that file behind.
  const std::string text = head_of(p, 64);
  if (text.size() > 32 || fs::file_size(p) > 32) return false;
  for (char c : text)
    if (!std::isdigit(static_cast<unsigned char>(c)) && !std::isspace(static_cast<unsigned char>(c)))
      return false;
  return true;
}

// A kill during a write leaves a partial image: empty, or starting with the HDF5 signature.
bool temporary_is_ours(const fs::path& p) {
  return fs::file_size(p) == 0 || starts_with_hdf5_signature(p.string());
}

// An empty file holds nothing to lose (a shell redirect `> out.log` creates one before the run). A
// log first written by a continued run (a results file copied, then extended) starts "# resumed".
bool log_is_ours(const fs::path& p) {
  return fs::file_size(p) == 0 || head_of(p, 14) == "# memtube run " ||
         head_of(p, 18) == "# resumed at step ";
}

// Another results file in the output's folder whose sidecars (same stem) are the output's.
void refuse_shared_sidecars(const std::string& output) {
  std::error_code error;
  const fs::path target = fs::absolute(output, error);
  const fs::path folder = target.parent_path();
  for (const auto& entry : fs::directory_iterator(folder, error)) {
    const fs::path other = entry.path();
    // A run on r.hdf5 that has not written its results file yet holds r.hdf5.lock.
    if (other.extension() == ".lock" && other.stem() != target.filename() &&
        other.stem().stem() == target.stem() && lock_is_held(other.string()))
      throw PathError("output " + output + ": its log, XDMF index and snapshot folder (" +
                      fs::path(text_log_file(output)).filename().string() +
                      ", ...) are in use by the run on " + other.stem().filename().string() +
                      " beside it; give another --output name");
    if (other.filename() == target.filename() || other.stem() != target.stem()) continue;
    if (!fs::is_regular_file(entry.symlink_status(error)) || !is_results_file(other.string())) continue;
    throw PathError("output " + output + ": its log, XDMF index and snapshot folder (" +
                    fs::path(text_log_file(output)).filename().string() +
                    ", ...) are those of the results file " + other.filename().string() +
                    " beside it; give another --output name");
  }
}

bool xdmf_is_ours(const fs::path& p) {
  static const std::string header =
      "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n  <Grid Name=\"membranes\"";
  return fs::file_size(p) == 0 || head_of(p, header.size()) == header;
}

}  // namespace

void check_output_sidecars(const std::string& output, const std::string& config_path, bool continuing) {
  refuse_shared_sidecars(output);
  const std::vector<Sidecar> files{{output + ".lock", "lock", lock_is_ours},
                                   {output + ".tmp", "temporary results image", temporary_is_ours},
                                   {text_log_file(output), "text log", log_is_ours},
                                   {xdmf_file(output), "XDMF index", xdmf_is_ours}};
  std::error_code error;
  // Another output's sidecar names (r.h5.lock, r.h5.tmp) or a place inside another run's snapshot
  // folder: that run would meet this file as a foreign one.
  // The real folder (links and "." resolved): a link to a snapshot folder is that folder.
  const fs::path target = fs::weakly_canonical(fs::absolute(output, error), error);
  for (const char* suffix : {".lock", ".tmp"})
    if (target.string().ends_with(suffix))
      throw PathError("output " + output + ": a name ending in " + suffix +
                      " is another results file's sidecar; name the output *.h5");
  for (const char* owned : {".snapshots", ".history"})
    if (target.parent_path().extension() == owned)
      throw PathError("output " + output + ": inside " + target.parent_path().filename().string() +
                      ", a folder that belongs to another run; write it elsewhere");
  for (const std::string& sidecar : {text_log_file(output), xdmf_file(output), snapshot_folder(output)})
    if (fs::absolute(sidecar, error) == fs::absolute(output, error))
      throw PathError("output " + output + ": its sidecar " + sidecar +
                      " would be the results file itself; name the output *.h5");
  for (const Sidecar& s : files) {
    const fs::file_status status = fs::symlink_status(s.path, error);
    if (error || !fs::exists(status)) continue;
    if (fs::is_symlink(status))
      throw PathError("the run's " + std::string(s.what) + " " + s.path +
                      " is a symbolic link; memtube writes no file through a link (remove it)");
    if (fs::equivalent(s.path, config_path, error))
      throw PathError("the config " + config_path + " is also the run's " + s.what +
                      ", which the run writes; copy the config elsewhere or give another --output");
    if (!fs::is_regular_file(status) || !s.ours(s.path))
      throw PathError("the run's " + std::string(s.what) + " " + s.path +
                      " exists and was not written by memtube; move it away (nothing was changed)");
    // Writing it would change the other name's file too.
    if (fs::hard_link_count(s.path, error) > 1)
      throw PathError("the run's " + std::string(s.what) + " " + s.path +
                      " has another hard link; memtube writes no file another name shares (remove it)");
  }
  const std::string folder = snapshot_folder(output);
  const fs::file_status status = fs::symlink_status(folder, error);
  if (error || !fs::exists(status)) return;
  if (fs::is_symlink(status))
    throw PathError("the run's snapshot folder " + folder +
                    " is a symbolic link; memtube writes no file through a link (remove it)");
  if (!fs::is_directory(status))
    throw PathError("the run's snapshot folder " + folder + " exists and is not a folder; move it away");
  // The snapshots the results file at `output` lists (none when there is none or it cannot be read).
  std::vector<std::string> listed;
  if (is_results_file(output)) {
    try {
      listed = listed_snapshot_files(output);
    } catch (const std::exception&) {
    }
  }
  for (const auto& entry : fs::directory_iterator(folder, error)) {
    const fs::file_status s = entry.symlink_status(error);
    const std::string name = entry.path().filename().string();
    if (!is_snapshot_file_name(name) || !fs::is_regular_file(s))
      throw PathError("the run's snapshot folder " + folder + " holds " + name +
                      ", which is not a memtube snapshot; move it away (nothing was changed)");
    const std::string relative = fs::path(folder).filename().string() + "/" + name;
    const bool is_listed = std::find(listed.begin(), listed.end(), relative) != listed.end();
    if (!is_listed && !(continuing && starts_with_hdf5_signature(entry.path().string())))
      throw PathError("the run's snapshot folder " + folder + " holds " + name + ", which the results file " +
                      output + " does not list; move it away (nothing was changed)");
    if (fs::hard_link_count(entry.path(), error) > 1)
      throw PathError("the run's snapshot " + entry.path().string() +
                      " has another hard link; memtube writes no file another name shares (remove it)");
  }
  if (error) throw PathError("cannot read the snapshot folder " + folder + ": " + error.message());
}

}  // namespace memtube
