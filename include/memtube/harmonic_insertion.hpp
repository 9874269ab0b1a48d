#pragma once
// The weak-field anchor of mu_ex: the excess chemical potential of one Gaussian spontaneous-
// curvature field on a harmonic (Monge-gauge) membrane of rigidity kappa under frame tension sigma
// in a periodic Lx x Ly frame (docs/method.md, section 5, "The harmonic anchor"). With the field
// g(r) = C0 exp(-r^2 / (2 eps^2)), its transform g_q = 2 pi eps^2 C0 exp(-q^2 eps^2 / 2) and the
// frame's modes q = 2 pi (n / Lx, m / Ly):
//   mu = (kappa / (2 A)) sum_q |g_q|^2 w(q),   A = Lx Ly,
//   w(0) = 1, w(q) = sigma / (kappa q^2 + sigma) for 0 < |q| <= q_lattice, w = 1 beyond,
// exact for a Gaussian membrane (the coupling b is Gaussian: mu = a - 2 var_0(b)). Three parts:
// the q = 0 term (the frame's curvature has no mean, so the membrane cannot meet the field's mean
// H0), the modes beyond the lattice, and the tension term. The membrane is unstable (the frame
// buckles) when kappa q_min^2 + sigma <= 0: then mu is NaN and `stable` false. Pure C++.
#include <vector>

namespace memtube {

struct HarmonicInsertionInput {
  double kappa = 20, sigma = 0;     // kT, kT / a0^2
  double c0 = 0.8, epsilon2 = 6.3;  // 1/a0, a0^2
  double box_x = 0, box_y = 0;      // a0
  double q_lattice = 0;             // 1/a0: the modes the lattice carries (pi / l); <= 0: all
};

struct HarmonicInsertion {
  double mu_ex = 0;           // kT
  double coupling_a = 0;      // a = (kappa / 2) int g^2 = (pi / 2) kappa C0^2 eps^2 (continuum)
  double variance_b = 0;      // var_0(b) of the harmonic membrane
  double zero_mode = 0;       // the q = 0 term of mu
  double beyond_lattice = 0;  // the modes beyond q_lattice
  double tension_term = 0;    // the modes within, weighted sigma / (kappa q^2 + sigma)
  bool stable = true;
};

HarmonicInsertion harmonic_insertion(const HarmonicInsertionInput& input);

// The same Gaussian approximation measured instead of predicted: from the couplings (a, b) of a
// test field at zero coupling (staged window 0), dE = a - 2 b and
//   mu_2 = <dE>_0 - var_0(dE) / 2 + exclusion,
// the second-cumulant (Gaussian) estimate, exact when dE is Gaussian; its gap to the MBAR value
// measures how far the membrane under the field is from harmonic (a buckled frame makes b
// non-Gaussian). Samples in time order; errors by 10 blocks.
struct GaussianInsertion {
  double mean_a = 0, mean_b = 0, variance_b = 0;
  double mu_ex = 0, mu_ex_err = 0;
  long samples = 0;
};
GaussianInsertion gaussian_insertion(const std::vector<double>& a, const std::vector<double>& b,
                                     double exclusion);

}  // namespace memtube
