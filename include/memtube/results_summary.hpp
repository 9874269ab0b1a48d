#pragma once
// The text `memtube info FILE` prints: provenance, status, sweep points (by link length, excess
// area or frame tension), progress, equilibration and Widom estimates per point. Pure C++.
#include <string>

#include "memtube/run_record.hpp"

namespace memtube {

std::string describe_results_file(const std::string& path);  // reads the file (read_results_file)
std::string describe_results_file(const RunRecord& record, const std::string& path);

}  // namespace memtube
