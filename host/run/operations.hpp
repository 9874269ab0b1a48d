#pragma once
// Every operation a run can apply between MC steps, one file each in host/run/operations/, and
// the list that puts them in order (operations.cpp). A factory returns nothing when the config
// does not ask for its operation.
#include <optional>
#include <vector>

#include "host/run/operation.hpp"
#include "host/run/run_state.hpp"

namespace memtube {

// Controllers
std::optional<Operation> step_tuner(RunState& run);       // delta and box step, first half of equilibration
std::optional<Operation> window_exchange(RunState& run);  // replica exchange between windows
std::optional<Operation> ladder_pilot(RunState& run);     // window couplings from the pilot's samples
// Measurements
std::optional<Operation> series_recorder(RunState& run);      // /series: one row per sample
std::optional<Operation> curvature_histogram(RunState& run);  // P(H), production
std::optional<Operation> undulation_spectrum(RunState& run);  // <|h_q|^2>, production
std::optional<Operation> widom_insertions(RunState& run);     // plain Widom test fields, production
std::optional<Operation> staged_samples(RunState& run);       // (a, b, H) of every ladder replica
// Writers
std::optional<Operation> text_log_writer(RunState& run);  // <stem>.log, one line per sample
std::optional<Operation> snapshot_writer(RunState& run);  // <stem>.snapshots/step_*.h5 and the XDMF
std::optional<Operation> checkpointer(RunState& run);     // the results file

// The run's operations in the order they apply at a step boundary.
std::vector<Operation> run_operations(RunState& run);

}  // namespace memtube
