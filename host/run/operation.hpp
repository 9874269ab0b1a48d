#pragma once
// What a run does at step boundaries (HOOMD-blue's operations with triggers): measurements that
// add to the record, controllers that change the chain's moves, writers that put the record or
// the configurations on disk. The run loop stops the sampler at the next step any operation's
// trigger names, then applies, in list order (operations.cpp), every operation that fires.
#include <algorithm>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace memtube {

class StepContext;

// Fires every `period` steps up to step `until` (period 0: never by period) and at the steps in
// `at`, when `when` allows (always without it). A `when` that says no costs only the stop.
struct Trigger {
  std::int64_t period = 0;
  std::vector<std::int64_t> at;
  std::function<bool(std::int64_t)> when;
  std::int64_t until = std::numeric_limits<std::int64_t>::max();

  bool fires(std::int64_t step) const {
    const bool scheduled = (period > 0 && step % period == 0 && step <= until) ||
                           std::find(at.begin(), at.end(), step) != at.end();
    return scheduled && (!when || when(step));
  }
  // The first step after `step` this trigger is scheduled for (int64 max: none).
  std::int64_t next_after(std::int64_t step) const {
    constexpr std::int64_t never = std::numeric_limits<std::int64_t>::max();
    std::int64_t next = period > 0 ? (step / period + 1) * period : never;
    if (next > until) next = never;
    for (std::int64_t s : at)
      if (s > step) next = std::min(next, s);
    return next;
  }
};

enum class OperationKind { measurement, controller, writer };

struct Operation {
  std::string name;
  OperationKind kind = OperationKind::measurement;
  Trigger trigger;
  // Run by every rank together (it exchanges messages): it handles its own errors through the
  // rank group. Other operations are a rank's own work, run inside RankGroup::attempt.
  bool collective = false;
  std::function<void(StepContext&)> apply;
  double seconds = 0;  // wall time spent in apply
};

}  // namespace memtube
