// Uses the installed memtube libraries: parses a sweep and solves a two-state MBAR problem whose
// answer is exact (the second state is the first shifted by 1.5 kT). Prints both.
#include <cstdio>

#include "memtube/mbar.hpp"
#include "memtube/run_config.hpp"

int main() {
  const memtube::RunConfig config = memtube::parse_run_config("[proteins]\ncount = [0, 4, 8]\n");
  Eigen::MatrixXd u(2, 3);
  u << 0.0, 0.1, 0.2, 1.5, 1.6, 1.7;
  const memtube::MbarResult r = memtube::solve_mbar(u, {3, 0});
  std::printf("points %zu df %.6f\n", memtube::sweep_points(config).size(), r.free_energies(1));
  return 0;
}
