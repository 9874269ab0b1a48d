#pragma once
// Reduced energy of a staged-insertion sample at coupling lambda relative to lambda = 0: with the
// couplings (a, b) of the test field in the sampled state, E(lambda) - E(0) = lambda^2 a - 2 lambda b.
namespace memtube {

inline double window_energy(double a, double b, double lambda) {
  return lambda * lambda * a - 2 * lambda * b;
}

// Its derivative du/dlambda = 2 lambda a - 2 b (thermodynamic integration, thermodynamic length).
inline double window_energy_slope(double a, double b, double lambda) { return 2 * lambda * a - 2 * b; }

}  // namespace memtube
