// Whole runs through the driver on the default backend: outputs as documented, resume bitwise
// identical to an uninterrupted run, clear refusals.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <hdf5_hl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

#include <sstream>
#include "memtube/analyze.hpp"
#include "memtube/move_counters.hpp"
#include "memtube/record_partition.hpp"

#include "memtube/results_file.hpp"
#include "memtube/results_summary.hpp"
#include "memtube/run_driver.hpp"
#include "memtube/series_observables.hpp"
#include "memtube/snapshot_file.hpp"
#include "memtube/topology_validator.hpp"

namespace memtube {
namespace {

namespace fs = std::filesystem;

const char* kConfig = R"(
[membrane]
nx = 12
ny = 12
link_length = 1.3
[proteins]
c0 = 0.8
count = [0, 3]
[run]
steps = 600
equilibration_fraction = 0.5
seed = 9
replicas = 2
energy_check_interval = 100
[widom]
interval = 50
insertions = 10
block_samples = 2
[output]
sample_interval = 50
snapshot_interval = 200
checkpoint_interval = 300
)";

struct RunFolder {
  fs::path folder;
  explicit RunFolder(const std::string& name)
      : folder(fs::temp_directory_path() / ("memtube_run_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(folder);
    fs::create_directories(folder);
  }
  ~RunFolder() { fs::remove_all(folder); }
  std::string file(const std::string& name) const { return (folder / name).string(); }
};

std::string root_attribute(const std::string& file, const char* name) {
  const hid_t id = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  char text[4096] = {};
  const bool ok = id >= 0 && H5LTget_attribute_string(id, "/", name, text) >= 0;
  if (id >= 0) H5Fclose(id);
  return ok ? text : "<unreadable>";
}

void set_root_attribute(const std::string& file, const char* name, const char* value) {
  const hid_t id = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(id, 0) << file;
  EXPECT_GE(H5LTset_attribute_string(id, "/", name, value), 0);
  H5Fclose(id);
}

RunOptions options_for(const std::string& file) {
  RunOptions o;
  o.output_file = file;
  return o;
}

// A run killed after step 450 (its file holds the step-300 checkpoint).
void killed_at_450(const RunConfig& config, const std::string& file) {
  RunOptions options = options_for(file);
  options.abort_after_step = 450;
  run_simulation(config, options);
}

// The config run in one go (whole.h5) and killed after step 450 then resumed (split.h5): the
// two records, to compare bit for bit.
std::pair<RunRecord, RunRecord> whole_and_resumed(const RunConfig& config, const RunFolder& dir) {
  run_simulation(config, options_for(dir.file("whole.h5")));
  killed_at_450(config, dir.file("split.h5"));
  RunOptions again = options_for(dir.file("split.h5"));
  again.resume = true;
  EXPECT_TRUE(run_simulation(config, again).completed);
  return {read_results_file(dir.file("whole.h5")), read_results_file(dir.file("split.h5"))};
}

TEST(RunDriver, WritesEveryDocumentedOutput) {
  RunFolder dir("outputs");
  const RunConfig config = parse_run_config(kConfig);
  const RunSummary summary = run_simulation(config, options_for(dir.file("r.h5")));
  EXPECT_TRUE(summary.completed);
  EXPECT_EQ(summary.last_step, 600);
  const RunRecord r = read_results_file(dir.file("r.h5"));
  EXPECT_EQ(r.status, "completed");
  EXPECT_EQ(r.config_text, config.source_text);
  EXPECT_EQ(r.point_count, 2);
  ASSERT_EQ(r.replicas.size(), 4u);
  EXPECT_EQ(r.replicas[3].point, 1);
  EXPECT_EQ(r.replicas[3].protein_count, 3);
  // Series every 50 steps, production after step 300.
  ASSERT_EQ(r.series.samples(), 12u);
  EXPECT_EQ(r.series.step.front(), 50);
  EXPECT_EQ(r.series.production[5], 0);
  EXPECT_EQ(r.series.production[6], 1);
  for (std::size_t i = 0; i < r.series.column("energy").size(); ++i) {
    EXPECT_TRUE(std::isfinite(r.series.column("energy")[i]));
    EXPECT_GT(r.series.column("excess_area")[i], 1.0);
    EXPECT_LT(r.series.column("excess_area")[i], 1.3);
    EXPECT_GT(r.series.column("vertex_acceptance")[i], 0.05);
  }
  // Without fields and bare tension E = (kappa/2) sum A_v (2 H_v)^2 = 2 kappa A <H^2>_A: the
  // series' mean_curvature_squared against its energy and area, on the rows of point 0 (n_P = 0).
  for (std::size_t i = 0; i < r.series.samples(); ++i)
    for (int k = 0; k < 2; ++k) {
      const std::size_t j = i * 4 + k;
      const double expected =
          2 * 20.0 * r.series.column("area")[j] * r.series.column("mean_curvature_squared")[j];
      EXPECT_NEAR(r.series.column("energy")[j], expected, 1e-9 * expected) << "sample " << i;
    }
  // P(H): every vertex of every production sample counted once.
  for (int k = 0; k < 4; ++k) {
    std::int64_t total = r.curvature_outside[2 * k] + r.curvature_outside[2 * k + 1];
    for (int b = 0; b < r.curvature_bins; ++b) total += r.curvature_counts[k * r.curvature_bins + b];
    EXPECT_EQ(total, 6 * 144);
  }
  // Widom: samples at 350, 400, ..., 600, blocks of two.
  EXPECT_EQ(r.widom_samples, 6);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(r.widom[k].total.overall.insertions, 60);
    EXPECT_EQ(r.widom[k].blocks.size(), 3u);
    EXPECT_EQ(r.widom[k].total.planar.insertions + r.widom[k].total.tubular.insertions, 60);
    const double mu = summarize_widom(r.widom[k], WidomKind::overall).mu;
    EXPECT_TRUE(std::isfinite(mu));
    EXPECT_GT(mu, 0.0);
    EXPECT_LT(mu, 126.67 + 200);  // positive and of the order of the flat-membrane cost
  }
  EXPECT_EQ(r.spectrum[0].frames, 6);
  EXPECT_FALSE(r.spectrum[0].q.empty());
  // Snapshots at 200, 400, 600, each a readable file listed in the XDMF sidecar.
  ASSERT_EQ(r.snapshot_steps, (std::vector<std::int64_t>{200, 400, 600}));
  std::ifstream xdmf(xdmf_file(dir.file("r.h5")));
  const std::string text((std::istreambuf_iterator<char>(xdmf)), std::istreambuf_iterator<char>());
  for (const auto& name : r.snapshot_files) {
    EXPECT_NE(text.find(name + ":/display/replica_3/points"), std::string::npos) << name;
    const SnapshotFrame frame = read_snapshot_file((dir.folder / name).string());
    ASSERT_EQ(frame.meshes.size(), 4u);
    EXPECT_EQ(frame.proteins[3].size(), 3u);
    TopologyRules rules;
    rules.check_tethers = true;
    EXPECT_TRUE(validate_topology(frame.meshes[2], rules).ok());
  }
  // The final chain state is the configuration of the last snapshot.
  const SnapshotFrame last = read_snapshot_file((dir.folder / r.snapshot_files.back()).string());
  EXPECT_EQ(last.meshes[1].positions[17][2], r.chain.positions[(144 + 17) * 3 + 2]);
}

TEST(RunDriver, ResumeIsBitwiseIdenticalToAnUninterruptedRun) {
  RunFolder dir("resume");
  const RunConfig config = parse_run_config(kConfig);
  run_simulation(config, options_for(dir.file("whole.h5")));

  RunOptions first = options_for(dir.file("split.h5"));
  first.abort_after_step = 450;  // killed between the checkpoints at 300 and 600
  const RunSummary stopped = run_simulation(config, first);
  EXPECT_FALSE(stopped.completed);
  const RunRecord partial = read_results_file(dir.file("split.h5"));
  EXPECT_EQ(partial.status, "running");
  EXPECT_EQ(partial.chain.step, 300);  // what a kill leaves: everything up to the last checkpoint
  EXPECT_EQ(partial.series.samples(), 6u);

  RunOptions again = options_for(dir.file("split.h5"));
  again.resume = true;
  const RunSummary resumed = run_simulation(config, again);
  EXPECT_TRUE(resumed.completed);
  EXPECT_EQ(resumed.first_step, 300);

  const RunRecord a = read_results_file(dir.file("whole.h5"));
  const RunRecord b = read_results_file(dir.file("split.h5"));
  EXPECT_EQ(a.chain.positions, b.chain.positions);
  EXPECT_EQ(a.chain.neighbors, b.chain.neighbors);
  EXPECT_EQ(a.chain.protein_vertex, b.chain.protein_vertex);
  EXPECT_EQ(a.chain.move_counts, b.chain.move_counts);
  EXPECT_EQ(a.chain.vertex_step, b.chain.vertex_step);
  EXPECT_EQ(a.series.column("energy"), b.series.column("energy"));
  EXPECT_EQ(a.series.column("excess_area"), b.series.column("excess_area"));
  EXPECT_EQ(a.curvature_counts, b.curvature_counts);
  EXPECT_EQ(a.spectrum[3].hh, b.spectrum[3].hh);
  EXPECT_EQ(a.snapshot_steps, b.snapshot_steps);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(a.widom[k].total.overall.weights.scaled_sum(), b.widom[k].total.overall.weights.scaled_sum());
    EXPECT_EQ(a.widom[k].total.overall.weights.max(), b.widom[k].total.overall.weights.max());
    EXPECT_EQ(a.widom[k].blocks.size(), b.widom[k].blocks.size());
  }
}

