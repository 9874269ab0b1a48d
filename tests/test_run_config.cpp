#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <set>
#include <string>

#include "memtube/excess_area_calibration.hpp"
#include "memtube/run_config.hpp"

namespace memtube {
namespace {

// The message of the ConfigError that parsing `text` throws ("" if it parses).
std::string error_of(const std::string& text) {
  try {
    parse_run_config(text);
  } catch (const ConfigError& error) {
    return error.what();
  }
  return "";
}

TEST(RunConfig, EmptyFileGivesTheDocumentedDefaults) {
  const RunConfig c = parse_run_config("");
  EXPECT_EQ(c.membrane.nx, 30);
  EXPECT_EQ(c.membrane.ny, 30);
  EXPECT_EQ(c.membrane.kappa, std::vector<Real>{20.0});
  EXPECT_EQ(c.proteins.c0, std::vector<Real>{0.8});
  EXPECT_EQ(c.proteins.epsilon2, std::vector<Real>{6.3});
  EXPECT_EQ(c.widom.interval, 100);
  EXPECT_EQ(c.widom.insertions, 20);
  EXPECT_DOUBLE_EQ(c.widom.curvature_cut, 0.5);
  EXPECT_EQ(sweep_points(c).size(), 1u);
}

TEST(RunConfig, ListsSpanACartesianProductWithCountFastest) {
  const RunConfig c = parse_run_config(R"(
[membrane]
kappa = [10, 20]
link_length = 1.3
[proteins]
c0 = [0.5, 0.8]
count = [0, 4, 8]
[run]
replicas = 3
)");
  const auto points = sweep_points(c);
  ASSERT_EQ(points.size(), 12u);
  EXPECT_EQ(points[0].protein_count, 0);
  EXPECT_EQ(points[1].protein_count, 4);
  EXPECT_EQ(points[2].protein_count, 8);
  EXPECT_DOUBLE_EQ(points[2].parameters.c0, 0.5);
  EXPECT_DOUBLE_EQ(points[3].parameters.c0, 0.8);
  EXPECT_DOUBLE_EQ(points[5].parameters.kappa, 10.0);
  EXPECT_DOUBLE_EQ(points[6].parameters.kappa, 20.0);
  EXPECT_DOUBLE_EQ(points[11].parameters.link_length, 1.3);
  EXPECT_EQ(c.run.replicas, 3);
}

TEST(RunConfig, ExcessAreaTargetsMapThroughTheCalibration) {
  const RunConfig c = parse_run_config("[membrane]\nexcess_area = [1.013, 1.016]\n");
  const auto points = sweep_points(c);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_DOUBLE_EQ(points[0].excess_area_target, 1.013);
  // Larger excess area needs a shorter initial link.
  EXPECT_GT(points[0].parameters.link_length, points[1].parameters.link_length);
  EXPECT_GT(points[1].parameters.link_length, 1.0);
  EXPECT_NE(error_of("[membrane]\nexcess_area = 2.0\n").find("membrane.excess_area = 2"), std::string::npos);
  EXPECT_NE(error_of("[membrane]\nexcess_area = 1.02\nlink_length = 1.3\n").find("give one of"),
            std::string::npos);
}

// Constant frame tension: a third way to give the state point, sweepable, from the l = 1.3
// lattice, with box moves (10 per step unless given); every box key is validated, and none is
// accepted without a frame tension.
TEST(RunConfig, FrameTensionPointsSweepWithBoxMovesAndBadKeysAreRefused) {
  const RunConfig c =
      parse_run_config("[membrane]\nframe_tension = [0.0, 0.5, 2.0]\n[output]\nspectrum_q_max = 0\n");
  const auto points = sweep_points(c);
  ASSERT_EQ(points.size(), 3u);
  EXPECT_EQ(batch_replica_count(c), 3 * c.run.replicas);
  EXPECT_DOUBLE_EQ(points[2].parameters.frame_tension, 2.0);
  EXPECT_DOUBLE_EQ(points[2].parameters.link_length, kDefaultLinkLength);
  EXPECT_EQ(c.run.box_moves, 10);
  EXPECT_DOUBLE_EQ(parse_run_config("[membrane]\nlink_length = 1.4\n").membrane.frame_tension.size(), 0);
  EXPECT_EQ(parse_run_config("[membrane]\nlink_length = 1.4\n").run.box_moves, 0);
  const std::string tension = "[membrane]\nframe_tension = 1.0\n[output]\nspectrum_q_max = 0\n";
  const std::vector<std::pair<std::string, std::string>> refused = {
      {"[membrane]\nframe_tension = 1.0\nlink_length = 1.3\n", "give one of"},
      {"[membrane]\nframe_tension = 1.0\nexcess_area = 1.02\n", "give one of"},
      {"[membrane]\nframe_tension = nan\n", "membrane.frame_tension"},
      {"[membrane]\nframe_tension = 1e3\n", "membrane.frame_tension"},
      {"[membrane]\nframe_tension = \"high\"\n", "membrane.frame_tension"},
      {"[run]\nbox_moves = 2\n", "run.box_moves"},
      {"[run]\nbox_step = 0.001\n", "need membrane.frame_tension"},
      {"[run]\ntune_box_step = false\n", "need membrane.frame_tension"},
      {tension + "[run]\nbox_moves = 0\n", "run.box_moves"},
      {tension + "[run]\nbox_moves = 4294967297\n", "run.box_moves"},
      {tension + "[run]\nbox_step = 0.5\n", "run.box_step"},
      {tension + "[run]\nbox_step = 0\n", "run.box_step"},
      {tension + "[run]\nbox_steps = 0.001\n", "box_steps"},
  };
  for (const auto& [text, key] : refused)
    EXPECT_NE(error_of(text).find(key), std::string::npos) << text << " -> " << error_of(text);
}

TEST(RunConfig, AutoCutoffFollowsEachFieldWidth) {
  const RunConfig c = parse_run_config("[proteins]\nepsilon2 = [2.3, 6.3]\ncutoff = \"auto\"\n");
  const auto points = sweep_points(c);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_DOUBLE_EQ(points[0].parameters.field_cutoff, 4.3 * std::sqrt(2.3));
  EXPECT_DOUBLE_EQ(points[1].parameters.field_cutoff, 4.3 * std::sqrt(6.3));
  EXPECT_DOUBLE_EQ(sweep_points(parse_run_config("[proteins]\ncutoff = 8\n"))[0].parameters.field_cutoff,
                   8.0);
  EXPECT_DOUBLE_EQ(sweep_points(parse_run_config(""))[0].parameters.field_cutoff, 0.0);  // exact sums
  EXPECT_EQ(error_of("[proteins]\ncutoff = \"far\"\n"),
            "proteins.cutoff = \"far\": a number (0 = exact, [1, 1000] a0) or \"auto\"");
}

TEST(RunConfig, BadValuesNameTheKeyTheValueAndTheRange) {
  EXPECT_EQ(error_of("[membrane]\nkappa = -1\n"), "membrane.kappa = -1: allowed range (0, 1e6] kT");
  EXPECT_EQ(error_of("[membrane]\nkappa = [20, 0]\n"), "membrane.kappa[1] = 0: allowed range (0, 1e6] kT");
  EXPECT_EQ(error_of("[membrane]\nlink_length = 1.8\n"),
            "membrane.link_length = 1.8: allowed range (1, sqrt(3)) a0");
  EXPECT_EQ(error_of("[membrane]\nnx = 4\nny = 4\n[proteins]\ncount = [2, 17]\n"),
            "proteins.count[1] = 17: more fields than vertices (nx * ny = 16)");
  EXPECT_EQ(error_of("[membrane]\nny = 7\n"), "membrane.ny = 7: must be even");
  EXPECT_EQ(error_of("[membrane]\nkappa = \"stiff\"\n"), "membrane.kappa = \"stiff\": expected a number");
  EXPECT_EQ(error_of("[run]\nsteps = 1.5\n"), "run.steps = 1.5: expected an integer");
  EXPECT_EQ(error_of("[membrane]\nkappa = []\n"),
            "membrane.kappa = []: expected a value or a non-empty list");
  EXPECT_EQ(error_of("[run]\ntune_vertex_step = 1\n"), "run.tune_vertex_step = 1: expected true or false");
  EXPECT_EQ(error_of("[run]\nundulation_moves = 4294967297\n"),
            "run.undulation_moves = 4294967297: allowed range [0, 100] per step");
  EXPECT_EQ(error_of("[run]\nundulation_max_mode = 0\n"),
            "run.undulation_max_mode = 0: allowed range [1, 64]");
  EXPECT_EQ(error_of("[run]\nundulation_amplitude = 0\n"),
            "run.undulation_amplitude = 0: allowed range [0.01, 10]");
  EXPECT_EQ(parse_run_config("[run]\nundulation_moves = 3\n").run.undulation_moves, 3);
  EXPECT_EQ(error_of("[run]\nbump_moves = 101\n"), "run.bump_moves = 101: allowed range [0, 100] per step");
  EXPECT_EQ(error_of("[run]\nbump_radius = 1\n"), "run.bump_radius = 1: allowed range [1.5, 20] a0");
  EXPECT_EQ(error_of("[run]\nbump_amplitude = nan\n"), "run.bump_amplitude = nan: expected a finite number");
  EXPECT_EQ(error_of("[run]\nbump_amplitude = \"big\"\n"), "run.bump_amplitude = \"big\": expected a number");
  EXPECT_EQ(parse_run_config("[run]\nbump_moves = 2\nbump_radius = 5\n").run.bump_radius, 5.0);
  // One batch holds one vertex count: sizes are not swept.
  EXPECT_EQ(error_of("[membrane]\nnx = [12, 30]\n"),
            "membrane.nx = an array: expected one integer (this key takes no list)");
  EXPECT_EQ(error_of("[membrane]\nkappa = [[20]]\n"),
            "membrane.kappa[0] = an array: expected one number (this key takes no list)");
  EXPECT_EQ(error_of("[widom]\ninsertions = 901\n"),
            "widom.insertions = 901: allowed range [0, nx * ny = 900] (0: no Widom)");
}

TEST(RunConfig, InsertionSectionIsValidatedLikeEveryOther) {
  const RunConfig plain = parse_run_config("");
  EXPECT_EQ(plain.insertion.method, "widom");
  EXPECT_FALSE(plain.insertion.staged());
  const RunConfig staged = parse_run_config("[insertion]\nmethod = \"both\"\nwindows = 5\n");
  EXPECT_TRUE(staged.insertion.staged());
  EXPECT_TRUE(staged.insertion.widom());
  EXPECT_EQ(staged.insertion.initial_lambdas(), (std::vector<double>{0, 0.25, 0.5, 0.75, 1}));
  const RunConfig by_hand =
      parse_run_config("[insertion]\nmethod = \"staged\"\nlambdas = [0, 0.1, 0.5, 1]\n");
  EXPECT_EQ(by_hand.insertion.windows, 4);
  EXPECT_FALSE(by_hand.insertion.widom());
  EXPECT_EQ(error_of("[insertion]\nmethod = \"fep\"\n"),
            "insertion.method = \"fep\": one of \"widom\", \"staged\", \"both\"");
  EXPECT_EQ(error_of("[insertion]\nmethod = \"staged\"\nwindows = 1\n"),
            "insertion.windows = 1: allowed range [2, 256]");
  EXPECT_EQ(error_of("[insertion]\nmethod = \"staged\"\nlambdas = [0, 0.5, 0.4, 1]\n"),
            "insertion.lambdas[2] = 0.4: must exceed insertion.lambdas[1] (the couplings increase)");
  EXPECT_NE(
      error_of("[insertion]\nmethod = \"staged\"\nlambdas = [0.1, 1]\n").find("must start at 0 and end at 1"),
      std::string::npos);
  EXPECT_NE(error_of("[insertion]\nmethod = \"staged\"\nwindows = 3\nlambdas = [0, 1]\n")
                .find("insertion.windows = 3: disagrees with the 2 insertion.lambdas"),
            std::string::npos);
  EXPECT_NE(error_of("[run]\nsteps = 1000\n[insertion]\nmethod = \"staged\"\npilot_steps = 600\n")
                .find("insertion.pilot_steps = 600: 0 (no pilot) or [2 * insertion.interval, equilibration "
                      "steps = 500]"),
            std::string::npos);
  EXPECT_NE(error_of("[insertion]\nwindows = 8\n").find("apply to method = \"staged\" or \"both\""),
            std::string::npos);
  EXPECT_NE(error_of("[insertion]\nmethod = \"staged\"\nwindow = 8\n").find("unknown key insertion.window"),
            std::string::npos);
  EXPECT_EQ(error_of("[insertion]\nmethod = \"staged\"\nexchange_interval = 0\n"),
            "insertion.exchange_interval = 0: allowed range [1, 2^30] steps");
  EXPECT_NE(error_of("[membrane]\nnx = 4\nny = 4\n[proteins]\ncount = 16\n[widom]\ninsertions = "
                     "4\n[insertion]\nmethod = \"staged\"\n")
                .find("no free vertex"),
            std::string::npos);
}

TEST(RunConfig, UnknownKeysAndSectionsAreErrors) {
  const std::string key = error_of("[membrane]\nkapa = 20\n");
  EXPECT_NE(key.find("unknown key membrane.kapa"), std::string::npos) << key;
  EXPECT_NE(key.find("kappa"), std::string::npos) << key;  // lists the keys it knows
  EXPECT_NE(error_of("[proteinz]\n").find("unknown section [proteinz]"), std::string::npos);
  EXPECT_NE(error_of("membrane = 3\n").find("must be a [section]"), std::string::npos);
}

TEST(RunConfig, SyntaxErrorsGiveLineAndColumn) {
  const std::string message = error_of("[membrane]\nkappa = = 3\n");
  EXPECT_EQ(message.rfind("<string>:2:", 0), 0u) << message;
  EXPECT_NE(message.find("TOML syntax error"), std::string::npos);
}

TEST(RunConfig, MissingFileIsAConfigError) {
  EXPECT_THROW(load_run_config("/nonexistent/memtube.toml"), ConfigError);
}

// Split among MPI ranks, the memory check counts what one node holds: its ranks' shares of the
// replicas, and on rank 0's node the merged record of all of them.
TEST(RunConfig, HostMemoryIsCheckedPerNodeWhenRanksShareTheSweep) {
  const RunConfig c = parse_run_config("[membrane]\nnx = 400\nny = 400\n[run]\nreplicas = 64\n");
  const double one = estimated_host_memory(c);
  const double one_per_node = estimated_host_memory(c, 8, 1);  // 8 replicas on each node
  EXPECT_LT(one_per_node, one / 3);
  EXPECT_GT(one_per_node, one / 8);
  EXPECT_GE(estimated_host_memory(c, 8, 8), one);  // all 8 ranks on one node hold it all
  // Rank 0's node also holds the merged chain states of all 64 replicas at a checkpoint.
  EXPECT_GT(one_per_node - (one - (64 << 20)) / 8 - (64 << 20), 64.0 * 400 * 400 * (3 * 8 + 10 * 4));
  const double available = one / 0.8 / 2;  // half of what one process needs
  EXPECT_THROW(check_host_memory(c, available), ConfigError);
  EXPECT_NO_THROW(check_host_memory(c, available, 8, 1));
  try {
    check_host_memory(c, available, 8, 8);
    ADD_FAILURE() << "8 ranks on one node fit in half the memory of one process";
  } catch (const ConfigError& error) {
    EXPECT_NE(std::string(error.what()).find("on a node of 8 of its 8 MPI ranks"), std::string::npos)
        << error.what();
  }
  // Staged insertion: ranks hold whole ladders (3 of 5 windows over 2 ranks: 2 ladders on one).
  const RunConfig staged = parse_run_config(
      "[membrane]\nnx = 400\nny = 400\n[run]\nreplicas = 3\n[insertion]\nmethod = \"staged\"\nwindows = 5\n");
  const double ladders = estimated_host_memory(staged);
  // (and rank 0's merged copies, about a sixth of the sampler's bytes per replica on top).
  EXPECT_GT(estimated_host_memory(staged, 2, 1), ladders * 2 / 3);
  EXPECT_LT(estimated_host_memory(staged, 2, 1), ladders * 0.9);
}

}  // namespace
}  // namespace memtube

