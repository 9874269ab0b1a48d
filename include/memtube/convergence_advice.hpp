#pragma once
// What `memtube run` says at its end about every sweep point: whether its mu_ex converged and,
// where it did not, how many more steps the block statistics suggest (`memtube run CONFIG
// --extend N`). Staged points from the quick estimate (staged_results.hpp), plain points from the
// pooled Widom ESS. Pure C++.
#include <cstdint>
#include <string>
#include <vector>

#include "memtube/run_record.hpp"

namespace memtube {

struct PointAdvice {
  int point = 0;
  bool staged = false;     // from staged insertion (else plain Widom)
  double mu_ex = 0;        // the point estimate (kT)
  bool converged = false;  // by the checks the quick estimate can make (staged) or ESS >= 50 (Widom)
  std::string reasons;     // why not ("" when converged)
  // Suggested --extend (0: none). Staged: production x (10 / blocks - 1), enough for 10 blocks
  // per replica if the correlation time stays; also used when no ladder made a round trip yet.
  // Widom: production x (50 / ESS - 1), if ESS grew in proportion to the samples (heavy-tailed
  // weights may never converge: then staged insertion is the way). -1: more steps cannot fix it
  // (overlap too small: more windows are needed); -2: fewer than kMinConvergedLadders ladders
  // (more replicas are needed).
  std::int64_t more_steps = 0;
};

std::vector<PointAdvice> convergence_advice(const RunRecord& record);

// The lines printed at the end of `memtube run` (one per point, then how to extend).
// A run stopped before its end (`unfinished`: its checkpoint short of total_steps) is told to
// --resume first: an --extend counts from its planned end, not from where it stopped.
std::string describe_convergence_advice(const std::vector<PointAdvice>& advice,
                                        const std::string& config_path, const std::string& output_file,
                                        bool unfinished = false);

}  // namespace memtube