// Bump moves resume bitwise, and their keys reach the sampler: another radius or amplitude is
// another trajectory.
TEST(RunDriver, BumpMovesResumeBitwiseAndTheirKeysReachTheSampler) {
  RunFolder dir("bump");
  auto config_with = [](const std::string& keys) {
    std::string text = kConfig;
    text.replace(text.find("replicas = 2\n"), 13, "replicas = 2\nbump_moves = 2\n" + keys);
    return parse_run_config(text);
  };
  const RunConfig config = config_with("bump_radius = 3.5\nbump_amplitude = 0.2\n");
  const auto [a, b] = whole_and_resumed(config, dir);
  EXPECT_EQ(a.chain.positions, b.chain.positions);
  EXPECT_EQ(a.chain.move_counts, b.chain.move_counts);
  ASSERT_EQ(a.move_counter_names[bump_accepts], "bump_accepts");
  EXPECT_GT(a.chain.move_counts[bump_accepts], 0);  // replica 0's
  EXPECT_GT(a.chain.move_counts[bump_attempts], a.chain.move_counts[bump_accepts]);
  for (const std::string keys :
       {"bump_radius = 3.0\nbump_amplitude = 0.2\n", "bump_radius = 3.5\nbump_amplitude = 0.25\n"}) {
    RunFolder other(keys.substr(12, 3) == "3.0" ? "bump_radius" : "bump_amplitude");
    run_simulation(config_with(keys), options_for(other.file("x.h5")));
    EXPECT_NE(read_results_file(other.file("x.h5")).chain.positions, a.chain.positions) << keys;
  }
}

// Undulation moves resume bitwise like every other move. A file written before their counters
// existed (a prefix of today's counter names) resumes too, its new counters starting at 0.
TEST(RunDriver, UndulationMovesResumeBitwiseAndOlderCounterListsAreWidened) {
  RunFolder dir("undulation");
  std::string text = kConfig;
  text.replace(text.find("replicas = 2\n"), 13, "replicas = 2\nundulation_moves = 1\n");
  const RunConfig config = parse_run_config(text);
  const auto [a, b] = whole_and_resumed(config, dir);
  EXPECT_EQ(a.chain.positions, b.chain.positions);
  EXPECT_EQ(a.chain.move_counts, b.chain.move_counts);
  const std::size_t counters = a.move_counter_names.size();
  ASSERT_EQ(a.move_counter_names[undulation_accepts], "undulation_accepts");
  EXPECT_GT(a.chain.move_counts[undulation_accepts], 0);  // replica 0's

  // The plain config, its checkpoint rewritten with the counters of an older memtube.
  const RunConfig plain = parse_run_config(kConfig);
  run_simulation(plain, options_for(dir.file("plain.h5")));
  killed_at_450(plain, dir.file("old.h5"));
  RunRecord old = read_results_file(dir.file("old.h5"));
  const std::size_t kept = counters - 2;
  old.move_counter_names.resize(kept);
  for (auto* counts : {&old.chain.move_counts, &old.chain.window_counts, &old.chain.sample_counts}) {
    std::vector<std::int64_t> narrow;
    for (std::size_t i = 0; i < counts->size(); ++i)
      if (i % counters < kept) narrow.push_back((*counts)[i]);
    *counts = narrow;
  }
  write_results_file(dir.file("old.h5"), old);
  RunOptions resume_old = options_for(dir.file("old.h5"));
  resume_old.resume = true;
  EXPECT_TRUE(run_simulation(plain, resume_old).completed);
  const RunRecord whole = read_results_file(dir.file("plain.h5")),
                  widened = read_results_file(dir.file("old.h5"));
  EXPECT_EQ(widened.move_counter_names, whole.move_counter_names);
  EXPECT_EQ(widened.chain.positions, whole.chain.positions);
  EXPECT_EQ(widened.chain.move_counts, whole.chain.move_counts);  // the new counters are 0 in both
  // A counter list that is not a prefix of today's is refused with one clear line.
  RunRecord foreign = read_results_file(dir.file("old.h5"));
  foreign.move_counter_names[0] = "jumps";
  foreign.status = "interrupted";
  write_results_file(dir.file("foreign.h5"), foreign);
  RunOptions resume_foreign = options_for(dir.file("foreign.h5"));
  resume_foreign.resume = true;
  try {
    run_simulation(plain, resume_foreign);
    ADD_FAILURE() << "resumed a file with unknown counters";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("counts moves this memtube does not know"), std::string::npos)
        << e.what();
  }
}

// Reads a CSV into its header and rows of fields.
std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> fields;
    std::stringstream s(line);
    for (std::string f; std::getline(s, f, ',');) fields.push_back(f);
    if (!line.empty() && line.back() == ',') fields.push_back("");
    rows.push_back(fields);
  }
  return rows;
}

