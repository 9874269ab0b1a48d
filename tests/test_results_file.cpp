#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>

#include <fstream>

#include "memtube/lattice.hpp"
#include "memtube/replica_table.hpp"
#include "memtube/results_file.hpp"
#include "memtube/run_config.hpp"
#include "memtube/series_observables.hpp"
#include "memtube/snapshot_file.hpp"

namespace memtube {
namespace {

namespace fs = std::filesystem;

fs::path scratch_folder(const std::string& name) {
  const fs::path folder =
      fs::temp_directory_path() / ("memtube_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

// A record of the run its config text describes (the readers check the replica table, the
// settings and every count against it): two sweep points of a 6 x 6 membrane, two production
// samples, three Widom samples of five insertions.
RunRecord sample_record(const std::string& extra_output = "") {
  RunRecord r;
  r.code_version = "test";
  r.config_text =
      "[membrane]\nnx = 6\nny = 6\n[proteins]\nc0 = [0.5, 1.5]\ncount = [1]\n[run]\nsteps = "
      "10\nequilibration_fraction = 0.4\nseed = "
      "77\nreplicas = 1\n"
      "[widom]\ninterval = 2\ninsertions = 5\nhistogram_bins = 4\nblock_samples = "
      "1\n[output]\nsample_interval = 5\n"
      "curvature_bins = 3\n"
      "curvature_min = -1.0\ncurvature_max = 2.0\nspectrum_q_max = 1.5\n" +
      extra_output;
  r.config_name = "inline";
  const RunConfig config = parse_run_config(r.config_text);
  r.seed = 77;
  r.total_steps = 10;
  r.first_run_steps = config.run.steps;
  r.equilibration_steps = equilibration_steps(config);  // 4: the fraction 0.4 of 10
  r.point_count = 2;
  r.move_counter_names = {"a", "b"};
  r.replicas = replica_table(config, sweep_points(config));
  for (int k = 0; k < 2; ++k) {
    r.replicas[k].cells_x = 2 + 2 * k;
    r.replicas[k].cells_y = 2;
    r.replicas[k].protein_checkerboard = k;
  }
  r.test_area_epsilon = config.output.test_area_epsilon;
  r.series.step = {5, 10};
  r.series.production = {1, 1};
  for (const SeriesObservable& o : series_observables())
    if (!o.needs_test_area || r.test_area_epsilon > 0) r.series.column(o.name) = {0.5, 0.25, 0.75, 1.0};
  // After the tuner (half of equilibration) every row holds the checkpoint's vertex step.
  r.series.column("vertex_step") = {0.1, 0.2, 0.1, 0.2};
  // A fixed box: every sample's A_p is the replica's box.
  const double area0 = r.replicas[0].box_x * r.replicas[0].box_y,
               area1 = r.replicas[1].box_x * r.replicas[1].box_y;
  r.series.column("projected_area") = {area0, area1, area0, area1};
  r.curvature_bins = 3;
  r.curvature_min = -1;
  r.curvature_max = 2;
  // Each replica bins its 36 vertices at each of the 2 production samples.
  r.curvature_counts = {10, 20, 30, 40, 20, 10};
  r.curvature_outside = {5, 7, 2, 0};
  r.widom_settings = config.widom;
  for (int k = 0; k < 2; ++k) {
    WidomRecord w{WidomAccumulator(r.widom_settings), {}, WidomAccumulator(r.widom_settings)};
    for (int b = 0; b < 3; ++b) {
      WidomAccumulator block(r.widom_settings);
      for (int i = 0; i < 5; ++i) {
        const double energy = 40.0 + 7.3 * i + b + 11 * k, curvature = 0.2 * i - 0.3;
        block.add(r.widom_settings, energy, curvature, i == 4);
        w.total.add(r.widom_settings, energy, curvature, i == 4);
      }
      w.blocks.push_back(block);
    }
    r.widom.push_back(w);
  }
  r.widom_samples = 3;
  LatticeSpec spec;
  spec.nx = 6;
  spec.ny = 6;
  const Mesh mesh = build_hexagonal_lattice(spec);
  r.spectrum_q_max = 1.5;
  for (int k = 0; k < 2; ++k) {
    SpectrumAccumulator s(Box{{r.replicas[k].box_x, r.replicas[k].box_y}, {true, true}}, 1.5);
    for (std::size_t i = 0; i < s.q.size(); ++i) s.hh[i] = 0.1 * i + k;
    s.frames = 2;
    r.spectrum.push_back(s);
  }
  r.snapshot_steps = {5};
  r.snapshot_files = {"x.snapshots/step_5.h5"};
  r.snapshot_hashes = {0xfedcba9876543210ULL};
  ChainState& c = r.chain;
  c.step = 10;
  c.replica_count = 2;
  c.vertex_count = mesh.vertex_count();
  c.max_proteins = 1;
  for (int k = 0; k < 2; ++k)
    for (int v = 0; v < mesh.vertex_count(); ++v) {
      for (Real x : mesh.positions[v]) c.positions.push_back(x + 0.01 * k);
      for (int j = 0; j < kMaxDegree; ++j)
        c.neighbors.push_back(j < static_cast<int>(mesh.rings[v].size()) ? mesh.rings[v][j] : -1);
    }
  c.protein_vertex = {0, 2};
  c.protein_count = {1, 1};
  c.vertex_step = {0.1, 0.2};
  c.box = {r.replicas[0].box_x, r.replicas[0].box_y, r.replicas[1].box_x, r.replicas[1].box_y};
  c.box_step = {0, 0};
  c.move_counts = {1, 2, 3, 4};
  c.window_counts = {0, 1, 0, 1};
  c.sample_counts = {1, 2, 3, 4};
  return r;
}

void expect_same_estimate(const WidomEstimate& a, const WidomEstimate& b) {
  EXPECT_EQ(a.insertions, b.insertions);
  EXPECT_EQ(a.weights.max(), b.weights.max());
  EXPECT_EQ(a.weights.scaled_sum(), b.weights.scaled_sum());
  EXPECT_EQ(a.squared_weights.max(), b.squared_weights.max());
  EXPECT_EQ(a.squared_weights.scaled_sum(), b.squared_weights.scaled_sum());
}

// The series observables are one table: every entry is a documented dataset, written, read back
// and assembled from history segments without code of its own.
TEST(ResultsFile, EverySeriesObservableIsDocumentedWrittenReadAndAssembled) {
  std::ifstream docs(std::string(MEMTUBE_SOURCE_DIR) + "/docs/output.md");
  ASSERT_TRUE(docs);
  std::vector<std::string> series_rows;
  for (std::string line; std::getline(docs, line);)
    if (line.rfind("| `/series/", 0) == 0) series_rows.push_back(line);
  for (const SeriesObservable& o : series_observables()) {
    bool documented = false;
    for (const std::string& row : series_rows)
      documented = documented || row.find("`/series/" + std::string(o.name) + "`") != std::string::npos ||
                   row.find(", `" + std::string(o.name) + "`") != std::string::npos;
    EXPECT_TRUE(documented) << o.name << " has no row in docs/output.md's /series table";
  }

  const fs::path folder = scratch_folder("observables");
  RunRecord record = sample_record("test_area_epsilon = 0.004\n");
  const std::size_t S = record.series.samples(), R = record.replicas.size();
  const auto& table = series_observables();
  for (std::size_t k = 0; k < table.size(); ++k) {
    auto& column = record.series.column(table[k].name);
    column.clear();
    // Distinct in every column and possible in each (acceptances and the step lie in (0, 1]).
    for (std::size_t i = 0; i < S * R; ++i) column.push_back(0.001 * (10 * k + i + 1));
  }
  // A fixed box: A_p is the box's in every row.
  for (std::size_t i = 0; i < S * R; ++i)
    record.series.column("projected_area")[i] = record.replicas[i % R].box_x * record.replicas[i % R].box_y;
  // The vertex step is frozen after the tuner: each replica's rows hold the checkpoint's value.
  std::vector<Real>& steps = record.series.column("vertex_step");
  steps[2] = steps[0];
  steps[3] = steps[1];
  record.chain.vertex_step = {steps[0], steps[1]};
  const RunRecord whole = record;
  const std::string path = (folder / "r.h5").string();
  write_results_file(path, whole);
  // The same rows split: the first sample in a segment, the second inline.
  RunRecord split = record;
  TimeSeries second = split.series;
  for (auto* rows : {&split.series, &second}) {
    const bool first = rows == &split.series;
    rows->step = {first ? split.series.step.front() : second.step.back()};
    rows->production = {1};
    for (auto& column : rows->columns)
      column = first ? std::vector<Real>(column.begin(), column.begin() + R)
                     : std::vector<Real>(column.begin() + R, column.end());
  }
  split.chain.step = split.series.step.front();
  const std::string split_path = (folder / "split.h5").string();
  write_checkpoint(split_path, split);
  ASSERT_TRUE(fs::exists(history_folder(split_path)));
  ASSERT_EQ(split.history.size(), 1u);
  EXPECT_EQ(split.series.samples(), 0u);  // the rows went into the segment
  split.series = second;                  // the second sample, written inline by a failure write
  split.status = "failed";
  write_results_file(split_path, split);
  for (const std::string& file : {path, split_path}) {
    const RunRecord read = read_results_file(file);
    EXPECT_EQ(read.series.step, whole.series.step) << file;
    for (const SeriesObservable& o : table)
      EXPECT_EQ(read.series.column(o.name), whole.series.column(o.name)) << file << " " << o.name;
  }
  fs::remove_all(folder);
}

// A checkpoint between two samples (a signal at step 7 after the checkpoint at step 5) has no new
// rows; it writes an empty segment so that the segments still reach the checkpoint step, and the
// file reads back with every row.
TEST(ResultsFile, ACheckpointWithoutNewRowsKeepsTheHistoryReadable) {
  const fs::path folder = scratch_folder("no_new_rows");
  const std::string path = (folder / "r.h5").string();
  RunRecord record = sample_record();
  const std::vector<std::int64_t> steps = record.series.step;
  record.chain.step = 10;
  write_checkpoint(path, record);  // both samples (steps 5, 10) into a segment
  ASSERT_EQ(record.history.size(), 1u);
  record.total_steps = 20;
  record.chain.step = 11;  // no sample since step 10 (series every 5 steps, Widom every 2)
  record.status = "interrupted";
  write_checkpoint(path, record);
  ASSERT_EQ(record.history.size(), 2u);
  EXPECT_EQ(record.history.back().series_rows, 0);
  EXPECT_EQ(record.history.back().up_to_step, 11);
  const RunRecord read = read_results_file(path);
  EXPECT_EQ(read.chain.step, 11);
  EXPECT_EQ(read.series.step, steps);
  write_checkpoint(path, record);  // the same checkpoint again: no third segment
  EXPECT_EQ(record.history.size(), 2u);
  EXPECT_EQ(read_results_file(path).series.step, steps);
  fs::remove_all(folder);
}

TEST(ResultsFile, RoundTripIsExact) {
  const fs::path folder = scratch_folder("roundtrip");
  const RunRecord written = sample_record();
  write_results_file((folder / "r.h5").string(), written);
  const RunRecord read = read_results_file((folder / "r.h5").string());
  EXPECT_EQ(read.config_text, written.config_text);
  EXPECT_EQ(read.seed, written.seed);
  EXPECT_EQ(read.point_count, 2);
  ASSERT_EQ(read.replicas.size(), 2u);
  EXPECT_EQ(read.replicas[1].replica_id, 1u);
  EXPECT_EQ(read.replicas[1].parameters.c0, 1.5);
  EXPECT_EQ(read.replicas[1].protein_count, 1);
  EXPECT_EQ(read.replicas[1].cells_x, 4);
  EXPECT_EQ(read.replicas[1].cells_y, 2);
  EXPECT_EQ(read.replicas[1].protein_checkerboard, 1);
  EXPECT_EQ(read.replicas[0].protein_checkerboard, 0);
  EXPECT_EQ(read.series.step, written.series.step);
  EXPECT_EQ(read.series.column("energy"), written.series.column("energy"));
  EXPECT_EQ(read.curvature_counts, written.curvature_counts);
  EXPECT_EQ(read.curvature_outside, written.curvature_outside);
  EXPECT_EQ(read.curvature_bins, 3);
  ASSERT_EQ(read.widom.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    expect_same_estimate(read.widom[k].total.overall, written.widom[k].total.overall);
    expect_same_estimate(read.widom[k].total.planar, written.widom[k].total.planar);
    expect_same_estimate(read.widom[k].total.by_curvature[2], written.widom[k].total.by_curvature[2]);
    expect_same_estimate(read.widom[k].current_block.tubular, written.widom[k].current_block.tubular);
    ASSERT_EQ(read.widom[k].blocks.size(), 3u);
    expect_same_estimate(read.widom[k].blocks[2].overall, written.widom[k].blocks[2].overall);
  }
  ASSERT_EQ(read.spectrum.size(), 2u);
  EXPECT_EQ(read.spectrum[1].hh, written.spectrum[1].hh);
  EXPECT_EQ(read.spectrum[1].frames, 2);
  EXPECT_EQ(read.spectrum[0].q.size(), written.spectrum[0].q.size());
  EXPECT_EQ(read.snapshot_files, written.snapshot_files);
  EXPECT_EQ(read.snapshot_hashes, written.snapshot_hashes);  // all 64 bits, through the signed store
  EXPECT_EQ(read.chain.positions, written.chain.positions);
  EXPECT_EQ(read.chain.neighbors, written.chain.neighbors);
  EXPECT_EQ(read.chain.protein_vertex, written.chain.protein_vertex);
  EXPECT_EQ(read.chain.sample_counts, written.chain.sample_counts);
  EXPECT_EQ(read.chain.box, written.chain.box);
  EXPECT_EQ(read.chain.box_step, written.chain.box_step);
  EXPECT_EQ(read.move_counter_names, written.move_counter_names);
  fs::remove_all(folder);
}

TEST(ResultsFile, WidomSummaryUsesBlocksForTheError) {
  const RunRecord r = sample_record();
  const WidomSummary s = summarize_widom(r.widom[0], WidomKind::overall);
  EXPECT_TRUE(std::isfinite(s.mu));
  EXPECT_EQ(s.insertions, 15);
  // Block mu values differ by exactly 1 kT (energies shifted by b): std of {m, m+1, m+2} = 1.
  EXPECT_NEAR(s.block_error, 1.0 / std::sqrt(3.0), 1e-9);
  EXPECT_GT(s.effective_sample_size, 1.0);
  EXPECT_LT(s.effective_sample_size, 2.0);  // weights spaced by e^-7.3: one insertion dominates
}

TEST(ResultsFile, AFailedWriteLeavesThePreviousFile) {
  const fs::path folder = scratch_folder("atomic");
  const std::string path = (folder / "r.h5").string();
  RunRecord first = sample_record();
  write_results_file(path, first);
  RunRecord broken = sample_record();
  broken.series.column("energy").pop_back();  // no longer matches (samples, R): the write throws midway
  broken.status = "broken";
  EXPECT_THROW(write_results_file(path, broken), std::runtime_error);
  const RunRecord read = read_results_file(path);
  EXPECT_EQ(read.status, "running");
  EXPECT_EQ(read.series.column("energy"), first.series.column("energy"));
  fs::remove_all(folder);
}

TEST(ResultsFile, OtherFilesAreRefusedWithAReason) {
  const fs::path folder = scratch_folder("refuse");
  const std::string text = (folder / "not.h5").string();
  std::ofstream(text) << "hello";
  try {
    read_results_file(text);
    FAIL() << "a text file was read as results";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("not an HDF5 file"), std::string::npos);
  }
  EXPECT_THROW(read_results_file((folder / "missing.h5").string()), std::runtime_error);
  fs::remove_all(folder);
}

TEST(SnapshotFile, RoundTripTrianglesAndXdmf) {
  const fs::path folder = scratch_folder("snapshot");
  LatticeSpec spec;
  spec.nx = 8;
  spec.ny = 6;
  spec.z_noise = 0.1;
  SnapshotFrame frame;
  frame.step = 300;
  for (int r = 0; r < 2; ++r) {
    spec.seed = r;
    frame.meshes.push_back(build_hexagonal_lattice(spec));
    frame.proteins.push_back(r == 0 ? std::vector<int>{} : std::vector<int>{3, 7});
    frame.mean_curvature.emplace_back(48, 0.1 * r);
    frame.spontaneous_curvature.emplace_back(48, 0.2 * r);
  }
  EXPECT_EQ(mesh_triangles(frame.meshes[0]).size(), 96u);  // F = 2N on the torus
  const std::string file = (folder / "step_300.h5").string();
  const std::uint64_t hash = write_snapshot_file(file, frame);
  EXPECT_EQ(snapshot_file_hash(file), hash);  // the hash the results file lists is the file's
  const SnapshotFrame read = read_snapshot_file(file);
  EXPECT_EQ(read.step, 300);
  ASSERT_EQ(read.meshes.size(), 2u);
  EXPECT_EQ(read.meshes[1].positions, frame.meshes[1].positions);
  EXPECT_EQ(read.meshes[1].rings, frame.meshes[1].rings);
  EXPECT_EQ(read.proteins[1], frame.proteins[1]);
  EXPECT_EQ(read.spontaneous_curvature[1], frame.spontaneous_curvature[1]);

  const std::string xdmf = (folder / "run.xdmf").string();
  write_xdmf(xdmf, {300}, {"step_300.h5"}, 2, 96);
  std::ifstream in(xdmf);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("step_300.h5:/display/replica_1/points"), std::string::npos);
  EXPECT_NE(text.find("NumberOfElements=\"96\""), std::string::npos);
  EXPECT_NE(text.find("<Time Value=\"300\"/>"), std::string::npos);
  fs::remove_all(folder);
}

}  // namespace
}  // namespace memtube
