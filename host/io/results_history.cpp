// History segments (FILE.history/): the rows measured since the last checkpoint in immutable,
// hashed files; the listing, their assembly on reading, the checkpoint write and the
// consolidation of a completed run into one file.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <utility>

#include "memtube/autocorrelation.hpp"
#include "memtube/curvature_histogram.hpp"
#include "memtube/run_config.hpp"
#include "memtube/sampler_settings.hpp"
#include "memtube/series_observables.hpp"
#include "memtube/undulation_spectrum.hpp"
#include "record_consistency.hpp"
#include "results_groups.hpp"
#include "results_layout.hpp"

namespace memtube {

namespace {

bool is_segment_name(const std::string& name) {
  return name.rfind("segment_", 0) == 0 && (name.ends_with(".h5") || name.ends_with(".h5.tmp"));
}

bool is_hdf5_image(const std::filesystem::path& path) { return starts_with_hdf5_signature(path.string()); }

}  // namespace

// Puts the rows of the segments listed in history/ before the file's own rows, each segment checked
// against its listed row counts and the replica table.
void assemble_history(const Location& file, const std::string& path, RunRecord& record) {
  const Location g = file.open_group("history");
  const std::vector<std::string> files = split_lines(g.read_string("files"));
  const auto series_rows = g.read<std::int64_t>("series_rows");
  const auto staged_rows = g.read<std::int64_t>("staged_rows");
  const auto after_step = g.read<std::int64_t>("after_step"), up_to_step = g.read<std::int64_t>("up_to_step");
  const auto content_hash = g.read<std::int64_t>("content_fnv1a64");
  for (std::size_t n :
       {series_rows.size(), staged_rows.size(), after_step.size(), up_to_step.size(), content_hash.size()})
    require(n == files.size(), "history", count_text(files.size()) + " files, " + count_text(n) + " entries");
  for (std::size_t i = 0; i < files.size(); ++i)
    require(after_step[i] == (i == 0 ? 0 : up_to_step[i - 1]) && up_to_step[i] > after_step[i],
            "history/after_step", "segment " + count_text(i) + " does not start where the previous one ends");
  require(files.empty() || up_to_step.back() >= record.chain.step, "history/up_to_step",
          "the segments end before the checkpoint step");
  const std::size_t R = record.replicas.size();
  TimeSeries series;
  StagedRecord staged;
  staged.windows = record.staged.windows;
  for (std::size_t i = 0; i < files.size(); ++i) {
    require(is_local_name(files[i]) && files[i].find('/') == std::string::npos, "history/files",
            "\"" + files[i] + "\" is not a segment name");
    const std::string segment_path = (std::filesystem::path(history_folder(path)) / files[i]).string();
    std::unique_ptr<Location> segment;
    try {
      // The whole file against the hash listed when it was written: damage anywhere in it (the
      // chunk index included, which HDF5 does not checksum) or another run's segment is refused.
      if (hdf5::file_hash(segment_path) != static_cast<std::uint64_t>(content_hash[i]))
        throw std::runtime_error("its content differs from the one the results file lists");
      segment = std::make_unique<Location>(Location::open_file(segment_path));
    } catch (const std::exception& error) {
      throw std::runtime_error("damaged results file: history segment " + segment_path + " cannot be read (" +
                               error.what() + ")");
    }
    require(segment->has("series") && H5Aexists(segment->id(), "format") > 0 &&
                segment->string_attribute("format") == "memtube-history",
            "history/files", files[i] + " is not a memtube history segment");
    {
      LayoutSymbols symbols{{"R", static_cast<std::int64_t>(R)}};
      if (staged.windows > 0) symbols["M"] = staged.windows;
      check_results_layout(*segment, symbols, "history segment " + files[i] + ": ");
    }
    require(segment->integer_attribute("after_step") == after_step[i] &&
                segment->integer_attribute("up_to_step") == up_to_step[i],
            "history/files", files[i] + " holds other steps than the results file lists");
    // Rows of one kind: inside the segment's steps, as many as the results file lists.
    auto check_rows = [&](const std::vector<std::int64_t>& steps, std::int64_t listed,
                          const std::string& kind) {
      for (std::int64_t step : steps)
        require(step > after_step[i] && step <= up_to_step[i], "history",
                files[i] + ": a row outside its steps");
      require(static_cast<std::int64_t>(steps.size()) == listed, "history/" + kind + "_rows",
              files[i] + " holds " + count_text(steps.size()) + " " + kind + " rows, the file lists " +
                  std::to_string(listed));
    };
    Real epsilon = 0;
    const TimeSeries part = read_series(*segment, R, epsilon, record.format_version);
    check_rows(part.step, series_rows[i], "series");
    require(epsilon == record.test_area_epsilon || part.samples() == 0, "history",
            files[i] + ": test-area epsilon differs from the results file's");
    append_series(series, part);
    StagedRecord part_staged;
    part_staged.windows = staged.windows;
    if (staged.windows > 0 && segment->has("staged"))
      read_staged_samples(segment->open_group("staged"), part_staged, R);
    check_rows(part_staged.step, staged_rows[i], "staged");
    append_staged_samples(staged, part_staged);
  }
  const std::int64_t end = files.empty() ? 0 : up_to_step.back();
  require(record.series.step.empty() || record.series.step.front() > end, "series/step",
          "rows of the results file overlap its last history segment");
  // Staged rows stay inline while the pilot runs, across checkpoints: they follow the last staged
  // row of the segments, not the last segment's end.
  require(
      record.staged.step.empty() || staged.step.empty() || record.staged.step.front() > staged.step.back(),
      "staged/step", "rows of the results file overlap the staged rows of its history segments");
  append_series(series, record.series);
  record.series = std::move(series);
  append_staged_samples(staged, record.staged);
  move_staged_samples(record.staged, staged);
  record.history.clear();
}

// The history segments the file lists (docs/output.md).
void write_history_list(const Location& file, const RunRecord& record) {
  if (record.history.empty()) return;
  const Location g = file.create_group("history");
  std::vector<std::string> files;
  std::vector<std::int64_t> series_rows, staged_rows, after_step, up_to_step, content_hash;
  for (const HistorySegment& h : record.history) {
    files.push_back(h.file);
    content_hash.push_back(static_cast<std::int64_t>(h.content_hash));
    series_rows.push_back(h.series_rows);
    staged_rows.push_back(h.staged_rows);
    after_step.push_back(h.after_step);
    up_to_step.push_back(h.up_to_step);
  }
  g.write_string("files", join_lines(files));
  g.write("series_rows", series_rows);
  g.write("staged_rows", staged_rows);
  g.write("after_step", after_step);
  g.write("up_to_step", up_to_step);
  g.write("content_fnv1a64", content_hash);
}

std::string history_folder(const std::string& results_file) { return results_file + ".history"; }

bool starts_with_hdf5_signature(const std::string& path) {
  static const std::string signature("\x89HDF\r\n\x1a\n", 8);
  std::string head(signature.size(), '\0');
  std::ifstream(path, std::ios::binary).read(head.data(), static_cast<std::streamsize>(head.size()));
  return head == signature;
}

bool lists_history_segments(const std::string& path) {
  try {
    return Location::open_file(path).has("history");
  } catch (const std::exception&) {
    return false;
  }
}

void check_history_folder(const std::string& results_file) {
  namespace fs = std::filesystem;
  const fs::path folder = history_folder(results_file);
  std::error_code error;
  const fs::file_status status = fs::symlink_status(folder, error);
  if (!fs::exists(status)) return;
  if (fs::is_symlink(status) || !fs::is_directory(status))
    throw std::invalid_argument(folder.string() +
                                " exists and is not a folder (a symlink or another file): memtube keeps the "
                                "history segments of " +
                                results_file + " there; move it away");
  // A file named like a segment that is not one would be replaced by the run's segment of that name.
  for (const auto& entry : fs::directory_iterator(folder, error)) {
    const std::string name = entry.path().filename().string();
    // (An empty file is a temporary a kill left at its creation.)
    if (is_segment_name(name) && !(fs::is_regular_file(entry.symlink_status(error)) &&
                                   (is_hdf5_image(entry.path()) || fs::file_size(entry.path(), error) == 0)))
      throw std::invalid_argument(
          folder.string() + " holds " + name +
          ", which is not a memtube history segment; move it away (nothing was changed)");
  }
}

void remove_unlisted_segments(const std::string& path, const std::vector<HistorySegment>& keep) {
  namespace fs = std::filesystem;
  const fs::path folder = history_folder(path);
  std::error_code error;
  if (!fs::is_directory(fs::symlink_status(folder, error))) return;
  std::vector<std::string> listed;
  for (const HistorySegment& h : keep) listed.push_back(fs::path(h.file).filename().string());
  for (const auto& entry : fs::directory_iterator(folder, error)) {
    const std::string name = entry.path().filename().string();
    // A segment (or its temporary) a crash left: named so and an HDF5 image, or empty (a user's
    // file of that name stays).
    const bool ours =
        is_segment_name(name) && (is_hdf5_image(entry.path()) || fs::file_size(entry.path(), error) == 0);
    if (ours && entry.is_regular_file(error) && std::find(listed.begin(), listed.end(), name) == listed.end())
      fs::remove(entry.path(), error);
  }
  if (keep.empty()) fs::remove(folder, error);  // only when empty
}

void write_checkpoint(const std::string& path, RunRecord& record, bool keep_staged_samples) {
  namespace fs = std::filesystem;
  TimeSeries& series = record.series;
  StagedRecord& staged = record.staged;
  const bool flush_staged = !keep_staged_samples && staged.samples() > 0;
  const std::vector<HistorySegment> before = record.history;
  // A checkpoint past the last segment without new rows (a signal between two samples) still gets a
  // segment, an empty one: the segments must reach the checkpoint step, or a lost one would go
  // unnoticed.
  const bool uncovered = !record.history.empty() && record.chain.step > record.history.back().up_to_step;
  if (series.samples() > 0 || flush_staged || uncovered) {
    std::int64_t last = -1;
    if (series.samples() > 0) last = series.step.back();
    if (flush_staged) last = std::max(last, staged.step.back());
    HistorySegment segment;
    segment.after_step = record.history.empty() ? 0 : record.history.back().up_to_step;
    segment.up_to_step = std::max(last, record.chain.step);
    segment.series_rows = static_cast<std::int64_t>(series.samples());
    segment.staged_rows = flush_staged ? static_cast<std::int64_t>(staged.samples()) : 0;
    // Named by the steps it covers and its row counts: a name is reused only for the very same
    // rows (a resumed run rewrites its history from step 0 on, under other names than before).
    std::ostringstream name;
    name << "segment_" << segment.after_step << "_" << segment.up_to_step << "_" << segment.series_rows << "_"
         << segment.staged_rows << ".h5";
    segment.file = name.str();
    const hsize_t R = record.replicas.size();
    check_history_folder(path);
    fs::create_directories(history_folder(path));
    segment.content_hash = hdf5::write_atomically(
        (fs::path(history_folder(path)) / segment.file).string(), [&](const Location& file) {
          file.set_attribute("format", std::string("memtube-history"));
          file.set_attribute("format_version", std::int64_t(1));
          file.set_attribute("after_step", segment.after_step);
          file.set_attribute("up_to_step", segment.up_to_step);
          write_series(file, series, R, record.test_area_epsilon, record.format_version);
          if (flush_staged) write_staged_samples(file.create_group("staged"), staged, R);
        });
    record.history.push_back(segment);
  }
  // The results file without the rows now in segments; on failure the record is as it was.
  TimeSeries rows = std::move(series);
  series = TimeSeries{};
  StagedRecord staged_rows;
  if (flush_staged) move_staged_samples(staged_rows, staged);
  try {
    write_results_file(path, record);
  } catch (...) {
    series = std::move(rows);
    if (flush_staged) append_staged_samples(staged, staged_rows);
    record.history = before;
    throw;
  }
  remove_unlisted_segments(path, record.history);
}

void consolidate_results_file(const std::string& path, const std::string& status) {
  RunRecord record = read_results_file(path);
  record.status = status;
  write_results_file(path, record);
  remove_unlisted_segments(path, {});
}

}  // namespace memtube
