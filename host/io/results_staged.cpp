// /staged: the ladders, their exchange statistics and the staged samples.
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

// The test-field samples of staged insertion: step (S), the rest (S, R).
void write_staged_samples(const Location& g, const StagedRecord& s, hsize_t R) {
  const hsize_t S = s.samples();
  g.write("step", s.step);
  g.write("window", s.window, {S, R});
  g.write("a", s.a, {S, R});
  g.write("b", s.b, {S, R});
  g.write("host_curvature", s.host_curvature, {S, R});
  g.write("tubular_fraction", s.tubular_fraction, {S, R});
}

// Reads the samples into `s`, checked against R and the window count s.windows.
void read_staged_samples(const Location& g, StagedRecord& s, std::size_t R) {
  s.step = g.read<std::int64_t>("step");
  s.window = g.read<int>("window");
  s.a = g.read<double>("a");
  s.b = g.read<double>("b");
  s.host_curvature = g.read<double>("host_curvature");
  s.tubular_fraction = g.read<double>("tubular_fraction");
  const std::size_t S = s.step.size();
  if (s.window.size() != S * R || s.a.size() != S * R || s.b.size() != S * R ||
      s.host_curvature.size() != S * R || s.tubular_fraction.size() != S * R)
    throw std::runtime_error("staged/sample arrays are inconsistent");
  for (int w : s.window)
    if (w < 0 || w >= s.windows) throw std::runtime_error("staged/window is inconsistent");
  for (const auto* values : {&s.a, &s.b, &s.host_curvature, &s.tubular_fraction})
    for (double v : *values)
      if (!std::isfinite(v)) throw std::runtime_error("staged/sample values are not finite");
}

// Moves the sample arrays of `from` into `to` (the ladders stay); `from` keeps no samples.
void move_staged_samples(StagedRecord& to, StagedRecord& from) {
  to.step = std::exchange(from.step, {});
  to.window = std::exchange(from.window, {});
  to.a = std::exchange(from.a, {});
  to.b = std::exchange(from.b, {});
  to.host_curvature = std::exchange(from.host_curvature, {});
  to.tubular_fraction = std::exchange(from.tubular_fraction, {});
}

void append_staged_samples(StagedRecord& to, const StagedRecord& from) {
  append_to(to.step, from.step);
  append_to(to.window, from.window);
  append_to(to.a, from.a);
  append_to(to.b, from.b);
  append_to(to.host_curvature, from.host_curvature);
  append_to(to.tubular_fraction, from.tubular_fraction);
}

void write_staged(const Location& file, const RunRecord& record) {
  const StagedRecord& s = record.staged;
  if (s.windows == 0) return;
  const Location g = file.create_group("staged");
  const hsize_t L = s.ladders(), K = s.windows, R = record.replicas.size();
  g.set_attribute("windows", std::int64_t(s.windows));
  g.set_attribute("interval", std::int64_t(s.interval));
  g.set_attribute("exchange_interval", std::int64_t(s.exchange_interval));
  g.set_attribute("pilot_steps", s.pilot_steps);
  g.write("lambdas", s.lambdas, {L, K});
  if (!s.pilot_lambdas.empty()) g.write("pilot_lambdas", s.pilot_lambdas, {L, K});
  g.write("members", s.members, {L, K});
  g.write("replica_of_window", s.replica_of_window, {L, K});
  g.write("exchange_attempts", s.attempts, {L, K - 1});
  g.write("exchange_accepts", s.accepts, {L, K - 1});
  g.write("last_end", s.last_end, {L, K});
  g.write("round_trips", s.round_trips, {L, K});
  write_staged_samples(g, s, R);
}

void read_staged(const Location& file, RunRecord& record, bool part) {
  if (!file.has("staged")) return;
  const Location g = file.open_group("staged");
  StagedRecord& s = record.staged;
  s.windows = static_cast<int>(g.integer_attribute("windows"));
  s.interval = static_cast<int>(g.integer_attribute("interval"));
  s.exchange_interval = static_cast<int>(g.integer_attribute("exchange_interval"));
  s.pilot_steps = g.integer_attribute("pilot_steps");
  require(s.interval >= 1 && s.exchange_interval >= 1 && s.pilot_steps >= 0, "staged",
          "interval, exchange_interval or pilot_steps out of range");
  s.lambdas = g.read<double>("lambdas");
  if (g.has("pilot_lambdas")) s.pilot_lambdas = g.read<double>("pilot_lambdas");
  s.members = g.read<int>("members");
  s.replica_of_window = g.read<int>("replica_of_window");
  s.attempts = g.read<std::int64_t>("exchange_attempts");
  s.accepts = g.read<std::int64_t>("exchange_accepts");
  s.last_end = g.read<int>("last_end");
  s.round_trips = g.read<std::int64_t>("round_trips");
  // Every array against the others: a damaged file is refused, never indexed out of range.
  const std::size_t R = record.replicas.size(), K = s.windows;
  auto bad = [&](const std::string& what) {
    throw std::runtime_error("staged/" + what + " is inconsistent");
  };
  if (K < 2 || K > 256 || s.members.size() % K != 0 || s.members.size() != R) bad("windows or members");
  const std::size_t L = s.members.size() / K;
  if (s.lambdas.size() != L * K || s.replica_of_window.size() != L * K || s.last_end.size() != L * K ||
      s.round_trips.size() != L * K || s.attempts.size() != L * (K - 1) || s.accepts.size() != L * (K - 1) ||
      (!s.pilot_lambdas.empty() && s.pilot_lambdas.size() != L * K))
    bad("ladder arrays");
  // Rows are laid out ladder by ladder: row = ladder x K + window, and row r starts as batch replica r
  // (a part's rows start at ladder replicas/ladder[0] of the whole run).
  const int first_ladder = part && R > 0 ? record.replicas[0].ladder : 0;
  for (std::size_t r = 0; r < R; ++r)
    if (record.replicas[r].ladder != first_ladder + static_cast<int>(r / K) ||
        record.replicas[r].window != static_cast<int>(r % K) || s.members[r] != static_cast<int>(r))
      bad("members or replicas/ladder, replicas/window");
  for (std::size_t l = 0; l < L; ++l) {
    std::vector<int> seen;
    for (std::size_t k = 0; k < K; ++k) {
      const int r = s.replica_of_window[l * K + k];
      if (std::find(s.members.begin() + l * K, s.members.begin() + (l + 1) * K, r) ==
              s.members.begin() + (l + 1) * K ||
          std::find(seen.begin(), seen.end(), r) != seen.end())
        bad("replica_of_window");
      seen.push_back(r);
      if (k > 0 && !(s.lambdas[l * K + k] > s.lambdas[l * K + k - 1])) bad("lambdas");
      if ((k == 0 && s.lambdas[l * K] != 0) || (k + 1 == K && s.lambdas[l * K + k] != 1))
        bad("lambdas (ends 0 and 1)");
    }
  }
  read_staged_samples(g, s, R);
}

}  // namespace memtube
