#pragma once
// Tubules and the micelle model (docs/method.md section 7): clusters of vertices with H >= cut that
// are connected through mesh edges (periodic wrap comes with the topology), the proteins inside
// and outside them, and the fit of zeta and n_P* to n_1(n_P). Pure C++.
#include <vector>

#include "memtube/mesh.hpp"

namespace memtube {

struct TubeCensus {
  int tubes = 0;                 // clusters with at least min_size vertices
  double vertices_per_tube = 0;  // n_vpt (0 without tubes)
  double proteins_per_tube = 0;  // n_ppt (0 without tubes)
  int proteins_outside = 0;      // n_1: fields on vertices outside every tube
  std::vector<int> cluster_of;   // per vertex: tube index or -1
};

// Clusters of vertices with mean_curvature >= cut connected through ring edges; clusters below
// min_size vertices do not count as tubes (their fields count in n_1).
TubeCensus count_tubes(const Mesh& mesh, const std::vector<double>& mean_curvature,
                       const std::vector<int>& protein_vertices, double cut = 0.5, int min_size = 3);

// The tubules with their necks, for the spectrum of the planar part ([S] App. A): each tube of
// `census` grown through mesh edges into every vertex whose height lies beyond the planar band on
// the tube's side, (z - z_p) s > band_width * sd_p, where z_p and sd_p are the mean and standard
// deviation of the heights of the vertices not removed, s = +1 for a tube above the plane and -1
// below; the band is re-estimated from the remaining vertices `iterations` times; then a margin
// of `margin_rings` edge rings takes the neck's foot inside the band. The H >= cut clusters alone
// stop where the tube's cap and wall end and leave the neck, whose heights are far outside the
// planar fluctuations and dominate every mode (docs/analysis.md; the defaults were chosen on the
// synthetic tubules of tests/test_analysis.cpp). Per vertex: 1 = removed (tube or neck), 0 = planar.
std::vector<char> tubule_mask(const Mesh& mesh, const TubeCensus& census, double band_width = 1.5,
                              int iterations = 3, int margin_rings = 1);

// Micelle model n_P = n_1 [1 + (2 n_1 / n_P*)^(M - 1)] with M = zeta n_ppt.
double micelle_total(double n_1, double zeta, double n_ppt, double n_star);
// n_1 for a given n_P (bisection on [0, n_P]; micelle_total grows monotonically in n_1).
double micelle_free_fields(double n_p, double zeta, double n_ppt, double n_star);

// Only M = zeta n_ppt enters the model: where n_ppt hardly varies over the points, zeta alone is
// not determined, so M (at the mean measured n_ppt) is the quantity to report.
struct MicelleFit {
  double zeta = 0, zeta_err = 0, n_star = 0, n_star_err = 0, rms = 0;
  double m = 0, m_err = 0;  // M = zeta <n_ppt> and its error
  bool converged = false;
};

// Least squares of measured n_1 against the model's n_1(n_P) over (zeta, n_P*), with errors from
// the curvature of the cost (Gauss-Newton); n_ppt per point enters as measured. Needs >= 3 points.
MicelleFit fit_micelle_model(const std::vector<double>& n_p, const std::vector<double>& n_1,
                             const std::vector<double>& n_ppt);

}  // namespace memtube
