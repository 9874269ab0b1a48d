#pragma once
// What `memtube analyze` knows about each sweep point (analyze.cpp builds it, the table files
// write it) and the CSV writer every table uses. Internal to host/analysis.
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "memtube/analyze.hpp"
#include "memtube/atomic_file.hpp"
#include "memtube/curvature_modes.hpp"
#include "memtube/replica_estimate.hpp"
#include "memtube/results_file.hpp"
#include "memtube/spectrum_fit.hpp"
#include "memtube/staged_results.hpp"
#include "memtube/test_area_tension.hpp"
#include "memtube/transition_analysis.hpp"
#include "memtube/tubule_analysis.hpp"

namespace memtube {

namespace fs = std::filesystem;

// Standard error of the mean of a correlated series from 5 blocks.
double block_error(const std::vector<double>& series);

// A CSV table built in memory and written at once by commit() (atomic_file.hpp): a table is
// either complete on disk or not there, and a failed write (full disk, file-size limit) throws.
class Csv {
 public:
  Csv(const fs::path& path, const std::vector<std::string>& columns) : path_(path) {
    for (std::size_t i = 0; i < columns.size(); ++i) out_ << (i ? "," : "") << columns[i];
    out_ << "\n";
    columns_ = columns.size();
  }
  Csv& operator<<(double v) {
    char text[32];
    if (std::isnan(v)) return put("");  // not defined here (docs/analysis.md)
    if (std::isinf(v)) {
      std::snprintf(text, sizeof text, v > 0 ? "inf" : "-inf");
    } else {
      std::snprintf(text, sizeof text, "%.10g", v);
    }
    return put(text);
  }
  Csv& operator<<(int v) { return put(std::to_string(v)); }
  Csv& operator<<(const std::string& v) { return put(v); }
  // Writes the table and lists it in the report.
  void commit(AnalyzeReport& report) const {
    write_file_atomically(path_.string(), out_.str());
    report.files.push_back(path_.string());
  }

