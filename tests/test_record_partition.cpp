#include <gtest/gtest.h>

#include <stdexcept>

#include <algorithm>

#include "memtube/record_partition.hpp"

namespace memtube {
namespace {

// Shares are contiguous, cover every row once, keep units whole and differ by at most one unit.
TEST(RecordPartition, RanksGetContiguousBalancedSharesOfWholeUnits) {
  for (int per_unit : {1, 3, 14})
    for (int units : {1, 2, 5, 7, 64})
      for (int ranks = 1; ranks <= units; ++ranks) {
        int next = 0, smallest = units, largest = 0;
        for (int k = 0; k < ranks; ++k) {
          const RowRange rows = rank_rows(units * per_unit, per_unit, k, ranks);
          EXPECT_EQ(rows.first, next);
          EXPECT_EQ(rows.first % per_unit, 0);
          EXPECT_EQ(rows.count % per_unit, 0);
          EXPECT_GE(rows.count, per_unit);
          smallest = std::min(smallest, rows.count / per_unit);
          largest = std::max(largest, rows.count / per_unit);
          next += rows.count;
        }
        EXPECT_EQ(next, units * per_unit);
        EXPECT_LE(largest - smallest, 1);
      }
  EXPECT_EQ(rank_rows(10, 1, 0, 3).count, 4);  // the first ranks take the remainder
  EXPECT_EQ(rank_rows(10, 1, 2, 3).first, 7);
  EXPECT_THROW(rank_rows(10, 3, 0, 2), std::invalid_argument);  // not whole ladders
  EXPECT_THROW(rank_rows(12, 3, 2, 2), std::invalid_argument);  // no such rank
}

}  // namespace
}  // namespace memtube