namespace memtube {
namespace {

// Every config the repository ships parses and describes the sweep its comments promise.
TEST(RunConfig, ShippedConfigsAreValid) {
  const std::string root = MEMTUBE_SOURCE_DIR;
  const RunConfig demo = load_run_config(root + "/configs/demo.toml");
  EXPECT_EQ(sweep_points(demo).size() * demo.run.replicas, 12u);
  // The demo's staged point: one point, four independent ladders of three windows, plain Widom too.
  const RunConfig staged = load_run_config(root + "/configs/demo_staged.toml");
  EXPECT_EQ(sweep_points(staged).size(), 1u);
  EXPECT_EQ(staged.run.replicas, 4);
  EXPECT_EQ(staged.insertion.method, "both");
  EXPECT_EQ(staged.insertion.windows, 3);
  std::set<std::uint64_t> seeds;
  for (const char* area : {"1.013", "1.016", "1.029"}) {
    const RunConfig paper = load_run_config(root + "/configs/paper/table1_excess_area_" + area + ".toml");
    const auto points = sweep_points(paper);
    EXPECT_EQ(points.size() * paper.run.replicas, 1728u);
    EXPECT_EQ(paper.run.steps, 3000000);
    EXPECT_DOUBLE_EQ(points.front().excess_area_target, std::stod(area));
    // n_P in steps of 1 from 2 to 24 (n_P^crit resolved to one field).
    std::set<int> counts;
    for (const auto& p : points) counts.insert(p.protein_count);
    for (int n = 2; n <= 24; ++n) EXPECT_TRUE(counts.count(n)) << area << " lacks n_P = " << n;
    seeds.insert(paper.run.seed);
  }
  EXPECT_EQ(seeds.size(), 3u);  // no two excess areas share random numbers
  // Every validation config behind docs/validation.md parses (they are how its runs are redone).
  int validation_configs = 0;
  for (const auto& entry : std::filesystem::directory_iterator(root + "/configs/validation")) {
    if (entry.path().extension() != ".toml") continue;
    EXPECT_NO_THROW(sweep_points(load_run_config(entry.path().string()))) << entry.path();
    ++validation_configs;
  }
  EXPECT_GE(validation_configs, 10);
}

// The excess-area calibration is a strictly monotone table (interpolation needs it), and the
// long runs of docs/validation.md section 1 put the paper's A/A_p = 1.029 between l = 1.296
// (1.039) and 1.304 (1.028), near the buckling point; the first calibration, from 1.2e5-step runs
// that had not reached their plateau there, gave l = 1.292 (whose A/A_p is 1.042).
TEST(RunConfig, ExcessAreaCalibrationIsMonotone) {
  const auto& table = excess_area_calibration();
  for (std::size_t i = 1; i < table.size(); ++i) {
    EXPECT_GT(table[i].link_length, table[i - 1].link_length) << i;
    EXPECT_LT(table[i].excess_area, table[i - 1].excess_area) << i;
  }
  const Real l = link_length_for_excess_area(1.029);
  EXPECT_GT(l, 1.296);
  EXPECT_LT(l, 1.304);
}

}  // namespace
}  // namespace memtube