 private:
  Csv& put(const std::string& text) {
    out_ << (field_ ? "," : "") << text;
    if (++field_ == columns_) {
      out_ << "\n";
      field_ = 0;
    }
    return *this;
  }
  fs::path path_;
  std::ostringstream out_;
  std::size_t columns_ = 0, field_ = 0;
};

struct Point {
  std::vector<int> replicas;
  const ReplicaInfo* info = nullptr;
  Estimate excess_area;
  // A_p: the box's, or at constant frame tension the mean over the production samples.
  double projected_area = std::nan("");
  // Box runs: independent A_p samples in production (samples / statistical inefficiency, summed
  // over the replicas); the spectrum's fits are flagged below kMinBoxAreaSamples.
  double projected_area_ess = std::nan("");
  PooledWidom mu[3];                  // overall, planar, tubular: pooled over the replicas
  std::vector<double> replica_mu[3];  // per replica, in the order of `replicas`
  std::vector<SpectrumBin> spectrum, planar_spectrum;
  std::vector<TensionFit> fits, planar_fits;  // fits_against_q_max of the whole and planar spectra
  TestAreaTension test_area;                  // frame tension by the test-area method
  Estimate tubes, vertices_per_tube, proteins_per_tube, free_fields;
  double free_fields_g = std::nan(""), free_fields_ess = std::nan("");  // n_1 over the snapshot frames
  int frames = 0;
  // Staged insertion (docs/analysis.md): MBAR over the windows, pooled over the point's ladders.
  std::vector<int> ladders;
  StagedEstimate staged;
  std::vector<double> lambdas, exchange_acceptance;  // (K), (K - 1) mean over ladders
  std::int64_t round_trips = 0;
  ReplicaFlow flow;
  std::int64_t analysed_round_trips = 0;
  bool ladders_crossed = false;
  double mu_ex_first_half = std::nan(""), mu_ex_second_half = std::nan("");
  std::vector<double> ladder_mu_ex;
  std::vector<double> forward_mu_ex, backward_mu_ex, du_dlambda_mean, du_dlambda_err;
  std::vector<double> b_correlation_steps, du_dlambda_correlation_steps;
  double bar_mu_ex = std::nan(""), bar_mu_ex_err = std::nan("");
  double ti_mu_ex = std::nan(""), ti_mu_ex_err = std::nan(""), ti_quadrature_error = std::nan("");
  bool estimators_agree = true, forward_backward_settled = true;
  EstimateAgreement ladder_agreement, halves_agreement;
  // Staged points only; NaN (an empty cell) for the others, not a zero coupling.
  GaussianInsertion gaussian{std::nan(""), std::nan(""), std::nan(""), std::nan(""), std::nan(""), 0};
  std::string unconverged;  // the reasons, ';'-separated ("" when converged)
  bool has_staged() const { return !ladders.empty(); }
  // The chemical potentials the transition rests on: staged where the run has them.
  ChemicalPotentialPoint chemical_potentials() const {
    if (has_staged())
      return {info->protein_count, staged.mu_ex, staged.mu_ex_err, staged.mu_p,
              staged.mu_p_err,     staged.mu_t,  staged.mu_t_err};
    return {info->protein_count, mu[0].mu, mu[0].error(), mu[1].mu, mu[1].error(), mu[2].mu, mu[2].error()};
  }
  bool chemical_potentials_converged() const {
    if (has_staged())
      return staged.converged && (!std::isfinite(staged.mu_p) || staged.converged_p) &&
             (!std::isfinite(staged.mu_t) || staged.converged_t);
    for (const PooledWidom& m : mu)
      if (std::isfinite(m.mu) && !m.converged) return false;
    return true;
  }
};

// The production mean of series observable `name` over `replicas`: each replica's mean, then
// their mean and standard error (over_replicas); one replica gets the error of 5 blocks.
Estimate production_mean(const RunRecord& record, const std::string& name, const std::vector<int>& replicas);

// The columns that name a point in mu_ex.csv and staged.csv (point, kappa, c0, epsilon2,
// link_length, excess_area, n_p) followed by `rest`, and the cells of point i.
std::vector<std::string> point_columns(std::vector<std::string> rest);
Csv& put_point(Csv& csv, std::size_t i, const Point& p);

// A box that relaxes slowly leaves the spectrum of a constant-tension run with fewer independent
// frames than its bins' errors assume: below this many independent A_p samples its fits are
// flagged (30 x 30 at tau = 3 had 16 of them after 1.3e5 production steps; docs/validation.md
// section 8, part 7).
constexpr double kMinBoxAreaSamples = 50;

const TensionFit* find_fit(const std::vector<TensionFit>& fits, const std::string& method, double q_max);
// The tension of the planar membrane: the exact relation on the spectrum with the tubules
// removed, or on the whole spectrum where no frame had a tubule.
const TensionFit* planar_tension(const Point& p, double q_max);

// The points of a record with every estimate the tables need: per point its replicas (the
// lambda = 0 windows), the staged MBAR results, excess area, pooled Widom, the test-area
// tension, the spectra and fits, and the tube census of the production snapshots next to
// `results_file`.
std::vector<Point> analysis_points(const RunRecord& record, const std::string& results_file,
                                   const AnalyzeOptions& options);

// Points that differ only in n_P form one transition curve.
using GroupKey = std::tuple<double, double, double, double, double, double>;
struct TransitionGroup {
  std::vector<int> members;  // point indices
  Transition transition;
  bool converged = false;  // every chemical potential it rests on has converged
};
std::map<GroupKey, TransitionGroup> transition_groups(const std::vector<Point>& points);

// The tables, one function each (docs/analysis.md lists their columns).
void write_mu_ex_table(const std::vector<Point>& points, const fs::path& out, AnalyzeReport& report);
void write_staged_tables(const std::vector<Point>& points, const fs::path& out, AnalyzeReport& report);
void write_observables_table(const RunRecord& record, const std::vector<Point>& points, const fs::path& out,
                             AnalyzeReport& report);
void write_transition_tables(const std::vector<Point>& points,
                             const std::map<GroupKey, TransitionGroup>& groups, double fit_q_max,
                             const fs::path& out, AnalyzeReport& report);
void write_spectrum_tables(const std::vector<Point>& points, double fit_q_max, const fs::path& out,
                           AnalyzeReport& report);
void write_harmonic_anchor(const std::vector<Point>& points, double fit_q_max, const fs::path& out,
                           AnalyzeReport& report);
void write_frame_tension_table(const RunRecord& record, const std::vector<Point>& points, const fs::path& out,
                               AnalyzeReport& report);
void write_tubes_table(const std::vector<Point>& points, const fs::path& out, AnalyzeReport& report);
// The distribution of b (the test field's coupling to the curvature under it) in each window of a
// staged point: production samples in the span (StagedSpan), pooled over the point's
// ladders by the window each replica held at the sample; `bins` bins over the range of every
// window's samples, density normalised per window; modes by find_curvature_modes.
struct CouplingDistribution {
  int window = 0;
  double lambda = 0;
  std::vector<double> edges, density;  // (bins + 1), (bins)
  std::int64_t samples = 0;
  double mean = 0, sd = 0;
  CurvatureModes modes;
};
std::vector<CouplingDistribution> coupling_distributions(const RunRecord& record, int point, StagedSpan span,
                                                         int bins);
void write_coupling_table(const RunRecord& record, const std::vector<Point>& points, StagedSpan span,
                          const fs::path& out, AnalyzeReport& report);
// Where each ladder replica (results row) spent the production samples of the span (StagedSpan):
// its mean window, the share of samples in windows k >= K / 2, and what it carries: the mean of
// its b and host curvature less the mean of the window it held (kT, 1/a0).
struct ReplicaWindows {
  int point = 0, ladder = 0, replica = 0;
  double mean_window = 0, upper_fraction = 0, b_offset = 0, host_curvature_offset = 0;
  std::int64_t samples = 0;
};
std::vector<ReplicaWindows> replica_windows(const RunRecord& record, StagedSpan span);
void write_replica_windows_table(const RunRecord& record, StagedSpan span, const fs::path& out,
                                 AnalyzeReport& report);
void write_curvature_tables(const RunRecord& record, const std::vector<Point>& points, const fs::path& out,
                            AnalyzeReport& report);

}  // namespace memtube