// Constant frame tension: box moves in the run, the tuner setting their step in the first half
// of equilibration, A_p per sample in /series/projected_area and the box in the checkpoint; a
// killed run resumes and an extended one continues with the same bits, and a checkpoint box
// below the floor or a box step the stored config does not allow is refused.
TEST(RunDriver, FrameTensionRunsMoveTheBoxAndResumeAndExtendBitwise) {
  RunFolder dir("frame_tension");
  std::string text = kConfig;
  text.replace(text.find("link_length = 1.3\n"), 18, "frame_tension = [0.0, 2.0]\n");
  text.replace(text.find("count = [0, 3]"), 14, "count = [3]");  // two points, 4 replicas
  const RunConfig config = parse_run_config(text);
  const auto [a, b] = whole_and_resumed(config, dir);
  // 600 steps with 150 of equilibration, in one go and as 300 (equilibration 150) extended by 300.
  std::string quarter = text, half = text;
  quarter.replace(quarter.find("equilibration_fraction = 0.5"), 28, "equilibration_fraction = 0.25");
  half.replace(half.find("steps = 600"), 11, "steps = 300");
  run_simulation(parse_run_config(quarter), options_for(dir.file("quarter.h5")));
  run_simulation(parse_run_config(half), options_for(dir.file("parts.h5")));
  RunOptions extend = options_for(dir.file("parts.h5"));
  extend.resume = true;
  extend.extend_steps = 300;
  EXPECT_TRUE(run_simulation(parse_run_config(half), extend).completed);
  {
    const RunRecord one = read_results_file(dir.file("quarter.h5")),
                    two = read_results_file(dir.file("parts.h5"));
    EXPECT_EQ(two.total_steps, 600);
    EXPECT_EQ(one.chain.positions, two.chain.positions);
    EXPECT_EQ(one.chain.box, two.chain.box);
    EXPECT_EQ(one.series.column("projected_area"), two.series.column("projected_area"));
  }
  EXPECT_EQ(a.chain.positions, b.chain.positions);
  EXPECT_EQ(a.chain.box, b.chain.box);
  EXPECT_EQ(a.chain.box_step, b.chain.box_step);
  EXPECT_EQ(a.chain.move_counts, b.chain.move_counts);
  EXPECT_EQ(a.series.column("projected_area"), b.series.column("projected_area"));
  EXPECT_EQ(a.series.column("excess_area"), b.series.column("excess_area"));
  EXPECT_EQ(a.spectrum[3].hh, b.spectrum[3].hh);  // the spectrum of the moving box, resumed
  const std::size_t R = a.replicas.size(), counters = a.move_counter_names.size();
  ASSERT_EQ(R, 4u);
  const std::vector<double>& area = a.series.column("projected_area");
  for (std::size_t r = 0; r < R; ++r) {
    EXPECT_DOUBLE_EQ(a.replicas[r].parameters.frame_tension, r < 2 ? 0.0 : 2.0) << r;
    EXPECT_GT(a.chain.move_counts[r * counters + box_accepts], 50) << r;
    EXPECT_NE(a.chain.box_step[r], config.run.box_step) << r << ": the tuner did not move the step";
    EXPECT_NE(a.chain.box[2 * r], a.replicas[r].box_x) << r << ": the box did not move";
  }
  // The pull of tau = 2 opens the frame against tau = 0: mean production A_p of each point.
  double mean[2] = {0, 0};
  int count[2] = {0, 0};
  for (std::size_t i = 0; i < a.series.samples(); ++i)
    for (std::size_t r = 0; r < R && a.series.production[i]; ++r)
      mean[r / 2] += area[i * R + r], ++count[r / 2];
  EXPECT_GT(mean[1] / count[1], 1.02 * mean[0] / count[0]);

  // analyze: the frame-tension table, tau per point, the area it holds and the test-area tension
  // of the same samples (a short run: finite, not yet equal to tau); the snapshots at moved boxes
  // are this run's.
  AnalyzeOptions analysis;
  analysis.out_dir = dir.file("tables");
  analyze_results(dir.file("whole.h5"), analysis);
  const auto table = read_csv(dir.file("tables/frame_tension.csv"));
  ASSERT_EQ(table.size(), 3u);  // points: tau 0 and 2
  const auto& header = table[0];
  auto cell = [&](std::size_t row, const std::string& column) {
    return std::stod(table[row][std::find(header.begin(), header.end(), column) - header.begin()]);
  };
  double point0 = 0;
  int samples0 = 0;
  for (std::size_t i = 0; i < a.series.samples(); ++i)
    for (std::size_t r = 0; r < 2 && a.series.production[i]; ++r) point0 += area[i * R + r], ++samples0;
  for (std::size_t row = 1; row <= 2; ++row)
    EXPECT_DOUBLE_EQ(cell(row, "frame_tension"), row == 1 ? 0.0 : 2.0) << row;
  EXPECT_NEAR(cell(1, "projected_area"), point0 / samples0, 1e-9 * point0 / samples0);
  EXPECT_GT(cell(2, "projected_area"), cell(1, "projected_area"));
  EXPECT_GT(cell(2, "projected_area_err"), 0);
  EXPECT_GT(cell(2, "box_acceptance"), 0.1);
  EXPECT_TRUE(std::isfinite(cell(2, "test_area_gamma")));
  // 450 production steps of a relaxing box: few independent areas, so every spectrum fit is
  // flagged (and none of a fixed frame is, Analyze.EveryTableFromAShortRun...).
  EXPECT_GT(cell(1, "projected_area_ess"), 0);
  EXPECT_LT(cell(1, "projected_area_ess"), 50);
  const auto fits = read_csv(dir.file("tables/tension.csv"));
  const std::size_t flag_column = std::find(fits[0].begin(), fits[0].end(), "flag") - fits[0].begin(),
                    ok_column = std::find(fits[0].begin(), fits[0].end(), "ok") - fits[0].begin();
  ASSERT_GT(fits.size(), 1u);
  for (std::size_t row = 1; row < fits.size(); ++row) {
    EXPECT_NE(fits[row][flag_column].find("A_p ESS < 50"), std::string::npos) << row;
    EXPECT_EQ(fits[row][ok_column], "0") << row;
  }

  // memtube info: each point by its tau and the mean A_p it held.
  const std::string info = describe_results_file(a, dir.file("whole.h5"));
  EXPECT_NE(info.find("tau     <A_p>"), std::string::npos) << info;
  EXPECT_NE(info.find(" 2.000 "), std::string::npos) << info;

  // A checkpoint box below the floor, or a box step outside (0, 0.018]: refused on reading.
  // So is a box step below 1e-6 (a box that could never move), an A_p sample below the floor's
  // area, and a last sample that is not the checkpoint's box.
  for (int damage = 0; damage < 5; ++damage) {
    RunRecord bad = b;
    if (damage == 0) bad.chain.box[0] = 0.5 * bad.replicas[0].box_x;
    if (damage == 1) bad.chain.box_step[1] = 0.5;
    if (damage == 2) bad.chain.box_step[1] = 1e-300;
    if (damage == 3)
      bad.series.column("projected_area")[3] = 0.5 * bad.replicas[3].box_x * bad.replicas[3].box_y;
    if (damage == 4) bad.series.column("projected_area").back() *= 1.0001;
    write_results_file(dir.file("bad.h5"), bad);
    try {
      read_results_file(dir.file("bad.h5"));
      ADD_FAILURE() << "damage " << damage << " was read";
    } catch (const std::exception& e) {
      const char* dataset = damage == 0   ? "checkpoint/box"
                            : damage <= 2 ? "checkpoint/box_step"
                                          : "series/projected_area";
      EXPECT_NE(std::string(e.what()).find(dataset), std::string::npos) << damage << ": " << e.what();
    }
  }
}

