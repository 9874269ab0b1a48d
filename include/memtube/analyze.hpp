#pragma once
// `memtube analyze`: the paper's quantities from a results file (and its snapshots) as CSV tables
// (columns in docs/analysis.md). Pure C++.
#include <string>
#include <vector>

namespace memtube {

struct AnalyzeOptions {
  std::string out_dir = ".";
  double spectrum_bin_width = 0.02;  // |q| bins of spectrum.csv (1/a0)
  double fit_q_max = 0.7;            // largest |q| of the kappa, sigma fits (docs/method.md section 6)
  double tube_cut = 0.5;             // H threshold of tubule vertices (1/a0)
  int tube_min_size = 3;             // vertices of the smallest tubule
  long long staged_from = 0;         // staged estimates from samples after this step (0: production)
  long long staged_until = 0;        // ... up to and including this step (0: to the end)
};

struct AnalyzeReport {
  std::vector<std::string> files;  // CSV files written
  std::string summary;             // a few lines for the terminal
};

// Throws std::runtime_error (unreadable file, missing snapshots) with the reason.
AnalyzeReport analyze_results(const std::string& results_file, const AnalyzeOptions& options);

}  // namespace memtube
