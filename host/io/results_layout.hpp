#pragma once
// The declared layout of a results file and its history segments (python/memtube/results_layout.toml,
// compiled in): each numeric dataset's exact type, its shape in symbols bound across datasets, and
// the values it may hold. Internal to host/io.
#include <cstdint>
#include <map>
#include <string>

#include "hdf5_io.hpp"

namespace memtube {

// Symbol values (R, S, N, ...) bound so far; the check adds those it binds.
using LayoutSymbols = std::map<std::string, std::int64_t>;

// Checks every dataset of `root` that the layout declares and that exists: its type exactly, its
// shape against the symbols (binding the unbound ones in the table's order) and every value
// against its rule. Throws std::runtime_error "damaged results file: <where><path>: index i:
// <rule>" on the first violation (`where` names a history segment, empty for the results file).
// `table`: the results file's datasets (also a history segment's), or a snapshot file's.
enum class LayoutTable { results, snapshot };
void check_results_layout(const hdf5::Location& root, LayoutSymbols& symbols, const std::string& where,
                          LayoutTable table = LayoutTable::results);

}  // namespace memtube
