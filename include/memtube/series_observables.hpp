#pragma once
// The per-sample observables of a run's time series (/series in the results file), as one table:
// the run driver evaluates each entry for every results row at every sample, the results file
// writes, reads, checks and assembles one (samples, R) dataset per entry, and `memtube analyze`
// puts the tabulated ones into observables.csv. Adding an observable is one entry in
// host/io/series_observables.cpp and one row in docs/output.md (docs/output.md shows an example;
// a test checks that every entry has its row). Pure C++.
#include <cstdint>
#include <string>
#include <vector>

#include "memtube/run_record.hpp"

namespace memtube {

// What a sample sees of one results row: host copies of the batch replica that holds it.
struct SampleView {
  int vertex_count = 0;
  const Real* vertex_area = nullptr;     // (N)
  const Real* mean_curvature = nullptr;  // (N)
  Real total_energy = 0;                 // kT
  const ReplicaInfo* info = nullptr;
  const std::int64_t* counts = nullptr;         // move counters now (move_counters.hpp order)
  const std::int64_t* counts_before = nullptr;  // the same at the previous sample
  Real vertex_step = 0;
  Real box_x = 0, box_y = 0;          // the box now (moves at constant frame tension)
  const double* test_area = nullptr;  // dE(+eps), dE(-eps); null without test-area samples

  Real area() const;
  // accepts / attempts of one kind of move since the previous sample (0 without attempts).
  double acceptance(int attempts_counter) const;
};

enum class Tabulated {
  no,              // not in observables.csv
  mean,            // production mean over replicas
  mean_and_error,  // and its error (std over replicas, or a block error with one replica)
};

struct SeriesObservable {
  const char* name;         // dataset /series/<name> and column of observables.csv
  const char* description;  // with the unit, for docs/output.md
  Tabulated tabulated;
  bool needs_test_area;  // recorded only when output.test_area_epsilon > 0
  Real (*value)(const SampleView&);
  int since_format = 1;  // results files of older formats do not hold it
};

const std::vector<SeriesObservable>& series_observables();

// Index of an observable in series_observables() and TimeSeries::columns; throws
// std::out_of_range for an unknown name.
std::size_t series_column(const std::string& name);

// Whether a run with this test-area epsilon, written in this results format, records `o`.
inline bool records(const SeriesObservable& o, Real test_area_epsilon, int format_version = 1 << 30) {
  return (!o.needs_test_area || test_area_epsilon > 0) && format_version >= o.since_format;
}

}  // namespace memtube