TEST(RunDriver, ResumeRefusesAnotherConfigAndACompletedRunIsLeftAlone) {
  RunFolder dir("refuse");
  const RunConfig config = parse_run_config(kConfig);
  RunOptions first = options_for(dir.file("r.h5"));
  first.abort_after_step = 300;
  run_simulation(config, first);
  RunOptions again = options_for(dir.file("r.h5"));
  again.resume = true;
  // Comments and layout do not count; a changed value does, and is named.
  const RunConfig comment = parse_run_config(std::string(kConfig) + "\n# edited\n");
  std::string edited = kConfig;
  edited.replace(edited.find("seed = 9"), 8, "seed = 10");
  try {
    run_simulation(parse_run_config(edited), again);
    FAIL() << "a changed seed was accepted";
  } catch (const ConfigError& error) {
    EXPECT_NE(std::string(error.what()).find("in run.seed (only run.steps may change"), std::string::npos)
        << error.what();
  }
  // The comment-edited config resumes the run (it was parsed and dropped before: now it is used).
  EXPECT_TRUE(run_simulation(comment, again).completed);
  const auto written = fs::last_write_time(dir.file("r.h5"));
  const RunSummary nothing = run_simulation(config, again);
  EXPECT_TRUE(nothing.completed);
  EXPECT_EQ(nothing.first_step, 600);
  EXPECT_EQ(fs::last_write_time(dir.file("r.h5")), written);
  RunOptions missing = options_for(dir.file("none.h5"));
  missing.resume = true;
  EXPECT_THROW(run_simulation(config, missing), std::runtime_error);
}

}  // namespace
}  // namespace memtube

