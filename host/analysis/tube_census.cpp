// The tube census of `memtube analyze`: tubules counted on every production snapshot (the
// frames checked against the results file first), the planar spectrum with the tubules and their
// necks removed, and per point the tube statistics and the free fields n_1 (docs/analysis.md).
#include "host/analysis/analysis_point.hpp"
#include "memtube/autocorrelation.hpp"
#include "memtube/snapshot_file.hpp"

namespace memtube {

void census_tubes(const RunRecord& record, const std::string& results_file, const AnalyzeOptions& options,
                  const std::vector<double>& q_max_values, std::vector<Point>& points);

namespace {

// Snapshot s of the record, read and checked: the file the run wrote (its hash), the step the
// record lists, every replica, the run's membranes and boxes.
SnapshotFrame checked_snapshot(const RunRecord& record, const fs::path& folder, std::size_t s) {
  const std::size_t R = record.replicas.size();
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
    throw std::runtime_error(name + "holds step " + std::to_string(frame.step) + ", the results file lists " +
                             std::to_string(record.snapshot_steps[s]));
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
  return frame;
}

// Per replica, the census of each production frame and the planar spectrum.
struct Census {
  std::vector<std::vector<TubeCensus>> per_replica;
  std::vector<SpectrumAccumulator> planar;
  std::vector<char> frames_with_tubes;  // per point
};

void add_frame(const RunRecord& record, const AnalyzeOptions& options, const SnapshotFrame& frame,
               Census& census) {
  const std::size_t R = record.replicas.size();
  auto& per_replica = census.per_replica;
  auto& planar = census.planar;
  auto& frames_with_tubes = census.frames_with_tubes;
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
      planar[r] = SpectrumAccumulator(Box{{record.replicas[r].box_x, record.replicas[r].box_y}, {true, true}},
                                      record.spectrum_q_max);
    if (planar[r].q.empty()) continue;
    planar[r].add_planar(mesh, tubule_mask(mesh, census_now), frame.spontaneous_curvature[r]);
  }
}

// The planar spectrum and its fits, for the points with a tubule in some frame.
void fit_planar_spectra(const RunRecord& record, const AnalyzeOptions& options,
                        const std::vector<double>& q_max_values, const Census& census,
                        std::vector<Point>& points) {
  const auto& planar = census.planar;
  const auto& frames_with_tubes = census.frames_with_tubes;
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
}

// Tubes, vertices and fields per tube, free fields n_1 (with their correlation) per point.
void summarize_tubes(const Census& census, Point& p) {
  const auto& per_replica = census.per_replica;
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

}  // namespace

void census_tubes(const RunRecord& record, const std::string& results_file, const AnalyzeOptions& options,
                  const std::vector<double>& q_max_values, std::vector<Point>& points) {
  const std::size_t R = record.replicas.size();
  const fs::path folder = fs::path(results_file).parent_path();
  Census census{std::vector<std::vector<TubeCensus>>(R), std::vector<SpectrumAccumulator>(R),
                std::vector<char>(points.size(), 0)};
  for (std::size_t s = 0; s < record.snapshot_steps.size(); ++s) {
    if (record.snapshot_steps[s] <= record.equilibration_steps) continue;
    add_frame(record, options, checked_snapshot(record, folder, s), census);
  }
  fit_planar_spectra(record, options, q_max_values, census, points);
  for (Point& p : points) summarize_tubes(census, p);
}

}  // namespace memtube
