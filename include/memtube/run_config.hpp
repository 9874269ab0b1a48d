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

struct MembraneConfig {
  int nx = 30, ny = 30;
  std::vector<Real> link_length{1.3};  // initial link length l (a0)
  std::vector<Real> excess_area;       // alternative to link_length: target A/A_p (calibrated l)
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
  // r_c of a sweep point (METHOD.md: 4.3 eps keeps the field to a relative 1e-4).
  Real cutoff_for(Real epsilon2) const;
};

struct RunLength {
  std::int64_t steps = 100000;
  Real equilibration_fraction = 0.5;  // the production phase is the rest
  std::uint64_t seed = 1;
  int replicas = 4;                  // per sweep point
  bool tune_vertex_step = true;      // adapt delta in the first half of equilibration
  Real vertex_step = 0.1;            // initial delta
  int energy_check_interval = 1000;  // full recomputation and mesh validation
  int max_cells_per_axis = 2;        // checkerboard cells (see SamplerSettings)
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

struct RunConfig {
  MembraneConfig membrane;
  ProteinConfig proteins;
  RunLength run;
  WidomSettings widom;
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

// Cartesian product, in the order kappa, sigma_bare, link length (or excess area), c0, epsilon2,
// count (the last varies fastest).
std::vector<SweepPoint> sweep_points(const RunConfig& config);

// Link length whose tensionless membrane (kappa = 20, no proteins) has the given excess area,
// interpolated in the calibration table of docs/validation.md; throws ConfigError outside it.
Real link_length_for_excess_area(Real excess_area);

std::int64_t equilibration_steps(const RunConfig& config);

}  // namespace memtube