namespace memtube {
namespace {

// A finished run continued by --extend (or by a larger run.steps) is bitwise the run that was
// that long from the start (same equilibration steps).
TEST(RunDriver, ExtendingACompletedRunIsBitwiseTheLongerRun) {
  RunFolder dir("extend");
  auto with = [](std::string text, const std::string& from, const std::string& to) {
    text.replace(text.find(from), from.size(), to);
    return text;
  };
  // 600 steps with 150 of equilibration, in one go ...
  const RunConfig whole =
      parse_run_config(with(kConfig, "equilibration_fraction = 0.5", "equilibration_fraction = 0.25"));
  run_simulation(whole, options_for(dir.file("whole.h5")));
  // ... and as 300 steps (equilibration 150) extended twice by 150.
  const RunConfig half = parse_run_config(with(kConfig, "steps = 600", "steps = 300"));
  run_simulation(half, options_for(dir.file("parts.h5")));
  RunOptions extend = options_for(dir.file("parts.h5"));
  extend.resume = true;
  extend.extend_steps = 150;
  EXPECT_TRUE(run_simulation(half, extend).completed);
  EXPECT_EQ(read_results_file(dir.file("parts.h5")).total_steps, 450);
  EXPECT_TRUE(run_simulation(half, extend).completed);
  // ... and by a larger run.steps in the config.
  run_simulation(half, options_for(dir.file("steps.h5")));
  RunOptions resume = options_for(dir.file("steps.h5"));
  resume.resume = true;
  EXPECT_TRUE(run_simulation(parse_run_config(kConfig), resume).completed);
  const RunRecord a = read_results_file(dir.file("whole.h5"));
  for (const char* name : {"parts.h5", "steps.h5"}) {
    const RunRecord b = read_results_file(dir.file(name));
    EXPECT_EQ(b.total_steps, 600) << name;
    EXPECT_EQ(b.equilibration_steps, 150) << name;
    EXPECT_EQ(b.status, "completed") << name;
    EXPECT_EQ(a.chain.positions, b.chain.positions) << name;
    EXPECT_EQ(a.chain.move_counts, b.chain.move_counts) << name;
    EXPECT_EQ(a.series.column("energy"), b.series.column("energy")) << name;
    EXPECT_EQ(a.curvature_counts, b.curvature_counts) << name;
    EXPECT_EQ(a.widom[2].total.overall.weights.scaled_sum(), b.widom[2].total.overall.weights.scaled_sum())
        << name;
  }
  // Shorter than the checkpoint: refused.
  RunOptions shorten = options_for(dir.file("steps.h5"));
  shorten.resume = true;
  EXPECT_THROW(run_simulation(parse_run_config(with(kConfig, "steps = 600", "steps = 200")), shorten),
               ConfigError);
}

// Each checkpoint puts the rows since the last one into a segment file and rewrites only the
// fixed-size state: the results file does not grow with the run, a stopped run's file reads as
// the prefix of the uninterrupted run, and the completed file is whole again.
TEST(RunDriver, CheckpointsAppendSegmentsAndTheResultsFileDoesNotGrowWithTheRun) {
  RunFolder dir("segments");
  auto with = [](std::string text, const std::string& from, const std::string& to) {
    text.replace(text.find(from), from.size(), to);
    return text;
  };
  std::string text = with(kConfig, "steps = 600", "steps = 1200");
  text = with(text, "sample_interval = 50", "sample_interval = 10");
  text = with(text, "checkpoint_interval = 300", "checkpoint_interval = 100");
  text = with(text, "block_samples = 2", "block_samples = 1000");
  const RunConfig config = parse_run_config(text);
  run_simulation(config, options_for(dir.file("whole.h5")));
  EXPECT_FALSE(fs::exists(history_folder(dir.file("whole.h5"))));

  std::map<std::int64_t, std::uintmax_t> main_size;
  for (std::int64_t stop : {350, 1150}) {
    const std::string name = "stop" + std::to_string(stop) + ".h5";
    RunOptions first = options_for(dir.file(name));
    first.abort_after_step = stop;
    EXPECT_FALSE(run_simulation(config, first).completed);
    main_size[stop] = fs::file_size(dir.file(name));
    int segments = 0;
    for (const auto& entry : fs::directory_iterator(history_folder(dir.file(name)))) {
      EXPECT_EQ(entry.path().extension(), ".h5");
      ++segments;
    }
    EXPECT_EQ(segments, stop / 100) << name;  // one per checkpoint after step 0
    // Read back: every row up to the last checkpoint, the same rows as the whole run's.
    const RunRecord whole = read_results_file(dir.file("whole.h5"));
    const RunRecord part = read_results_file(dir.file(name));
    EXPECT_TRUE(part.history.empty());
    const std::size_t rows = (stop / 100) * 10, R = part.replicas.size();
    ASSERT_EQ(part.series.samples(), rows) << name;
    EXPECT_EQ(part.series.step,
              std::vector<std::int64_t>(whole.series.step.begin(), whole.series.step.begin() + rows));
    EXPECT_EQ(part.series.column("energy"),
              std::vector<double>(whole.series.column("energy").begin(),
                                  whole.series.column("energy").begin() + rows * R));
  }
  // 80 more samples x 4 replicas x 9 arrays (23 kB) went into segments; the results file stays put.
  EXPECT_LT(std::abs(static_cast<double>(main_size[1150]) - static_cast<double>(main_size[350])), 2048.0);

  // A segment left by a crash between its write and the results file's is not listed: removed at
  // the next checkpoint. A listed segment that is missing makes the file unreadable, with its name.
  const std::string stopped = dir.file("stop350.h5");
  const fs::path folder = history_folder(stopped);
  fs::copy_file(folder / fs::directory_iterator(folder)->path().filename(), folder / "segment_1_2_3_0.h5");
  fs::copy_file(stopped, dir.file("copy.h5"));
  RunOptions resume = options_for(stopped);
  resume.resume = true;
  EXPECT_TRUE(run_simulation(config, resume).completed);
  EXPECT_FALSE(fs::exists(folder));
  const RunRecord a = read_results_file(dir.file("whole.h5"));
  const RunRecord b = read_results_file(stopped);
  EXPECT_EQ(a.series.step, b.series.step);
  EXPECT_EQ(a.series.column("energy"), b.series.column("energy"));
  EXPECT_EQ(a.chain.positions, b.chain.positions);
  try {
    read_results_file(dir.file("copy.h5"));  // lists stop350.history/..., removed on completion
    ADD_FAILURE() << "a results file whose segments are missing was read";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("history segment"), std::string::npos) << error.what();
  }
}

// The history folder belongs to one results file name; a run never deletes what it did not write
// there, and refuses a symlink or a file in its place before any work.
TEST(RunDriver, TheHistoryFolderIsTheFilesOwnAndOnlyItsSegmentsAreRemoved) {
  RunFolder dir("history_folder");
  EXPECT_NE(history_folder(dir.file("r.h5")), history_folder(dir.file("r.hdf5")));
  EXPECT_NE(history_folder(dir.file("r.h5")), history_folder(dir.file("r")));
  const RunConfig config = parse_run_config(kConfig);
  const fs::path folder = history_folder(dir.file("r.h5"));
  fs::create_directories(folder);
  { std::ofstream(folder / "notes.txt") << "mine"; }
  // A file named like a segment that is no HDF5 image is the user's: refused, left as it is.
  { std::ofstream(folder / "segment_5_9_1_0.h5") << "my notes, not a segment"; }
  EXPECT_THROW(run_simulation(config, options_for(dir.file("r.h5"))), ConfigError);
  {
    std::ifstream in(folder / "segment_5_9_1_0.h5");
    std::string text;
    std::getline(in, text);
    EXPECT_EQ(text, "my notes, not a segment");
  }
  // A stale segment a crash left (an HDF5 image, unlisted) is removed.
  {
    std::ofstream(folder / "segment_5_9_1_0.h5", std::ios::binary)
        << std::string("\x89HDF\r\n\x1a\n", 8) << "cut";
  }
  RunOptions first = options_for(dir.file("r.h5"));
  first.abort_after_step = 450;
  run_simulation(config, first);
  EXPECT_TRUE(fs::exists(folder / "notes.txt"));
  EXPECT_FALSE(fs::exists(folder / "segment_5_9_1_0.h5"));
  RunOptions resume = options_for(dir.file("r.h5"));
  resume.resume = true;
  EXPECT_TRUE(run_simulation(config, resume).completed);
  EXPECT_TRUE(fs::exists(folder / "notes.txt"));  // the folder stays for it, without segments
  int segments = 0;
  for (const auto& entry : fs::directory_iterator(folder)) segments += entry.path().extension() == ".h5";
  EXPECT_EQ(segments, 0);
  // A symlink or a plain file where the folder belongs: refused up front, nothing written.
  fs::create_directory_symlink(dir.folder, history_folder(dir.file("s.h5")));
  { std::ofstream(history_folder(dir.file("f.h5"))) << "not a folder"; }
  for (const char* name : {"s.h5", "f.h5"}) {
    EXPECT_THROW(run_simulation(config, options_for(dir.file(name))), ConfigError) << name;
    EXPECT_FALSE(fs::exists(dir.file(name))) << name;
  }
}

TEST(RunDriver, ANonFiniteEnergyStopsTheRunAndTheFileSaysWhy) {
  RunFolder dir("failure");
  RunConfig config = parse_run_config(kConfig);
  // Beyond the config range (validation refuses it): the energy overflows to inf. A NaN kappa
  // would do too, but a file storing it is refused as damaged.
  config.membrane.kappa = {1e308};
  try {
    run_simulation(config, options_for(dir.file("r.h5")));
    FAIL() << "a NaN energy did not stop the run";
  } catch (const RunFailure& failure) {
    EXPECT_NE(std::string(failure.what()).find("not finite"), std::string::npos) << failure.what();
  }
  // The file says why. Its replica table holds the kappa the stored config cannot give, so the
  // reader refuses it as damaged; the attributes are read with HDF5 itself.
  EXPECT_EQ(root_attribute(dir.file("r.h5"), "status"), "failed");
  EXPECT_NE(root_attribute(dir.file("r.h5"), "message").find("not finite"), std::string::npos);
  try {
    read_results_file(dir.file("r.h5"));
    FAIL() << "a replica table that its stored config does not give was read";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("replicas/kappa"), std::string::npos) << error.what();
  }
  // A failed run is not resumed: a completed file marked failed.
  const RunConfig valid = parse_run_config(kConfig);
  run_simulation(valid, options_for(dir.file("v.h5")));
  set_root_attribute(dir.file("v.h5"), "status", "failed");
  RunOptions again = options_for(dir.file("v.h5"));
  again.resume = true;
  try {
    run_simulation(valid, again);
    FAIL() << "a failed run was resumed";
  } catch (const ConfigError& error) {
    EXPECT_NE(std::string(error.what()).find("a failed run is not resumed"), std::string::npos)
        << error.what();
  }
}

