#include "memtube/results_file.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "hdf5_io.hpp"
#include "memtube/autocorrelation.hpp"
#include "memtube/curvature_histogram.hpp"
#include "memtube/run_config.hpp"
#include "memtube/sampler_settings.hpp"
#include "memtube/series_observables.hpp"
#include "record_consistency.hpp"
#include "results_groups.hpp"
#include "results_layout.hpp"

namespace memtube {

using hdf5::Location;

namespace {

// Provenance: format, versions, seed, lengths, status and the config text.
void write_attributes(const Location& file, const RunRecord& record) {
  file.set_attribute("format", record.format);
  file.set_attribute("format_version", std::int64_t(record.format_version));
  file.set_attribute("code_version", record.code_version);
  file.set_attribute("config_name", record.config_name);
  file.set_attribute("seed", static_cast<std::int64_t>(record.seed));
  file.set_attribute("mpi_ranks", std::int64_t(record.mpi_ranks));
  file.set_attribute("total_steps", record.total_steps);
  file.set_attribute("equilibration_steps", record.equilibration_steps);
  if (record.format_version >= 3) file.set_attribute("first_run_steps", record.first_run_steps);
  file.set_attribute("status", record.status);
  file.set_attribute("message", record.message);
  file.set_attribute("point_count", std::int64_t(record.point_count));
  file.write_string("config", record.config_text);
}

// The groups in this order (the file's bytes depend on it).
void write_record(const Location& file, const RunRecord& record) {
  write_attributes(file, record);
  write_replica_table(file, record);
  write_series(file, record.series, record.replicas.size(), record.test_area_epsilon, record.format_version);
  write_histogram(file, record);
  write_widom(file, record);
  write_spectrum(file, record);
  write_staged(file, record);
  write_snapshot_list(file, record);
  write_history_list(file, record);
  write_checkpoint_state(file, record);
}

}  // namespace

void write_results_file(const std::string& path, const RunRecord& record) {
  hdf5::write_atomically(path, [&](const Location& file) { write_record(file, record); });
}

std::vector<unsigned char> results_image(const RunRecord& record) {
  const Location file = Location::create_in_memory("record image");
  write_record(file, record);
  return file.image();
}

int results_format_version() {
  int version = 3;
  for (const SeriesObservable& o : series_observables()) version = std::max(version, o.since_format);
  return version;
}

namespace {

// `part`: the rows of some ranks only (read_results_image), so not every sweep point has a replica,
// and rows are never in history segments.
// Root attributes: format, version and provenance.
void read_attributes(const Location& file, const std::string& path, RunRecord& record) {
  if (!file.has("checkpoint") || !file.has("replicas"))
    throw std::runtime_error(path + " is not a memtube results file (no replicas/ or checkpoint/ group)");
  record.format = file.string_attribute("format");
  if (record.format != "memtube-results") throw std::runtime_error(path + " is not a memtube results file");
  record.format_version = static_cast<int>(file.integer_attribute("format_version"));
  if (record.format_version < 1 || record.format_version > results_format_version())
    throw std::runtime_error(path + ": results format version " + std::to_string(record.format_version) +
                             " is not supported (this memtube reads versions 1 to " +
                             std::to_string(results_format_version()) + ")");
  record.code_version = file.string_attribute("code_version");
  record.config_name = file.string_attribute("config_name");
  record.seed = static_cast<std::uint64_t>(file.integer_attribute("seed"));
  // Since MPI runs (2026-12-17); older files were written by one process.
  record.mpi_ranks =
      file.has_attribute("mpi_ranks") ? static_cast<int>(file.integer_attribute("mpi_ranks")) : 1;
  require(record.mpi_ranks >= 1, "mpi_ranks", "not a rank count");
  record.total_steps = file.integer_attribute("total_steps");
  record.equilibration_steps = file.integer_attribute("equilibration_steps");
  // Format 3 records the length the equilibration was computed from; older formats do not.
  require(file.has_attribute("first_run_steps") == (record.format_version >= 3), "first_run_steps",
          record.format_version >= 3 ? "missing (format 3 records it)"
                                     : "present in a format " + std::to_string(record.format_version) +
                                           " file, which does not record it");
  if (record.format_version >= 3) {
    record.first_run_steps = file.integer_attribute("first_run_steps");
    require(record.first_run_steps >= 1 && record.first_run_steps <= kMaxRunSteps, "first_run_steps",
            std::to_string(record.first_run_steps) + ", expected a run length in [1, 2^50]");
  }
  record.status = file.string_attribute("status");
  record.message = file.string_attribute("message");
  record.point_count = static_cast<int>(file.integer_attribute("point_count"));
  record.config_text = file.read_string("config");
}

void check_status(const RunRecord& record) {
  require(record.total_steps >= 1 && record.equilibration_steps >= 0 &&
              record.equilibration_steps < record.total_steps,
          "total_steps, equilibration_steps", "out of range");
  require(record.chain.step >= 0, "checkpoint", "step outside [0, total_steps]");
  require(
      record.status == "running" || record.status == "completed" || record.status == "interrupted" ||
          record.status == "failed",
      "status",
      std::string(1, '"') + printable(record.status) + "\" is not running, completed, interrupted or failed");
  require(
      record.status != "completed" || record.chain.step == record.total_steps, "status",
      "completed at step " + std::to_string(record.chain.step) + " of " + std::to_string(record.total_steps));
}

// The run's row totals recorded at the checkpoint against the rows the file and its history hold.
void check_row_totals(const Location& file, const RunRecord& record) {
  const Location g = file.open_group("checkpoint");
  require(g.integer_attribute("series_rows") == static_cast<std::int64_t>(record.series.samples()),
          "checkpoint/series_rows",
          "the run has " + std::to_string(g.integer_attribute("series_rows")) +
              " series rows, the file and its history hold " + count_text(record.series.samples()));
  require(g.integer_attribute("staged_rows") == static_cast<std::int64_t>(record.staged.samples()),
          "checkpoint/staged_rows",
          "the run has " + std::to_string(g.integer_attribute("staged_rows")) +
              " staged rows, the file and its history hold " + count_text(record.staged.samples()));
}

RunRecord read_record(const Location& file, const std::string& path, bool part) {
  RunRecord record;
  read_attributes(file, path, record);
  // Format 1 lacks what format 2 added: a file that holds it is not format 1 (its version would
  // switch off format 2's checks).
  if (record.format_version == 1)
    for (const char* name : {"history", "series/mean_curvature_squared"})
      require(!file.has(name), "format_version",
              std::string("1, but the file holds /") + name + ", which format 1 files do not have");
  // Every dataset's type, shape and values as declared (results_layout.toml), before any is used.
  LayoutSymbols symbols;
  if (!part) symbols["U"] = record.point_count;
  check_results_layout(file, symbols, "");
  read_replica_table(file, record, part);
  record.series = read_series(file, record.replicas.size(), record.test_area_epsilon, record.format_version);
  read_histogram(file, record);
  read_widom(file, record);
  read_spectrum(file, record);
  read_staged(file, record, part);
  if (record.staged.windows == 0)
    for (const ReplicaInfo& info : record.replicas)
      require(info.window < 0 && info.ladder < 0, "staged", "missing, while replicas/window names windows");
  read_snapshot_list(file, record);
  read_checkpoint_state(file, record);
  check_status(record);
  if (file.has("history")) {
    require(!part, "history", "in a partial record");
    assemble_history(file, path, record);
  }
  if (record.format_version >= 2) check_row_totals(file, record);
  check_series_steps(record);
  for (std::size_t i = 1; i < record.staged.step.size(); ++i)
    require(record.staged.step[i] > record.staged.step[i - 1], "staged/step", "steps must increase");
  if (!part) {
    check_replica_order(record);
    if (record.format_version >= 2) check_record_against_config(record);
    check_record_counts(record);
    check_checkpoint_state(record);
  }
  return record;
}

}  // namespace

namespace {

// Which file `path` names now. A writer replaces it by rename; the inode number alone can be
// reused at once, so the change times and the size come with it.
std::vector<long long> file_identity(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return {};
  return {static_cast<long long>(st.st_ino),         static_cast<long long>(st.st_size),
          static_cast<long long>(st.st_mtim.tv_sec), static_cast<long long>(st.st_mtim.tv_nsec),
          static_cast<long long>(st.st_ctim.tv_sec), static_cast<long long>(st.st_ctim.tv_nsec)};
}

}  // namespace

std::string printable(const std::string& text) {
  std::string out;
  for (unsigned char c : text) {
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c < 0x20 || c == 0x7f) {
      char code[8];
      std::snprintf(code, sizeof code, "\\x%02x", c);
      out += code;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

std::vector<std::string> listed_snapshot_files(const std::string& path) {
  const Location file = Location::open_file(path);
  return split_lines(file.open_group("snapshots").read_string("files"));
}

RunRecord read_results_file(const std::string& path) {
  // A running file lists history segments; when the run completes it is replaced by the
  // consolidated file and the segments are removed. A reader between the two finds a listed
  // segment gone: if the results file was replaced meanwhile, the new one is read (once).
  const auto before = file_identity(path);
  try {
    return read_record(Location::open_file(path), path, false);
  } catch (const std::runtime_error& error) {
    const bool segment = std::string(error.what()).find("history segment") != std::string::npos;
    if (!segment || file_identity(path) == before) throw;
    return read_record(Location::open_file(path), path, false);
  }
}

RunRecord read_results_image(const std::vector<unsigned char>& image) {
  return read_record(Location::open_image(image, "record image"), "record image", true);
}

bool is_results_file(const std::string& path) {
  try {
    const Location file = Location::open_file(path);
    return file.string_attribute("format") == "memtube-results";
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace memtube
