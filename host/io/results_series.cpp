// /series: the time-series table, its steps, and how history segments append to it.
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

// series/: step, production and one (samples, R) dataset per series observable the run records;
// also the layout of a history segment's series.
void write_series(const Location& file, const TimeSeries& s, hsize_t R, Real test_area_epsilon,
                  int format_version) {
  const Location g = file.create_group("series");
  const std::vector<hsize_t> dims{s.samples(), R};
  g.write("step", s.step);
  g.write("production", s.production);
  if (test_area_epsilon > 0) g.set_attribute("test_area_epsilon", static_cast<double>(test_area_epsilon));
  const auto& table = series_observables();
  for (std::size_t k = 0; k < table.size(); ++k)
    if (records(table[k], test_area_epsilon, format_version))
      g.write(table[k].name, s.column(table[k].name), dims);
}

// Reads series/ with every column checked against the sample count; the steps are checked once
// the whole series (segments and inline rows) is assembled (check_series_steps). Sets
// test_area_epsilon when the series holds test-area samples.
TimeSeries read_series(const Location& file, std::size_t R, Real& test_area_epsilon, int format_version) {
  const Location g = file.open_group("series");
  TimeSeries s;
  s.step = g.read<std::int64_t>("step");
  s.production = g.read<int>("production");
  const std::size_t S = s.step.size();
  require(s.production.size() == S, "series/production",
          count_text(s.production.size()) + " for " + count_text(S) + " samples");
  const auto& table = series_observables();
  bool test_area = H5Aexists(g.id(), "test_area_epsilon") > 0;
  for (const SeriesObservable& o : table) test_area = test_area || (o.needs_test_area && g.has(o.name));
  if (test_area) {
    test_area_epsilon = g.real_attribute("test_area_epsilon");
    require(test_area_epsilon > 0 && test_area_epsilon <= kMaxTestAreaEpsilon, "series/test_area_epsilon",
            "out of range");
  }
  s.columns.resize(table.size());
  for (std::size_t k = 0; k < table.size(); ++k) {
    if (!records(table[k], test_area ? test_area_epsilon : 0, format_version)) continue;
    const std::string name = table[k].name;
    require(g.has(name), "series/" + name, "missing");
    s.columns[k] = g.read<double>(name);
    require(s.columns[k].size() == S * R, "series/" + name,
            "a (samples, replicas) array holds " + count_text(s.columns[k].size()) + " values, not " +
                count_text(S * R));
  }
  return s;
}

void check_series_steps(const RunRecord& record) {
  const TimeSeries& s = record.series;
  for (std::size_t i = 0; i < s.samples(); ++i) {
    require(s.step[i] >= 0 && s.step[i] <= record.total_steps && (i == 0 || s.step[i] > s.step[i - 1]),
            "series/step", "steps must increase within [0, total_steps]");
    require(s.production[i] == (s.step[i] > record.equilibration_steps ? 1 : 0), "series/production",
            "disagrees with the steps and equilibration_steps");
  }
  const auto& table = series_observables();
  for (std::size_t k = 0; k < table.size(); ++k)
    if (records(table[k], record.test_area_epsilon, record.format_version))
      require(s.column(table[k].name).size() == s.samples() * record.replicas.size(),
              std::string("series/") + table[k].name, "present in only part of the series");
}

void append_series(TimeSeries& to, const TimeSeries& from) {
  append_to(to.step, from.step);
  append_to(to.production, from.production);
  for (const SeriesObservable& o : series_observables()) append_to(to.column(o.name), from.column(o.name));
}

}  // namespace memtube