TEST(Analyze, EveryTableFromAShortRunWithDocumentedColumnsAndNoNaN) {
  RunFolder dir("analyze");
  const RunConfig config = parse_run_config(kConfig);
  run_simulation(config, options_for(dir.file("r.h5")));
  AnalyzeOptions options;
  options.out_dir = dir.file("tables");
  const AnalyzeReport report = analyze_results(dir.file("r.h5"), options);
  // observables.csv: a mean (and error) per tabulated series observable, in the table's order,
  // starting with the energy and the excess area.
  std::string tabulated_series;
  for (const SeriesObservable& o : series_observables()) {
    if (o.tabulated == Tabulated::no || o.needs_test_area) continue;
    tabulated_series += std::string(o.name) + ",";
    if (o.tabulated == Tabulated::mean_and_error) tabulated_series += std::string(o.name) + "_err,";
  }
  EXPECT_EQ(tabulated_series.rfind("energy,energy_err,excess_area,excess_area_err,vertex_acceptance,", 0),
            0u);
  const std::map<std::string, std::string> headers{
      {"mu_ex.csv",
       "point,kappa,c0,epsilon2,link_length,excess_area,n_p,mu_ex,mu_ex_err,mu_p,mu_p_err,mu_t,mu_t_err,"
       "excess_area_err,ess_ex,ess_p,ess_t,replicas,projected_area,replicas_p,replicas_t,mu_ex_boot_err,"
       "mu_p_boot_err,mu_t_boot_err,converged_ex,converged_p,converged_t"},
      {"transition.csv",
       "kappa,c0,epsilon2,excess_area,n_p_crit,n_p_crit_resolution,n_p_crit_replicas,mu_max,mu_max_err,"
       "dmu_pt_after,dmu_pt_after_sd,dmu_pt_after_points,dmu_pt_at_crit,dmu_pt_at_crit_err,n_p_drop,"
       "sigma_star,sigma_star_err,link_length,points,converged"},
      {"micelle.csv", "kappa,c0,epsilon2,excess_area,m,m_err,zeta,zeta_err,n_p_star,n_p_star_err,rms,points"},
      {"spectrum.csv", "point,q,hq2,hq2_err,h_h0q,h0q2,modes,replicas,source"},
      {"tension.csv",
       "point,kappa_fit,kappa_err,sigma_fit,sigma_err,method,q_max,bins,reduced_chi2,ok,flag,selected,gamma,"
       "gamma_err,gamma_energy,gamma_energy_err,gamma_contact,gamma_contact_err,test_area_zero_weight"},
      {"tubes.csv",
       "point,n_p,n_tubes,n_tubes_err,n_vpt,n_vpt_err,n_ppt,n_ppt_err,n_1,n_1_err,frames,n_1_g,n_1_ess"},
      {"curvature_hist.csv", "point,h_low,h_high,density"},
      {"observables.csv", "point,n_p," + tabulated_series + "replicas,energy_g,energy_ess,excess_area_g," +
                              "excess_area_ess,equilibration_detected_step,equilibration_fixed_step"},
      {"curvature_modes.csv", "point,n_p,bimodal,main_mode,second_mode,cut"},
      {"harmonic.csv",
       "point,n_p,kappa,c0,epsilon2,link_length,projected_area,excess_area,harmonic_mu_ex_tensionless,"
       "test_area_gamma,test_area_gamma_err,harmonic_mu_ex_gamma,spectrum_sigma,spectrum_sigma_err,"
       "harmonic_mu_ex_sigma,lowest_q,lowest_hq2,lowest_hq2_err,lowest_hq2_tensionless,staged_mu_ex,"
       "staged_mu_ex_err,mean0_a,mean0_b,var0_b,gaussian_mu_ex,gaussian_mu_ex_err,samples0"}};
  EXPECT_EQ(report.files.size(), headers.size());
  for (const auto& [name, header] : headers) {
    const std::string path = dir.file("tables/" + name);
    ASSERT_TRUE(fs::exists(path)) << name;
    const auto rows = read_csv(path);
    ASSERT_GE(rows.size(), 2u) << name;
    std::string joined;
    for (std::size_t i = 0; i < rows[0].size(); ++i) joined += (i ? "," : "") + rows[0][i];
    EXPECT_EQ(joined, header) << name;
    for (std::size_t r = 1; r < rows.size(); ++r) {
      EXPECT_EQ(rows[r].size(), rows[0].size()) << name << " row " << r;
      for (const auto& f : rows[r]) EXPECT_EQ(f.find("nan"), std::string::npos) << name << " row " << r;
    }
  }
  // A fixed frame has no box-area flag on its fits (runs with box moves do, FrameTension...).
  for (const auto& row : read_csv(dir.file("tables/tension.csv")))
    for (const auto& cell : row) EXPECT_EQ(cell.find("A_p ESS"), std::string::npos);
  // Two points: mu_ex rows carry the replica means of the results file.
  const auto mu = read_csv(dir.file("tables/mu_ex.csv"));
  ASSERT_EQ(mu.size(), 3u);
  EXPECT_EQ(mu[2][6], "3");
  const RunRecord record = read_results_file(dir.file("r.h5"));
  // The pooled log-sum-exp over both replicas' insertions.
  WidomEstimate both = record.widom[2].total.overall;
  both.merge(record.widom[3].total.overall);
  const double expected = both.excess_chemical_potential();
  EXPECT_NEAR(std::stod(mu[2][7]), expected, 1e-8 * std::abs(expected));
  // Tubes: two production snapshots (400, 600) per replica.
  const auto tubes = read_csv(dir.file("tables/tubes.csv"));
  EXPECT_EQ(tubes[1][10], "4");
}

}  // namespace
}  // namespace memtube

