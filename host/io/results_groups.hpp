#pragma once
// The groups of a results file, one file each (results_widom.cpp, results_spectrum.cpp,
// results_series.cpp, results_staged.cpp, results_history.cpp, results_replicas.cpp,
// results_chain.cpp); results_file.cpp writes and reads them in order. Internal to host/io.
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "hdf5_io.hpp"
#include "memtube/results_file.hpp"
#include "memtube/run_record.hpp"

namespace memtube {

using hdf5::Location;

// A damaged or inconsistent results file: refused with the dataset and what is wrong, before any
// array is indexed.
inline void require(bool ok, const std::string& dataset, const std::string& what) {
  if (!ok) throw std::runtime_error("damaged results file: " + dataset + ": " + what);
}

inline std::string count_text(std::size_t n) { return std::to_string(n); }

template <class T>
bool all_finite(const std::vector<T>& v) {
  for (const T& x : v)
    if (!std::isfinite(static_cast<double>(x))) return false;
  return true;
}

template <class T, class F>
std::vector<T> column(const std::vector<ReplicaInfo>& replicas, F&& f) {
  std::vector<T> out;
  for (const auto& r : replicas) out.push_back(static_cast<T>(f(r)));
  return out;
}

inline std::string join_lines(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

inline std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(line);
  return out;
}

template <class T>
void append_to(std::vector<T>& to, const std::vector<T>& from) {
  to.insert(to.end(), from.begin(), from.end());
}

// Relative names inside the results folder only: never a path elsewhere on the machine.
inline bool is_local_name(const std::string& f) {
  return !f.empty() && f.front() != '/' && f.find("..") == std::string::npos;
}

void write_widom(const Location& file, const RunRecord& record);

void read_widom(const Location& file, RunRecord& record);

void write_spectrum(const Location& file, const RunRecord& record);

void read_spectrum(const Location& file, RunRecord& record);

void write_series(const Location& file, const TimeSeries& s, hsize_t R, Real test_area_epsilon,
                  int format_version);

TimeSeries read_series(const Location& file, std::size_t R, Real& test_area_epsilon, int format_version);

void check_series_steps(const RunRecord& record);

void append_series(TimeSeries& to, const TimeSeries& from);

void write_staged_samples(const Location& g, const StagedRecord& s, hsize_t R);

void read_staged_samples(const Location& g, StagedRecord& s, std::size_t R);

void move_staged_samples(StagedRecord& to, StagedRecord& from);

void append_staged_samples(StagedRecord& to, const StagedRecord& from);

void write_staged(const Location& file, const RunRecord& record);

void read_staged(const Location& file, RunRecord& record, bool part);

void assemble_history(const Location& file, const std::string& path, RunRecord& record);

void write_history_list(const Location& file, const RunRecord& record);

void write_replica_table(const Location& file, const RunRecord& record);

void read_replica_table(const Location& file, RunRecord& record, bool part);

void write_histogram(const Location& file, const RunRecord& record);

void read_histogram(const Location& file, RunRecord& record);

void write_snapshot_list(const Location& file, const RunRecord& record);

void read_snapshot_list(const Location& file, RunRecord& record);

void write_checkpoint_state(const Location& file, const RunRecord& record);

void read_checkpoint_state(const Location& file, RunRecord& record);

}  // namespace memtube