namespace memtube {
namespace {

// Every integer key held in an int is range-checked as a 64-bit value: 2^32 + 16 was cut to 16
// before (a 16 x 8 membrane from nx = 4294967312), 2^32 - 1 was refused as "-1".
TEST(RunConfig, IntegerKeysAreNeverCutTo32Bits) {
  const char* keys[][2] = {{"membrane", "nx"},
                           {"membrane", "ny"},
                           {"run", "replicas"},
                           {"run", "energy_check_interval"},
                           {"widom", "interval"},
                           {"widom", "insertions"},
                           {"widom", "block_samples"},
                           {"output", "sample_interval"},
                           {"output", "snapshot_interval"},
                           {"output", "checkpoint_interval"},
                           {"insertion", "windows"},
                           {"insertion", "interval"},
                           {"insertion", "exchange_interval"},
                           {"widom", "histogram_bins"},
                           {"output", "curvature_bins"}};
  for (const auto& [section, key] : keys)
    for (const char* value : {"4294967312", "4294967295", "-4294967296", "9223372036854775807"}) {
      std::string text = std::string("[") + section + "]\n" + key + " = " + value + "\n";
      if (std::string(section) == "insertion") text += "method = \"staged\"\n";
      try {
        parse_run_config(text);
        ADD_FAILURE() << section << "." << key << " = " << value << " was accepted";
      } catch (const ConfigError& error) {
        // The message names the key and the value as given.
        EXPECT_NE(std::string(error.what()).find(std::string(section) + "." + key + " = " + value),
                  std::string::npos)
            << error.what();
      }
    }
  // The 64-bit keys: beyond their ranges refused naming the key; beyond 64 bits refused too (the
  // TOML parser's overflow), never wrapped. A sweep list element is checked like a single value.
  const char* wide_keys[][2] = {
      {"run", "steps"},      {"run", "undulation_moves"},   {"run", "undulation_max_mode"},
      {"run", "bump_moves"}, {"run", "max_cells_per_axis"}, {"insertion", "pilot_steps"}};
  for (const auto& [section, key] : wide_keys)
    for (const char* value : {"9223372036854775807", "-9223372036854775808", "9223372036854775808"}) {
      std::string text = std::string("[") + section + "]\n" + key + " = " + value + "\n";
      if (std::string(section) == "insertion") text += "method = \"staged\"\n";
      EXPECT_NE(error_of(text), "") << section << "." << key << " = " << value << " was accepted";
    }
  EXPECT_NE(error_of("[run]\nseed = -1\n").find("run.seed = -1"), std::string::npos);
  EXPECT_NE(error_of("[run]\nseed = 9223372036854775808\n"), "");
  EXPECT_EQ(parse_run_config("[run]\nseed = 9223372036854775807\n").run.seed, 9223372036854775807ull);
  for (const char* value : {"4294967312", "4294967295", "-4294967296", "9223372036854775807"})
    EXPECT_NE(error_of(std::string("[proteins]\ncount = [0, ") + value + "]\n").find(value),
              std::string::npos)
        << "proteins.count element " << value;
  // The largest int still reaches the key's own range check.
  try {
    parse_run_config("[membrane]\nnx = 2147483647\n");
    ADD_FAILURE() << "nx = 2^31 - 1 accepted";
  } catch (const ConfigError& error) {
    EXPECT_EQ(std::string(error.what()).find("an integer of at most"), std::string::npos) << error.what();
  }
  // 2 x insertion.interval no longer overflows past the pilot check.
  EXPECT_THROW(
      parse_run_config("[insertion]\nmethod = \"staged\"\ninterval = 1073741824\npilot_steps = 10\n"),
      ConfigError);
}

}  // namespace
}  // namespace memtube