namespace memtube {
namespace {

const char* kStagedConfig = R"(
[membrane]
nx = 10
ny = 10
link_length = 1.3
[proteins]
c0 = 0.5
count = 2
[run]
steps = 600
equilibration_fraction = 0.5
seed = 4
replicas = 2
[widom]
interval = 50
insertions = 10
[insertion]
method = "both"
windows = 3
pilot_steps = 100
interval = 10
exchange_interval = 10
teleports = 2
[output]
sample_interval = 50
checkpoint_interval = 200
)";

// A staged run: one ladder of three windows per replica, a pilot that re-spaces the couplings,
// samples and exchange statistics from production only, Widom on the lambda = 0 windows, and a
// killed run resumed bitwise; `memtube analyze` turns it into staged.csv.
// The ladder count of the convergence standard reads the point's ladders: four of them pass it,
// two fail it (the count once read ladders already moved out of the point: every staged table
// said "fewer than 4 ladders").
TEST(RunDriver, TheLadderCountOfTheStandardSeesThePointsLadders) {
  for (const int replicas : {2, 4}) {
    RunFolder dir("ladder_count_" + std::to_string(replicas));
    std::string text = kStagedConfig;
    text.replace(text.find("replicas = 2\n"), 13, "replicas = " + std::to_string(replicas) + "\n");
    run_simulation(parse_run_config(text), options_for(dir.file("run.h5")));
    AnalyzeOptions options;
    options.out_dir = dir.file("tables");
    analyze_results(dir.file("run.h5"), options);
    const auto staged = read_csv(dir.file("tables/staged.csv"));
    ASSERT_EQ(staged[0][40], "unconverged_reasons");
    EXPECT_EQ(staged[1][40].find("fewer than 4 ladders") != std::string::npos, replicas < 4) << staged[1][40];
  }
}

TEST(RunDriver, StagedInsertionRunsResumesBitwiseAndIsAnalysed) {
  RunFolder dir("staged");
  const RunConfig config = parse_run_config(kStagedConfig);
  run_simulation(config, options_for(dir.file("whole.h5")));
  const RunRecord a = read_results_file(dir.file("whole.h5"));
  ASSERT_EQ(a.replicas.size(), 6u);
  for (int row = 0; row < 6; ++row) {
    EXPECT_EQ(a.replicas[row].ladder, row / 3);
    EXPECT_EQ(a.replicas[row].window, row % 3);
    EXPECT_EQ(a.chain.protein_count[row], 3);  // two fields and the test field
    EXPECT_EQ(a.widom[row].total.overall.insertions, row % 3 == 0 ? 60 : 0);
  }
  const StagedRecord& s = a.staged;
  ASSERT_EQ(s.windows, 3);
  ASSERT_EQ(s.ladders(), 2);
  EXPECT_EQ(s.pilot_lambdas, (std::vector<double>{0, 0.5, 1, 0, 0.5, 1}));
  EXPECT_EQ(s.lambdas[0], 0.0);
  EXPECT_EQ(s.lambdas[2], 1.0);
  EXPECT_NE(s.lambdas[1], 0.5);  // the pilot moved the middle window
  EXPECT_EQ(s.lambdas[1], s.lambdas[4]);
  ASSERT_EQ(s.samples(), 30u);  // steps 310 ... 600
  EXPECT_EQ(s.step.front(), 310);
  for (std::size_t i = 0; i < s.samples(); ++i)
    for (int l = 0; l < 2; ++l) {
      int windows_seen = 0;
      for (int k = 0; k < 3; ++k) windows_seen |= 1 << s.window[i * 6 + s.members[l * 3 + k]];
      EXPECT_EQ(windows_seen, 7) << "each ladder holds every window once";
    }
  for (int l = 0; l < 2; ++l) EXPECT_EQ(s.attempts[2 * l] + s.attempts[2 * l + 1], 30);  // events 31 ... 60

  RunOptions first = options_for(dir.file("split.h5"));
  first.abort_after_step = 450;
  run_simulation(config, first);
  RunOptions again = options_for(dir.file("split.h5"));
  again.resume = true;
  EXPECT_TRUE(run_simulation(config, again).completed);
  const RunRecord b = read_results_file(dir.file("split.h5"));
  EXPECT_EQ(a.chain.positions, b.chain.positions);
  EXPECT_EQ(a.chain.protein_vertex, b.chain.protein_vertex);
  EXPECT_EQ(a.series.column("energy"), b.series.column("energy"));
  EXPECT_EQ(s.a, b.staged.a);
  EXPECT_EQ(s.b, b.staged.b);
  EXPECT_EQ(s.window, b.staged.window);
  EXPECT_EQ(s.replica_of_window, b.staged.replica_of_window);
  EXPECT_EQ(s.accepts, b.staged.accepts);
  EXPECT_EQ(s.round_trips, b.staged.round_trips);
  EXPECT_EQ(a.widom[3].total.overall.weights.scaled_sum(), b.widom[3].total.overall.weights.scaled_sum());

  AnalyzeOptions options;
  options.out_dir = dir.file("tables");
  analyze_results(dir.file("whole.h5"), options);
  const auto staged = read_csv(dir.file("tables/staged.csv"));
  ASSERT_EQ(staged.size(), 2u);
  ASSERT_EQ(staged[0][9], "mu_ex");
  const double mu = std::stod(staged[1][9]);
  EXPECT_GT(mu, 0.0);
  EXPECT_LT(mu, 200.0);
  EXPECT_EQ(staged[1][7], "3");  // windows
  const auto windows = read_csv(dir.file("tables/staged_windows.csv"));
  ASSERT_EQ(windows.size(), 4u);
  EXPECT_NEAR(std::stod(windows[3][3]), mu - std::stod(staged[1][15]), 1e-6 * mu);  // f_{K-1} + exclusion
  EXPECT_EQ(staged[1][20], "180");                                                  // 30 samples x 6 replicas
  // The replica flow: window 0 holds only replicas that came from it; the columns it fills.
  ASSERT_EQ(windows[0].size(), 12u);
  EXPECT_EQ(windows[0][8], "du_dlambda_mean");
  EXPECT_EQ(windows[0][10], "b_correlation_steps");
  for (int k = 1; k < 4; ++k)
    EXPECT_GE(std::stod(windows[k][10]), 10.0) << k;  // g >= 1 of samples 10 steps apart
  EXPECT_EQ(windows[0][6], "up_fraction");
  EXPECT_EQ(windows[1][6], "1");
  ASSERT_EQ(staged[0].size(), 48u);
  EXPECT_EQ(staged[0][45], "ti_quadrature_error");
  EXPECT_EQ(staged[0][46], "estimators_agree");
  EXPECT_EQ(staged[0][47], "forward_backward_settled");
  EXPECT_NE(staged[1][40].find("fewer than 4 ladders"), std::string::npos);  // 2 ladders
  // BAR over neighbouring windows: the same free energy as MBAR on these samples, within 0.05 kT.
  EXPECT_EQ(staged[0][43], "bar_mu_ex");
  EXPECT_NEAR(std::stod(staged[1][43]), mu, 0.05);
  // TI beside MBAR: the trapezoid of the windows' <du/dlambda> plus the exclusion term.
  EXPECT_EQ(staged[0][41], "ti_mu_ex");
  {
    double ti = 0;
    for (int k = 1; k + 1 < 4; ++k) {
      const double step = std::stod(windows[k + 1][2]) - std::stod(windows[k][2]);
      ti += 0.5 * step * (std::stod(windows[k][8]) + std::stod(windows[k + 1][8]));
    }
    EXPECT_NEAR(ti + std::stod(staged[1][15]), std::stod(staged[1][41]), 1e-6 * mu);
  }
  // Forward/backward convergence: ten fractions each way, meeting at the full estimate.
  const auto convergence = read_csv(dir.file("tables/staged_convergence.csv"));
  ASSERT_EQ(convergence.size(), 11u);
  EXPECT_EQ(convergence[10][1], "1");
  EXPECT_NEAR(std::stod(convergence[10][2]), mu, 1e-6 * mu);
  EXPECT_NEAR(std::stod(convergence[10][3]), mu, 1e-6 * mu);
  EXPECT_NE(convergence[1][2], convergence[1][3]);
  EXPECT_EQ(staged[0][32], "analysed_round_trips");
  EXPECT_EQ(staged[0][36], "flow_largest_fall");
  // Each ladder's own mu_ex, and the standard error of the two; a 600-step run gives reasons.
  EXPECT_EQ(staged[0][37], "ladder_mu_ex_sem");
  EXPECT_EQ(staged[0][40], "unconverged_reasons");
  EXPECT_EQ(staged[1][17], "0");
  EXPECT_NE(staged[1][40], "");
  const auto ladders = read_csv(dir.file("tables/staged_ladders.csv"));
  ASSERT_EQ(ladders.size(), 3u);
  EXPECT_NEAR(std::abs(std::stod(ladders[1][2]) - std::stod(ladders[2][2])) / 2, std::stod(staged[1][37]),
              1e-6 * mu);
  EXPECT_LE(std::stod(staged[1][32]), std::stod(staged[1][21]));  // seen in the samples: at most the record
  // The distribution of b per window: 40 bins each, every analysed sample once in the window its
  // replica held (30 samples x 6 replicas), from --staged-from on as well.
  const auto window_samples = [&](const std::string& file) {
    const auto table = read_csv(dir.file(file));
    EXPECT_EQ(table[0].size(), 10u);
    EXPECT_EQ(table[0][6], "window_samples");
    EXPECT_EQ(table.size(), 1u + 3 * 40);
    double total = 0;
    for (std::size_t row = 1; row < table.size(); row += 40) total += std::stod(table[row][6]);
    return total;
  };
  EXPECT_EQ(window_samples("tables/staged_b.csv"), 180.0);
  AnalyzeOptions later = options;
  later.out_dir = dir.file("later");
  later.staged_from = 450;
  analyze_results(dir.file("whole.h5"), later);
  EXPECT_EQ(read_csv(dir.file("later/staged.csv"))[1][20], "90");  // steps 460 ... 600
  EXPECT_EQ(window_samples("later/staged_b.csv"), 90.0);
  // --staged-until: the samples up to a step (310 ... 450), every staged table alike; a span that
  // ends before it starts is refused.
  AnalyzeOptions earlier = options;
  earlier.out_dir = dir.file("earlier");
  earlier.staged_until = 450;
  analyze_results(dir.file("whole.h5"), earlier);
  EXPECT_EQ(read_csv(dir.file("earlier/staged.csv"))[1][20], "90");
  EXPECT_EQ(window_samples("earlier/staged_b.csv"), 90.0);
  EXPECT_EQ(read_csv(dir.file("earlier/staged_replicas.csv"))[1][5], "15");
  EXPECT_NE(read_csv(dir.file("earlier/staged.csv"))[1][9], read_csv(dir.file("tables/staged.csv"))[1][9]);
  earlier.staged_from = 450;
  EXPECT_THROW(analyze_results(dir.file("whole.h5"), earlier), std::invalid_argument);
  // Where each replica spent production: 6 replicas of 2 ladders, 30 samples each, windows 0-2.
  const auto replica_table = read_csv(dir.file("tables/staged_replicas.csv"));
  ASSERT_EQ(replica_table.size(), 7u);
  EXPECT_EQ(replica_table[0][3], "mean_window");
  for (std::size_t row = 1; row < replica_table.size(); ++row) {
    EXPECT_EQ(replica_table[row][5], "30");
    EXPECT_GE(std::stod(replica_table[row][3]), 0.0);
    EXPECT_LE(std::stod(replica_table[row][3]), 2.0);
  }
  // The whole overlap matrix, rows summing to 1; the half-run estimates next to the whole.
  const auto overlap = read_csv(dir.file("tables/staged_overlap.csv"));
  ASSERT_EQ(overlap.size(), 10u);
  for (int row = 0; row < 3; ++row) {
    double sum = 0;
    for (int k = 0; k < 3; ++k) sum += std::stod(overlap[1 + 3 * row + k][3]);
    EXPECT_NEAR(sum, 1.0, 1e-9);
  }
  EXPECT_TRUE(std::isfinite(std::stod(staged[1][26])) && std::isfinite(std::stod(staged[1][27])));
  // The other analyses see only the lambda = 0 windows: two replicas per point.
  const auto observables = read_csv(dir.file("tables/observables.csv"));
  const auto replicas = std::find(observables[0].begin(), observables[0].end(), "replicas");
  ASSERT_NE(replicas, observables[0].end());
  EXPECT_EQ(observables[1][replicas - observables[0].begin()], "2");
}

// A checkpoint in the second half of the pilot keeps the pilot's staged samples inline (the pilot
// still needs them) while the series rows go into a segment: the file reads back, and a run killed
// there resumes to the uninterrupted run's samples.
TEST(RunDriver, ACheckpointDuringThePilotKeepsTheFileReadable) {
  RunFolder dir("pilot_checkpoint");
  std::string text = kStagedConfig;
  text.replace(text.find("pilot_steps = 100"), 17, "pilot_steps = 300");  // checkpoints at 200, 400
  const RunConfig config = parse_run_config(text);
  run_simulation(config, options_for(dir.file("whole.h5")));
  RunOptions killed = options_for(dir.file("killed.h5"));
  killed.abort_after_step = 250;
  run_simulation(config, killed);
  RunRecord at_kill;
  ASSERT_NO_THROW(at_kill = read_results_file(dir.file("killed.h5")));
  EXPECT_EQ(at_kill.chain.step, 200);
  EXPECT_FALSE(at_kill.staged.step.empty());  // the pilot's second-half samples, inline
  RunOptions resume = options_for(dir.file("killed.h5"));
  resume.resume = true;
  run_simulation(config, resume);
  const RunRecord a = read_results_file(dir.file("whole.h5")), b = read_results_file(dir.file("killed.h5"));
  EXPECT_EQ(a.staged.step, b.staged.step);
  EXPECT_EQ(a.staged.a, b.staged.a);
  EXPECT_EQ(a.staged.lambdas, b.staged.lambdas);
  EXPECT_EQ(a.series.column("energy"), b.series.column("energy"));
  EXPECT_EQ(a.chain.positions, b.chain.positions);
}

// The ranks of an MPI run keep the rows select_rows gives them and rank 0 merges their records:
// for any rank count the merged record is the record, byte for byte in its HDF5 image, also when
// the ranks split the ladders of one sweep point and in the middle of a run (history segments, the
// chain, the ladders' state).
TEST(RunDriver, RowsSharedAmongAnyNumberOfRanksMergeBackBitForBit) {
  RunFolder dir("partition");
  std::string text = kStagedConfig;
  text.replace(text.find("count = 2"), 9, "count = [0, 2]");
  const RunConfig config = parse_run_config(text);
  RunOptions options = options_for(dir.file("r.h5"));
  options.abort_after_step = 450;  // after the checkpoint at 400: rows in segments and inline
  run_simulation(config, options);
  const RunRecord whole = read_results_file(dir.file("r.h5"));
  ASSERT_EQ(whole.replicas.size(), 12u);
  ASSERT_EQ(whole.staged.ladders(), 4);
  ASSERT_GT(whole.staged.samples(), 0u);
  ASSERT_GT(whole.series.samples(), 0u);
  const std::vector<unsigned char> image = results_image(whole);
  ASSERT_EQ(results_image(whole), image);  // images are deterministic
  for (int ranks = 1; ranks <= 4; ++ranks) {
    std::vector<RunRecord> parts;
    for (int k = 0; k < ranks; ++k) {
      const RowRange rows = rank_rows(12, 3, k, ranks);
      parts.push_back(read_results_image(results_image(select_rows(whole, rows))));
      EXPECT_EQ(parts.back().replicas.front().ladder, rows.first / 3);
      EXPECT_EQ(parts.back().staged.members.front(), 0);  // batch replicas count from the share's start
    }
    EXPECT_EQ(results_image(merge_rows(parts)), image) << ranks << " ranks";
  }
  EXPECT_THROW(select_rows(whole, {1, 3}), std::invalid_argument);  // splits a ladder
  EXPECT_THROW(select_rows(whole, {9, 6}), std::invalid_argument);  // leaves the table
  std::vector<RunRecord> parts{select_rows(whole, {0, 6}), select_rows(whole, {6, 6})};
  parts[1].series.step.back() += 1;  // a rank at another sample
  EXPECT_THROW(merge_rows(parts), std::invalid_argument);
}

}  // namespace
}  // namespace memtube
