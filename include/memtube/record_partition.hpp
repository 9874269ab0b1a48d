#pragma once
// A run's replica table shared among MPI ranks: each rank runs a contiguous block of whole units
// (a replica, or with staged insertion a ladder of windows that exchange among themselves) and
// keeps a record of its rows only; rank 0 merges the ranks' records into the one results file, and
// a resume selects each rank's rows from it, for any rank count. Pure C++.
#include <vector>

#include "memtube/run_record.hpp"

namespace memtube {

// Rows [first, first + count) of the replica table.
struct RowRange {
  int first = 0, count = 0;
};

// The rows of `rank` among `ranks` when `rows` rows form units of `rows_per_unit`: contiguous
// blocks of whole units, the first (units % ranks) ranks one unit more. A rank may get none.
RowRange rank_rows(int rows, int rows_per_unit, int rank, int ranks);

// The record of rows `rows` alone: per-row arrays cut, ladders renumbered (batch replicas count
// from the block's first row), everything else as in `record`. Throws std::invalid_argument when
// the block splits a ladder or leaves the table.
RunRecord select_rows(const RunRecord& record, RowRange rows);

// The record of the rows of all parts, in order (parts made by select_rows of one record, or by
// ranks that ran them, give back that record). Scalars, provenance, snapshots and history come
// from the first part; the parts must agree on the sample steps (std::invalid_argument otherwise).
// Empty parts (a rank without rows) are skipped.
RunRecord merge_rows(const std::vector<RunRecord>& parts);

}  // namespace memtube
