#pragma once
// A synthetic staged-insertion results record for the tests of staged_points (the rules that flag
// a point): L ladders of K windows, S samples per replica every 10 steps, with the window and b of
// each replica r at sample i given by the caller; a = 4, flat membrane (no tubular sites).
#include <functional>

#include "memtube/run_record.hpp"

namespace memtube {

inline RunRecord synthetic_staged_record(int K, int L, int S, const std::vector<double>& lambdas,
                                         const std::function<int(int r, int i)>& window_of,
                                         const std::function<double(int r, int i)>& b_of) {
  RunRecord record;
  record.point_count = 1;
  record.chain.vertex_count = 900;
  for (int r = 0; r < K * L; ++r) {
    ReplicaInfo info;
    info.ladder = r / K;
    info.window = r % K;
    record.replicas.push_back(info);
  }
  StagedRecord& s = record.staged;
  s.windows = K;
  s.interval = s.exchange_interval = 10;
  for (int l = 0; l < L; ++l) s.lambdas.insert(s.lambdas.end(), lambdas.begin(), lambdas.end());
  for (int r = 0; r < K * L; ++r) s.members.push_back(r);
  s.replica_of_window = s.members;
  s.attempts.assign((K - 1) * L, 100);
  s.accepts = s.attempts;
  s.last_end.assign(K * L, -1);
  s.round_trips.assign(K * L, 7);  // the record's counter: not what the rules read
  for (int i = 0; i < S; ++i) {
    s.step.push_back(10 * (i + 1));
    for (int r = 0; r < K * L; ++r) {
      s.window.push_back(window_of(r, i));
      s.a.push_back(4.0);
      s.b.push_back(b_of(r, i));
      s.host_curvature.push_back(0.0);
      s.tubular_fraction.push_back(0.0);
    }
  }
  return record;
}

}  // namespace memtube
