#include "memtube/analyze.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "memtube/atomic_file.hpp"
#include "memtube/autocorrelation.hpp"
#include "memtube/curvature_histogram.hpp"
#include "memtube/curvature_modes.hpp"
#include "memtube/harmonic_insertion.hpp"
#include "memtube/move_counters.hpp"
#include "memtube/replica_estimate.hpp"
#include "memtube/results_file.hpp"
#include "memtube/series_observables.hpp"
#include "memtube/snapshot_file.hpp"
#include "memtube/spectrum_fit.hpp"
#include "memtube/staged_results.hpp"
#include "memtube/test_area_tension.hpp"
#include "memtube/thermodynamic_integration.hpp"
#include "memtube/transition_analysis.hpp"
#include "memtube/tubule_analysis.hpp"

namespace memtube {

namespace {

namespace fs = std::filesystem;

// Standard error of the mean of a correlated series from 5 blocks.
double block_error(const std::vector<double>& series) {
  constexpr int blocks = 5;
  if (series.size() < 2 * blocks) return std::nan("");
  const std::size_t length = series.size() / blocks;
  std::vector<double> means;
  for (int b = 0; b < blocks; ++b) {
    double s = 0;
    for (std::size_t i = b * length; i < (b + 1) * length; ++i) s += series[i];
    means.push_back(s / length);
  }
  double m = 0;
  for (double v : means) m += v / blocks;
  double q = 0;
  for (double v : means) q += (v - m) * (v - m);
  return std::sqrt(q / (blocks - 1) / blocks);
}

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
  double bar_mu_ex = std::nan(""), bar_mu_ex_err = std::nan("");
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

const TensionFit* find_fit(const std::vector<TensionFit>& fits, const std::string& method, double q_max) {
  for (const TensionFit& f : fits)
    if (f.method == method && std::abs(f.q_max - q_max) < 1e-9) return &f;
  return nullptr;
}

// The tension of the planar membrane: the exact relation on the spectrum with the tubules
// removed, or on the whole spectrum where no frame had a tubule.
const TensionFit* planar_tension(const Point& p, double q_max) {
  if (!p.planar_fits.empty()) return find_fit(p.planar_fits, "exact_planar", q_max);
  return find_fit(p.fits, "exact", q_max);
}

// n_P^crit (or its absence) rests on mu_ex, mu_p and mu_t of every point up to it: converged only
// if each of those that is finite has converged.
bool transition_converged(const std::vector<Point>& points, const std::vector<int>& members,
                          const Transition& t) {
  for (int i : members) {
    if (t.n_p_crit >= 0 && points[i].info->protein_count > t.n_p_crit) continue;
    if (!points[i].chemical_potentials_converged()) return false;
  }
  return true;
}

// Points that differ only in n_P form one transition curve.
using GroupKey = std::tuple<double, double, double, double, double, double>;
GroupKey group_of(const ReplicaInfo& r) {
  return {r.parameters.kappa,    r.parameters.sigma_bare,  r.parameters.c0,
          r.parameters.epsilon2, r.parameters.link_length, r.excess_area_target};
}

// Constant frame tension (runs with box moves): per point the tension the frame pulls with,
// the projected area it holds (mean, error, statistical inefficiency of A_p) and the test-area
// tension measured in the same samples, which in equilibrium must agree with tau (the average
// of dF/dA_p over the constant-tension ensemble is tau); box acceptance over the run.
void write_frame_tension_table(const RunRecord& record, const std::vector<Point>& points, const fs::path& out,
                               AnalyzeReport& report) {
  const std::size_t R = record.replicas.size(), C = record.move_counter_names.size();
  Csv csv(out / "frame_tension.csv",
          {"point", "n_p", "frame_tension", "projected_area", "projected_area_err", "projected_area_g",
           "excess_area", "test_area_gamma", "test_area_gamma_err", "test_area_zero_weight_plus",
           "test_area_zero_weight_minus", "box_acceptance", "box_floor_rejects", "replicas"});
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Point& p = points[i];
    std::vector<double> means, single;
    double g = 0, attempts = 0, accepts = 0, floor_rejects = 0;
    for (int r : p.replicas) {
      const std::vector<double> areas = record.series.production_values("projected_area", R, r);
      means.push_back(mean_or_nan(areas));
      g += statistical_inefficiency(areas) / p.replicas.size();
      if (p.replicas.size() == 1) single = areas;
      const std::int64_t* counts = record.chain.move_counts.data() + r * C;
      attempts += box_attempts < C ? counts[box_attempts] : 0;
      accepts += box_accepts < C ? counts[box_accepts] : 0;
      floor_rejects += box_floor_rejects < C ? counts[box_floor_rejects] : 0;
    }
    const Estimate area = over_replicas(means, block_error(single));
    csv << int(i) << p.info->protein_count << p.info->parameters.frame_tension << area.mean << area.error << g
        << p.excess_area.mean << p.test_area.gamma << p.test_area.gamma_err << p.test_area.zero_weight_plus
        << p.test_area.zero_weight_minus << (attempts > 0 ? accepts / attempts : std::nan(""))
        << static_cast<int>(floor_rejects) << int(p.replicas.size());
  }
  csv.commit(report);
}

// The harmonic anchor of each n_P = 0 point (harmonic_insertion.hpp; docs/method.md section 5):
// the Monge prediction of mu_ex at zero tension, at the test-area tension and at the spectrum's
// sigma, the lowest mode's amplitude against the tensionless one (a buckled frame's lowest mode
// is far larger), and for staged points the measured var_0(b), the Gaussian estimate and MBAR.
void write_harmonic_anchor(const std::vector<Point>& points, double fit_q_max, const fs::path& out,
                           AnalyzeReport& report) {
  Csv csv(out / "harmonic.csv", {"point",
                                 "n_p",
                                 "kappa",
                                 "c0",
                                 "epsilon2",
                                 "link_length",
                                 "projected_area",
                                 "excess_area",
                                 "harmonic_mu_ex_tensionless",
                                 "test_area_gamma",
                                 "test_area_gamma_err",
                                 "harmonic_mu_ex_gamma",
                                 "spectrum_sigma",
                                 "spectrum_sigma_err",
                                 "harmonic_mu_ex_sigma",
                                 "lowest_q",
                                 "lowest_hq2",
                                 "lowest_hq2_err",
                                 "lowest_hq2_tensionless",
                                 "staged_mu_ex",
                                 "staged_mu_ex_err",
                                 "mean0_a",
                                 "mean0_b",
                                 "var0_b",
                                 "gaussian_mu_ex",
                                 "gaussian_mu_ex_err",
                                 "samples0"});
  const double nan = std::nan("");
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Point& p = points[i];
    if (!p.info || p.info->protein_count != 0) continue;  // the anchor is for one field alone
    const MembraneParameters& m = p.info->parameters;
    HarmonicInsertionInput in;
    in.kappa = m.kappa;
    in.c0 = m.c0;
    in.epsilon2 = m.epsilon2;
    // The mean box (at constant frame tension the starting box scaled to <A_p>; else the box).
    const double stretch = std::sqrt(p.projected_area / (p.info->box_x * p.info->box_y));
    in.box_x = p.info->box_x * stretch;
    in.box_y = p.info->box_y * stretch;
    in.q_lattice =
        2 * std::acos(-1.0) / (std::sqrt(3.0) * m.link_length * stretch);  // the zone's inner radius
    auto anchor = [&](double sigma) {
      if (!std::isfinite(sigma)) return nan;
      in.sigma = sigma;
      return harmonic_insertion(in).mu_ex;
    };
    const TensionFit* fit = find_fit(p.fits, "exact", fit_q_max);
    const double sigma = fit && fit->ok ? fit->sigma : nan, sigma_err = fit && fit->ok ? fit->sigma_err : nan;
    const double area = p.projected_area;
    const SpectrumBin* lowest = p.spectrum.empty() ? nullptr : &p.spectrum.front();
    const double q = lowest ? lowest->q : nan;
    csv << int(i) << p.info->protein_count << m.kappa << m.c0 << m.epsilon2 << m.link_length << area
        << p.excess_area.mean << anchor(0.0) << p.test_area.gamma << p.test_area.gamma_err
        << anchor(p.test_area.gamma) << sigma << sigma_err << anchor(sigma) << q
        << (lowest ? lowest->hh : nan) << (lowest ? lowest->hh_err : nan)
        << 1 / (area * m.kappa * q * q * q * q) << (p.has_staged() ? p.staged.mu_ex : nan)
        << (p.has_staged() ? p.staged.mu_ex_err : nan) << p.gaussian.mean_a << p.gaussian.mean_b
        << p.gaussian.variance_b << p.gaussian.mu_ex << p.gaussian.mu_ex_err
        << static_cast<int>(p.gaussian.samples);
  }
  csv.commit(report);
}

}  // namespace

