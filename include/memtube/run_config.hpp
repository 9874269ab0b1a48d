#pragma once
// A run as the user describes it in TOML (docs/config.md): membrane, proteins, run length, Widom
// schedule and outputs. Any physical parameter may be a list; the sweep is the Cartesian product
// of the lists times the replicas per point, all in one batch. Pure C++ (toml++ stays inside
// host/config/run_config.cpp).
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "memtube/replica_setup.hpp"
#include "memtube/widom.hpp"

namespace memtube {

// Bad input: the message names the key, the value and what is allowed.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The starting lattice's link length when none is given (and always at constant frame tension).
constexpr Real kDefaultLinkLength = 1.3;

struct MembraneConfig {
  int nx = 30, ny = 30;
  std::vector<Real> link_length{kDefaultLinkLength};  // initial link length l (a0)
  std::vector<Real> excess_area;  // alternative to link_length: target A/A_p (calibrated l)
  // Alternative to both: constant frame tension tau (kT/a0^2), A_p sampled by box moves from the
  // l = 1.3 lattice (kDefaultLinkLength).
  std::vector<Real> frame_tension;
  bool by_frame_tension() const { return !frame_tension.empty(); }
  std::vector<Real> kappa{20.0};
  std::vector<Real> sigma_bare{0.0};
  Real initial_noise = 0.05;  // heights of the starting lattice uniform in [-noise, noise]
};

struct ProteinConfig {
  std::vector<Real> c0{0.8};
  std::vector<Real> epsilon2{6.3};
  std::vector<int> count{0};
  Real cutoff = 0.0;         // field range r_c in a0 (0: exact sums over all fields)
  bool cutoff_auto = false;  // cutoff = "auto": r_c = 4.3 sqrt(epsilon2) at each sweep point
  // r_c of a sweep point (docs/method.md: 4.3 eps keeps the field to a relative 1e-4).
  Real cutoff_for(Real epsilon2) const;
};

struct RunLength {
  std::int64_t steps = 100000;
  Real equilibration_fraction = 0.5;  // the production phase is the rest
  std::uint64_t seed = 1;
  int replicas = 4;                  // per sweep point
  bool tune_vertex_step = true;      // adapt delta in the first half of equilibration
  Real vertex_step = 0.1;            // initial delta
  int undulation_moves = 0;          // collective undulation moves per step (0: none)
  int undulation_max_mode = 2;       // their modes: max(|m|, |n|) <= this
  Real undulation_amplitude = 0.5;   // their amplitude limit, in units of the mode's 1-kT amplitude
  int bump_moves = 0;                // collective bumps under a field per step (0: none)
  Real bump_radius = 4.0;            // their radius R, a0
  Real bump_amplitude = 0.3;         // their largest height change at the centre, a0
  int energy_check_interval = 1000;  // full recomputation and mesh validation
  // Box moves per step (membrane.frame_tension only; default 10 there), their initial largest
  // |d ln A_p|, and whether the first half of equilibration tunes it as it does delta.
  int box_moves = 0;
  Real box_step = 3e-4;
  bool tune_box_step = true;
  int max_cells_per_axis = -1;  // -1: "auto" (kAutoCells)        // checkerboard cells (see SamplerSettings)
};

struct OutputConfig {
  std::string file = "memtube_results.h5";
  int sample_interval = 100;        // time series, P(H) and undulation spectrum
  int snapshot_interval = 0;        // 0: no snapshots
  int checkpoint_interval = 10000;  // results file rewritten (atomically) this often
  Real spectrum_q_max = 1.0;        // undulation modes 0 < |q| <= q_max (1/a0)
  Real test_area_epsilon = 1e-4;    // test-area xy scaling 1 +- epsilon at every sample (0: off)
  int curvature_bins = 100;         // P(H) histogram over [curvature_min, curvature_max)
  Real curvature_min = -1.0;
  Real curvature_max = 1.5;
};

// Staged (alchemical) insertion of a test field (docs/config.md [insertion], docs/sampler.md).
// "widom": plain Widom insertion only (no test fields); "staged": every replica of a point becomes
// a ladder of `windows` replicas whose test fields carry the couplings lambda_k, with replica
// exchange between neighbouring windows; "both": staged, plus plain Widom on the lambda = 0 windows.
struct InsertionConfig {
  std::string method = "widom";
  int windows = 12;              // K; lambda_k = k / (K - 1) unless `lambdas` or a pilot sets them
  std::vector<Real> lambdas;     // by hand: 0 = lambda_0 < ... < lambda_{K-1} = 1
  int interval = 10;             // steps between (a, b, H) samples in production
  int exchange_interval = 10;    // steps between replica-exchange events
  Real teleports = 5;            // teleport attempts of each test field per step
  std::int64_t pilot_steps = 0;  // > 0: the first pilot_steps of equilibration re-space the ladder
  bool staged() const { return method != "widom"; }
  bool widom() const { return method != "staged"; }
  // The ladder before any pilot.
  std::vector<double> initial_lambdas() const;
};

// The longest run (run.steps, and a resumed or extended run's total).
constexpr std::int64_t kMaxRunSteps = std::int64_t(1) << 50;

struct RunConfig {
  MembraneConfig membrane;
  ProteinConfig proteins;
  RunLength run;
  WidomSettings widom;
  InsertionConfig insertion;
  OutputConfig output;
  std::string source_text;  // the TOML as given, stored in the results file
  std::string source_name;  // file name or "<string>"
};

// One point of the sweep: the parameters every replica of the point shares.
struct SweepPoint {
  MembraneParameters parameters;  // kappa, sigma_bare, c0, epsilon2, field_cutoff, link_length
  int protein_count = 0;
  Real excess_area_target = 0;  // 0 when the point was given by link length
};

// Parses and validates; throws ConfigError naming the key (e.g. "membrane.kappa[1]"), the value
// and the allowed range. Unknown sections and keys are errors.
RunConfig parse_run_config(const std::string& toml_text, const std::string& source_name = "<string>");
RunConfig load_run_config(const std::string& path);  // reads the file, then parse_run_config

// Cartesian product, in the order kappa, sigma_bare, link length (or excess area, or frame
// tension), c0, epsilon2, count (the last varies fastest).
std::vector<SweepPoint> sweep_points(const RunConfig& config);

// Link length whose tensionless membrane (kappa = 20, no proteins) has the given excess area,
// interpolated in the calibration table of docs/validation.md; throws ConfigError outside it.
Real link_length_for_excess_area(Real excess_area);

std::int64_t equilibration_steps(const RunConfig& config);

// The keys ("run.steps", "proteins.count", ...) whose values differ between two config texts
// (comments, layout and key order do not count); a text that does not parse counts as "<syntax>".
std::vector<std::string> differing_config_keys(const std::string& a, const std::string& b);

// Replicas in the batch (sweep points x replicas x staged windows), without building the sweep.
std::int64_t batch_replica_count(const RunConfig& config);
// Host memory the run will hold (bytes, an upper estimate from measured runs: ~1.5 kB per
// replica-vertex for meshes, caches and the checkpoint copy, plus the time series, staged samples
// and histograms as they grow to the end of the run). Split among `ranks` MPI ranks: what a node
// like rank 0's holds with `ranks_on_node` ranks on it (each the largest share of the replicas;
// rank 0 also the merged record and chain state of all of them at each checkpoint). Every rank
// checks this, so nodes without rank 0 are checked conservatively.
double estimated_host_memory(const RunConfig& config, int ranks = 1, int ranks_on_node = 1);
// Throws ConfigError with the estimate when the run cannot fit in `available_bytes` (80 % of it).
void check_host_memory(const RunConfig& config, double available_bytes, int ranks = 1, int ranks_on_node = 1);
// This machine's physical memory in bytes (what check_host_memory is given).
double physical_memory_bytes();

}  // namespace memtube