AnalyzeReport analyze_results(const std::string& results_file, const AnalyzeOptions& options) {
  const RunRecord record = read_results_file(results_file);
  fs::create_directories(options.out_dir);
  const fs::path out(options.out_dir);
  const std::size_t R = record.replicas.size();
  AnalyzeReport report;
  std::vector<Point> points(record.point_count);
  for (std::size_t r = 0; r < R; ++r) {
    const ReplicaInfo& info = record.replicas[r];
    Point& p = points.at(info.point);
    // Only the lambda = 0 windows sample the physical ensemble of n_P fields.
    if (info.window <= 0) p.replicas.push_back(static_cast<int>(r));
    if (!p.info) p.info = &record.replicas[r];
  }
  const int vertices = record.chain.vertex_count;
  for (StagedPoint& staged : staged_points(record, options.staged_from)) {
    Point& p = points[staged.point];
    if (staged.ladders.empty()) continue;
    p.ladders = std::move(staged.ladders);
    p.lambdas = std::move(staged.lambdas);
    p.exchange_acceptance = std::move(staged.exchange_acceptance);
    p.round_trips = staged.round_trips;
    p.flow = std::move(staged.flow);
    p.analysed_round_trips = staged.analysed_round_trips;
    p.ladders_crossed = staged.ladders_crossed;
    p.mu_ex_first_half = staged.mu_ex_first_half;
    p.mu_ex_second_half = staged.mu_ex_second_half;
    p.ladder_mu_ex = staged.ladder_mu_ex;
    p.forward_mu_ex = staged.forward_mu_ex;
    p.backward_mu_ex = staged.backward_mu_ex;
    p.du_dlambda_mean = staged.du_dlambda_mean;
    p.du_dlambda_err = staged.du_dlambda_err;
    p.bar_mu_ex = staged.bar_mu_ex;
    p.bar_mu_ex_err = staged.bar_mu_ex_err;
    p.ladder_agreement = staged.ladder_agreement;
    p.halves_agreement = staged.halves_agreement;
    p.gaussian = staged.gaussian;
    p.unconverged = unconverged_reasons(staged, ";");  // no commas inside a CSV cell
    p.staged = std::move(staged.estimate);
  }

  // Excess area and chemical potentials per point.
  for (Point& p : points) {
    std::vector<double> areas;
    std::vector<double> single_series;
    for (int r : p.replicas) {
      const std::vector<double> series = record.series.production_values("excess_area", R, r);
      areas.push_back(mean_or_nan(series));
      if (p.replicas.size() == 1) single_series = series;
    }
    p.excess_area = over_replicas(areas, block_error(single_series));
    p.projected_area = p.info->box_x * p.info->box_y;
    if (record.chain.moves_box()) {
      double sum = 0, n = 0;
      for (int r : p.replicas)
        for (double a : record.series.production_values("projected_area", R, r)) sum += a, n += 1;
      if (n > 0) p.projected_area = sum / n;
    }
    std::vector<const WidomRecord*> widom;
    for (int r : p.replicas) widom.push_back(&record.widom[r]);
    const double test_site = p.has_staged() ? staged_test_site_shift(vertices, p.info->protein_count) : 0.0;
    for (int k = 0; k < 3; ++k) {
      p.mu[k] = pool_widom(widom, static_cast<WidomKind>(k));
      p.mu[k].mu += test_site;
      for (int r : p.replicas)
        p.replica_mu[k].push_back(summarize_widom(record.widom[r], static_cast<WidomKind>(k)).mu + test_site);
    }
  }

  // Frame tension by the test-area method from the production samples.
  if (record.test_area_epsilon > 0)
    for (Point& p : points) {
      std::vector<std::vector<double>> plus, minus;
      for (int r : p.replicas) {
        plus.push_back(record.series.production_values("test_area_plus", R, r));
        minus.push_back(record.series.production_values("test_area_minus", R, r));
      }
      p.test_area = test_area_tension(plus, minus, record.chain.vertex_count, p.projected_area,
                                      record.test_area_epsilon);
    }

  // Undulation spectra and tension fits, at the chosen q_max and against it.
  std::vector<double> q_max_values;
  for (double q : {0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0})
    if (q <= record.spectrum_q_max + 1e-12 && std::abs(q - options.fit_q_max) > 1e-9)
      q_max_values.push_back(q);
  q_max_values.push_back(options.fit_q_max);
  std::sort(q_max_values.begin(), q_max_values.end());
  for (Point& p : points) {
    std::vector<SpectrumAccumulator> spectra;
    for (int r : p.replicas)
      if (r < static_cast<int>(record.spectrum.size()))
        spectra.push_back(spectrum_at_mean_box(record.spectrum[r], p.projected_area));
    if (spectra.empty() || spectra.front().q.empty()) continue;
    p.spectrum = bin_spectrum(spectra, options.spectrum_bin_width, record.spectrum_q_max);
    const double area = p.info->box_x * p.info->box_y;
    p.fits = fits_against_q_max(p.spectrum, area, q_max_values);
  }

  // Tubules from the production snapshots.
  const fs::path folder = fs::path(results_file).parent_path();
  std::vector<std::vector<TubeCensus>> per_replica(R);
  std::vector<SpectrumAccumulator> planar(R);
  std::vector<char> frames_with_tubes(points.size(), 0);
  for (std::size_t s = 0; s < record.snapshot_steps.size(); ++s) {
    if (record.snapshot_steps[s] <= record.equilibration_steps) continue;
    const fs::path file = folder / record.snapshot_files[s];
    if (!fs::exists(file))
      throw std::runtime_error("snapshot " + file.string() + " listed in the results is missing");
    const std::string name = "damaged results file: snapshot " + record.snapshot_files[s] + ": ";
    if (!fs::is_regular_file(file)) throw std::runtime_error(name + "not a regular file");
    // The file the run wrote, byte for byte (format 3): not a damaged copy, not another run's frame.
    if (!record.snapshot_hashes.empty() && snapshot_file_hash(file.string()) != record.snapshot_hashes[s])
      throw std::runtime_error(name + "its content differs from the file the results file lists");
    const SnapshotFrame frame = read_snapshot_file(file.string());
    // The frame the results file lists: its step, every replica, the run's membranes and boxes.
    if (frame.step != record.snapshot_steps[s])
      throw std::runtime_error(name + "holds step " + std::to_string(frame.step) +
                               ", the results file lists " + std::to_string(record.snapshot_steps[s]));
    if (frame.meshes.size() != R)
      throw std::runtime_error(name + std::to_string(frame.meshes.size()) + " replicas, the run has " +
                               std::to_string(R));
    // The box: the replica table's, or with box moves (frame tension) one at or above its floor.
    for (std::size_t r = 0; r < R; ++r) {
      const ReplicaInfo& info = record.replicas[r];
      const bool moving = r < record.chain.box_step.size() && record.chain.box_step[r] > 0;
      const auto& box = frame.meshes[r].box.length;
      const bool box_ok = moving ? box[0] >= info.box_floor_x() && box[1] >= info.box_floor_y()
                                 : box[0] == info.box_x && box[1] == info.box_y;
      if (frame.meshes[r].vertex_count() != record.chain.vertex_count || !box_ok)
        throw std::runtime_error(name + "replica " + std::to_string(r) + " is not a membrane of this run");
    }
    for (std::size_t r = 0; r < frame.meshes.size() && r < R; ++r) {
      const Mesh& mesh = frame.meshes[r];
      // A staged run's lambda = 0 test field (its last field) is no protein of the n_P.
      std::vector<int> proteins = frame.proteins[r];
      if (record.replicas[r].window == 0 && !proteins.empty()) proteins.pop_back();
      per_replica[r].push_back(
          count_tubes(mesh, frame.mean_curvature[r], proteins, options.tube_cut, options.tube_min_size));
      // Planar part only ([S] App. A): tubules with their necks take no height and no field.
      const TubeCensus& census_now = per_replica[r].back();
      if (census_now.tubes > 0) frames_with_tubes[record.replicas[r].point] = 1;
      if (planar[r].q.empty() && record.spectrum_q_max > 0)
        planar[r] = SpectrumAccumulator(
            Box{{record.replicas[r].box_x, record.replicas[r].box_y}, {true, true}}, record.spectrum_q_max);
      if (planar[r].q.empty()) continue;
      planar[r].add_planar(mesh, tubule_mask(mesh, census_now), frame.spontaneous_curvature[r]);
    }
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!frames_with_tubes[i]) continue;
    std::vector<SpectrumAccumulator> spectra;
    for (int r : points[i].replicas)
      if (planar[r].frames > 0) spectra.push_back(spectrum_at_mean_box(planar[r], points[i].projected_area));
    if (spectra.empty()) continue;
    Point& p = points[i];
    p.planar_spectrum = bin_spectrum(spectra, options.spectrum_bin_width, record.spectrum_q_max);
    const double area = p.info->box_x * p.info->box_y;
    p.planar_fits = fits_against_q_max(p.planar_spectrum, area, q_max_values);
    for (TensionFit& f : p.planar_fits) f.method += "_planar";
  }
  for (Point& p : points) {
    std::vector<double> tubes, vpt, ppt, free_fields, single_tubes;
    double g_sum = 0, effective = 0;
    int series = 0;
    for (int r : p.replicas) {
      const auto& frames = per_replica[r];
      if (frames.empty()) continue;
      double t = 0, v = 0, f = 0, n1 = 0;
      int with_tubes = 0;
      std::vector<double> n1_series;
      for (const auto& c : frames) {
        t += c.tubes;
        n1 += c.proteins_outside;
        n1_series.push_back(c.proteins_outside);
        if (c.tubes > 0) {
          v += c.vertices_per_tube;
          f += c.proteins_per_tube;
          ++with_tubes;
        }
      }
      tubes.push_back(t / frames.size());
      free_fields.push_back(n1 / frames.size());
      vpt.push_back(with_tubes ? v / with_tubes : 0.0);
      ppt.push_back(with_tubes ? f / with_tubes : 0.0);
      p.frames += static_cast<int>(frames.size());
      const double g = statistical_inefficiency(n1_series);
      g_sum += g;
      effective += n1_series.size() / g;
      ++series;
      if (p.replicas.size() == 1)
        for (const auto& c : frames) single_tubes.push_back(c.tubes);
    }
    p.tubes = over_replicas(tubes, block_error(single_tubes));
    p.vertices_per_tube = over_replicas(vpt, std::nan(""));
    p.proteins_per_tube = over_replicas(ppt, std::nan(""));
    p.free_fields = over_replicas(free_fields, std::nan(""));
    if (series > 0) {
      p.free_fields_g = g_sum / series;
      p.free_fields_ess = effective;
    }
  }

  // Tables.
  {
    Csv csv(out / "mu_ex.csv", {"point",
                                "kappa",
                                "c0",
                                "epsilon2",
                                "link_length",
                                "excess_area",
                                "n_p",
                                "mu_ex",
                                "mu_ex_err",
                                "mu_p",
                                "mu_p_err",
                                "mu_t",
                                "mu_t_err",
                                "excess_area_err",
                                "ess_ex",
                                "ess_p",
                                "ess_t",
                                "replicas",
                                "projected_area",
                                "replicas_p",
                                "replicas_t",
                                "mu_ex_boot_err",
                                "mu_p_boot_err",
                                "mu_t_boot_err",
                                "converged_ex",
                                "converged_p",
                                "converged_t"});
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Point& p = points[i];
      csv << int(i) << p.info->parameters.kappa << p.info->parameters.c0 << p.info->parameters.epsilon2
          << p.info->parameters.link_length << p.excess_area.mean << p.info->protein_count << p.mu[0].mu
          << p.mu[0].error() << p.mu[1].mu << p.mu[1].error() << p.mu[2].mu << p.mu[2].error()
          << p.excess_area.error << p.mu[0].effective_sample_size << p.mu[1].effective_sample_size
          << p.mu[2].effective_sample_size << int(p.replicas.size()) << p.projected_area << p.mu[1].replicas
          << p.mu[2].replicas;
      for (const PooledWidom& m : p.mu) csv << m.bootstrap_error;
      for (const PooledWidom& m : p.mu) csv << int(m.converged);
    }
    csv.commit(report);
  }
  if (record.staged.windows > 0) {
    Csv csv(out / "staged.csv", {"point",
                                 "kappa",
                                 "c0",
                                 "epsilon2",
                                 "link_length",
                                 "excess_area",
                                 "n_p",
                                 "windows",
                                 "ladders",
                                 "mu_ex",
                                 "mu_ex_err",
                                 "mu_p",
                                 "mu_p_err",
                                 "mu_t",
                                 "mu_t_err",
                                 "exclusion",
                                 "smallest_overlap",
                                 "converged",
                                 "block_length",
                                 "blocks_per_replica",
                                 "samples",
                                 "round_trips",
                                 "min_exchange_acceptance",
                                 "widom_mu_ex",
                                 "widom_mu_ex_err",
                                 "widom_ess",
                                 "mu_ex_first_half",
                                 "mu_ex_second_half",
                                 "support_p",
                                 "support_t",
                                 "converged_p",
                                 "converged_t",
                                 "analysed_round_trips",
                                 "ladders_crossed",
                                 "flow_step_from",
                                 "flow_step_to",
                                 "flow_largest_fall",
                                 "ladder_mu_ex_sem",
                                 "ladders_agree",
                                 "halves_agree",
                                 "unconverged_reasons",
                                 "ti_mu_ex",
                                 "ti_mu_ex_err",
                                 "bar_mu_ex",
                                 "bar_mu_ex_err"});
    Csv ladder_values(out / "staged_ladders.csv", {"point", "ladder", "mu_ex"});
    Csv windows(out / "staged_windows.csv",
                {"point", "window", "lambda", "free_energy", "overlap_next", "exchange_acceptance_next",
                 "up_fraction", "labelled_visits", "du_dlambda_mean", "du_dlambda_err"});
    Csv convergence(out / "staged_convergence.csv", {"point", "fraction", "forward_mu_ex", "backward_mu_ex"});
    Csv overlaps(out / "staged_overlap.csv", {"point", "i", "j", "overlap"});
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Point& p = points[i];
      if (!p.has_staged()) continue;
      const StagedEstimate& e = p.staged;
      const double min_acceptance =
          *std::min_element(p.exchange_acceptance.begin(), p.exchange_acceptance.end());
      csv << int(i) << p.info->parameters.kappa << p.info->parameters.c0 << p.info->parameters.epsilon2
          << p.info->parameters.link_length << p.excess_area.mean << p.info->protein_count
          << int(p.lambdas.size()) << int(p.ladders.size()) << e.mu_ex << e.mu_ex_err << e.mu_p << e.mu_p_err
          << e.mu_t << e.mu_t_err << e.exclusion << e.smallest_overlap << int(e.converged) << e.block_length
          << e.blocks_per_replica << e.samples << static_cast<double>(p.round_trips) << min_acceptance
          << (p.mu[0].insertions > 0 ? p.mu[0].mu : std::nan("")) << p.mu[0].error()
          << p.mu[0].effective_sample_size << p.mu_ex_first_half << p.mu_ex_second_half << e.support_p
          << e.support_t << int(e.converged_p) << int(e.converged_t)
          << static_cast<double>(p.analysed_round_trips) << int(p.ladders_crossed)
          << (p.flow.step_from >= 0 ? double(p.flow.step_from) : std::nan(""))
          << (p.flow.step_to >= 0 ? double(p.flow.step_to) : std::nan("")) << p.flow.largest_fall
          << p.ladder_agreement.standard_error << int(p.ladder_agreement.agree)
          << int(p.halves_agreement.agree) << p.unconverged;
      // No sample after --staged-from: no window mean, no integral.
      const TrapezoidIntegral ti = p.du_dlambda_mean.size() == p.lambdas.size()
                                       ? trapezoid_integral(p.lambdas, p.du_dlambda_mean, p.du_dlambda_err)
                                       : TrapezoidIntegral{std::nan(""), std::nan("")};
      csv << ti.value + e.exclusion << ti.error << p.bar_mu_ex << p.bar_mu_ex_err;
      for (std::size_t f = 0; f < p.forward_mu_ex.size(); ++f)
        convergence << int(i) << double(f + 1) / 10 << p.forward_mu_ex[f] << p.backward_mu_ex[f];
      for (std::size_t l = 0; l < p.ladder_mu_ex.size(); ++l)
        ladder_values << int(i) << p.ladders[l] << p.ladder_mu_ex[l];
      const int K = static_cast<int>(p.lambdas.size());
      for (int k = 0; k < K; ++k) {
        const bool last = k + 1 == K;
        windows << int(i) << k << p.lambdas[k]
                << (e.free_energies.size() == K ? e.free_energies(k) : std::nan(""))
                << (!last && e.overlap.rows() == K ? e.overlap(k, k + 1) : std::nan(""))
                << (!last ? p.exchange_acceptance[k] : std::nan(""))
                << (k < int(p.flow.up_fraction.size()) ? p.flow.up_fraction[k] : std::nan(""))
                << (k < int(p.flow.labelled.size()) ? static_cast<double>(p.flow.labelled[k]) : std::nan(""))
                << (k < int(p.du_dlambda_mean.size()) ? p.du_dlambda_mean[k] : std::nan(""))
                << (k < int(p.du_dlambda_err.size()) ? p.du_dlambda_err[k] : std::nan(""));
      }
      if (e.overlap.rows() == K)
        for (int a = 0; a < K; ++a)
          for (int b = 0; b < K; ++b) overlaps << int(i) << a << b << e.overlap(a, b);
    }
    csv.commit(report);
    windows.commit(report);
    overlaps.commit(report);
    ladder_values.commit(report);
    convergence.commit(report);
  }
  {
    // Production means of the time series per replica, then over replicas.
    // One mean (and error) per tabulated series observable, in the table's order.
    std::vector<std::string> header{"point", "n_p"};
    std::vector<const SeriesObservable*> tabulated;
    for (const SeriesObservable& o : series_observables()) {
      if (o.tabulated == Tabulated::no || !records(o, record.test_area_epsilon, record.format_version))
        continue;
      tabulated.push_back(&o);
      header.push_back(o.name);
      if (o.tabulated == Tabulated::mean_and_error) header.push_back(std::string(o.name) + "_err");
    }
    for (const char* column : {"replicas", "energy_g", "energy_ess", "excess_area_g", "excess_area_ess",
                               "equilibration_detected_step", "equilibration_fixed_step"})
      header.push_back(column);
    Csv csv(out / "observables.csv", header);
    // The correlation columns: energy and excess area.
    const char* const names[] = {"energy", "excess_area"};
    const std::vector<const std::vector<Real>*> columns{&record.series.column(names[0]),
                                                        &record.series.column(names[1])};
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Point& p = points[i];
      csv << int(i) << p.info->protein_count;
      for (const SeriesObservable* o : tabulated) {
        std::vector<double> means, single;
        for (int r : p.replicas) {
          const std::vector<double> values = record.series.production_values(o->name, R, r);
          means.push_back(mean_or_nan(values));
          if (p.replicas.size() == 1) single = values;
        }
        const Estimate e = over_replicas(means, block_error(single));
        csv << e.mean;
        if (o->tabulated == Tabulated::mean_and_error) csv << e.error;
      }
      csv << int(p.replicas.size());
      // Correlation of the production samples (mean g over replicas, effective samples summed)
      // and the equilibrated start detected on each replica's whole energy series (the latest).
      std::int64_t detected = 0;
      for (int c = 0; c < 2; ++c) {
        double g_sum = 0, effective = 0;
        for (int r : p.replicas) {
          std::vector<double> whole;
          for (std::size_t s = 0; s < record.series.samples(); ++s) whole.push_back((*columns[c])[s * R + r]);
          const std::vector<double> production = record.series.production_values(names[c], R, r);
          const double g = statistical_inefficiency(production);
          g_sum += g;
          effective += production.size() / g;
          if (c == 0 && whole.size() >= 3) {
            const Equilibration e = detect_equilibration(whole, std::max<std::size_t>(1, whole.size() / 200));
            detected = std::max(detected, record.series.step[e.start]);
          }
        }
        csv << g_sum / p.replicas.size() << effective;
      }
      csv << static_cast<double>(detected) << static_cast<double>(record.equilibration_steps);
    }
    csv.commit(report);
  }
  std::map<GroupKey, Transition> transitions;
  std::map<GroupKey, bool> converged_transition;
  std::map<GroupKey, std::vector<int>> groups;
  for (std::size_t i = 0; i < points.size(); ++i)
    groups[group_of(*points[i].info)].push_back(static_cast<int>(i));
  {
    Csv transition(out / "transition.csv", {"kappa",
                                            "c0",
                                            "epsilon2",
                                            "excess_area",
                                            "n_p_crit",
                                            "n_p_crit_resolution",
                                            "n_p_crit_replicas",
                                            "mu_max",
                                            "mu_max_err",
                                            "dmu_pt_after",
                                            "dmu_pt_after_sd",
                                            "dmu_pt_after_points",
                                            "dmu_pt_at_crit",
                                            "dmu_pt_at_crit_err",
                                            "n_p_drop",
                                            "sigma_star",
                                            "sigma_star_err",
                                            "link_length",
                                            "points",
                                            "converged"});
    Csv micelle(out / "micelle.csv", {"kappa", "c0", "epsilon2", "excess_area", "m", "m_err", "zeta",
                                      "zeta_err", "n_p_star", "n_p_star_err", "rms", "points"});
    for (const auto& [key, members] : groups) {
      std::vector<ChemicalPotentialPoint> curve;
      for (int i : members) curve.push_back(points[i].chemical_potentials());
      const Transition t = find_transition(curve);
      transitions[key] = t;
      converged_transition[key] = transition_converged(points, members, t);
      // n_P^crit of each replica index alone (the k-th replica of every point).
      std::size_t most = 0;
      for (int i : members) most = std::max(most, points[i].replicas.size());
      std::string per_replica_crit;
      for (std::size_t k = 0; k < most; ++k) {
        std::vector<ChemicalPotentialPoint> own;
        for (int i : members) {
          const Point& p = points[i];
          if (k >= p.replicas.size()) continue;
          own.push_back(
              {p.info->protein_count, p.replica_mu[0][k], 0, p.replica_mu[1][k], 0, p.replica_mu[2][k], 0});
        }
        if (k > 0) per_replica_crit += ' ';
        per_replica_crit += std::to_string(find_transition(own).n_p_crit);
      }
      const Point& first = points[members.front()];
      // The group's excess area: the target when the config gave one, else the measured A/A_p
      // at its smallest n_P.
      int lowest = members.front();
      for (int i : members)
        if (points[i].info->protein_count < points[lowest].info->protein_count) lowest = i;
      const double area = first.info->excess_area_target > 0 ? first.info->excess_area_target
                                                             : points[lowest].excess_area.mean;
      double sigma_star = std::nan(""), sigma_star_err = std::nan("");
      for (int i : members)
        if (points[i].info->protein_count == t.n_p_crit) {
          const TensionFit* f = planar_tension(points[i], options.fit_q_max);
          if (f && f->ok) {
            sigma_star = f->sigma;
            sigma_star_err = f->sigma_err;
          }
        }
      transition << first.info->parameters.kappa << first.info->parameters.c0
                 << first.info->parameters.epsilon2 << area << t.n_p_crit << t.n_p_crit_resolution
                 << per_replica_crit << t.mu_max << t.mu_max_err << t.dmu_pt_after << t.dmu_pt_after_sd
                 << t.dmu_pt_after_points << t.dmu_pt_at_crit << t.dmu_pt_at_crit_err << t.n_p_drop
                 << sigma_star << sigma_star_err << first.info->parameters.link_length << int(members.size())
                 << int(converged_transition[key]);
      std::vector<double> n_p, n_1, n_ppt;
      for (int i : members) {
        if (points[i].frames == 0) continue;
        n_p.push_back(points[i].info->protein_count);
        n_1.push_back(points[i].free_fields.mean);
        n_ppt.push_back(points[i].proteins_per_tube.mean);
      }
      const MicelleFit fit = fit_micelle_model(n_p, n_1, n_ppt);
      micelle << first.info->parameters.kappa << first.info->parameters.c0 << first.info->parameters.epsilon2
              << area << (fit.converged ? fit.m : std::nan("")) << fit.m_err
              << (fit.converged ? fit.zeta : std::nan("")) << fit.zeta_err
              << (fit.converged ? fit.n_star : std::nan("")) << fit.n_star_err << fit.rms << int(n_p.size());
    }
    transition.commit(report);
    micelle.commit(report);
  }
  {
    Csv spectrum(out / "spectrum.csv",
                 {"point", "q", "hq2", "hq2_err", "h_h0q", "h0q2", "modes", "replicas", "source"});
    Csv tension(out / "tension.csv",
                {"point", "kappa_fit", "kappa_err", "sigma_fit", "sigma_err", "method", "q_max", "bins",
                 "reduced_chi2", "ok", "flag", "selected", "gamma", "gamma_err", "gamma_energy",
                 "gamma_energy_err", "gamma_contact", "gamma_contact_err", "test_area_zero_weight"});
    for (std::size_t i = 0; i < points.size(); ++i) {
      for (const auto& b : points[i].spectrum)
        spectrum << int(i) << b.q << b.hh << b.hh_err << b.h_h0 << b.h0h0 << b.modes << b.replicas
                 << std::string("run");
      for (const auto& b : points[i].planar_spectrum)
        spectrum << int(i) << b.q << b.hh << b.hh_err << b.h_h0 << b.h0h0 << b.modes << b.replicas
                 << std::string("planar_snapshots");
      for (const auto* fits : {&points[i].fits, &points[i].planar_fits})
        for (const TensionFit& f : *fits)
          tension << int(i) << f.kappa << f.kappa_err << f.sigma << f.sigma_err << f.method << f.q_max
                  << f.bins << f.reduced_chi2 << int(f.ok) << f.flag
                  << int(std::abs(f.q_max - options.fit_q_max) < 1e-9) << points[i].test_area.gamma
                  << points[i].test_area.gamma_err << points[i].test_area.energy
                  << points[i].test_area.energy_err << points[i].test_area.contact
                  << points[i].test_area.contact_err << points[i].test_area.zero_weight_minus;
    }
    spectrum.commit(report);
    tension.commit(report);
    write_harmonic_anchor(points, options.fit_q_max, out, report);
  }
  if (record.chain.moves_box()) write_frame_tension_table(record, points, out, report);
  {
    Csv tubes(out / "tubes.csv", {"point", "n_p", "n_tubes", "n_tubes_err", "n_vpt", "n_vpt_err", "n_ppt",
                                  "n_ppt_err", "n_1", "n_1_err", "frames", "n_1_g", "n_1_ess"});
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Point& p = points[i];
      tubes << int(i) << p.info->protein_count << p.tubes.mean << p.tubes.error << p.vertices_per_tube.mean
            << p.vertices_per_tube.error << p.proteins_per_tube.mean << p.proteins_per_tube.error
            << p.free_fields.mean << p.free_fields.error << p.frames << p.free_fields_g << p.free_fields_ess;
    }
    tubes.commit(report);
  }
  {
    Csv hist(out / "curvature_hist.csv", {"point", "h_low", "h_high", "density"});
    Csv modes(out / "curvature_modes.csv", {"point", "n_p", "bimodal", "main_mode", "second_mode", "cut"});
    const int bins = record.curvature_bins;
    const double width = (record.curvature_max - record.curvature_min) / bins;
    for (std::size_t i = 0; i < points.size(); ++i) {
      std::vector<double> counts(bins, 0.0), edges;
      double outside = 0;
      for (int r : points[i].replicas) {
        for (int b = 0; b < bins; ++b) counts[b] += record.curvature_counts[r * bins + b];
        outside += record.curvature_outside[2 * r] + record.curvature_outside[2 * r + 1];
      }
      const std::vector<double> density = curvature_density(counts, outside, width);
      for (int b = 0; b <= bins; ++b) edges.push_back(record.curvature_min + b * width);
      for (int b = 0; b < bins; ++b) hist << int(i) << edges[b] << edges[b + 1] << density[b];
      const CurvatureModes m = find_curvature_modes(edges, density);
      modes << int(i) << points[i].info->protein_count << int(m.bimodal) << m.main_mode
            << (m.bimodal ? m.second_mode : std::nan("")) << (m.bimodal ? m.cut : std::nan(""));
    }
    hist.commit(report);
    modes.commit(report);
  }
  std::ostringstream summary;
  summary << results_file << ": " << points.size() << " points, " << R << " replicas, status "
          << record.status << "\n";
  for (const auto& [key, members] : groups) {
    const Transition& t = transitions[key];
    const auto& info = *points[members.front()].info;
    summary << "  kappa " << info.parameters.kappa << ", C0 " << info.parameters.c0 << ", eps2 "
            << info.parameters.epsilon2 << ", l " << info.parameters.link_length << ": n_P^crit "
            << (t.n_p_crit >= 0 ? std::to_string(t.n_p_crit) : std::string("none in range"))
            << (converged_transition[key]
                    ? ""
                    : (points[members.front()].has_staged()
                           ? " (UNCONVERGED: an MBAR overlap below 0.03 or too few blocks)"
                           : " (UNCONVERGED: a Widom ESS below 50)"))
            << "\n";
  }
  report.summary = summary.str();
  return report;
}

}  // namespace memtube
