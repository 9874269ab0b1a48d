#pragma once
// Modes of a mean-curvature distribution P(H): is it bimodal (a planar and a tubular
// population), and where is the cut between the modes (docs/method.md section 7). Pure C++.
#include <vector>

namespace memtube {

struct CurvatureModes {
  bool bimodal = false;
  double main_mode = 0;    // H of the highest peak
  double second_mode = 0;  // H of the second peak (bimodal only)
  double cut = 0;          // H of the lowest density between the two peaks (bimodal only)
};

// density over bins [edges[b], edges[b+1]); smoothed over 5 bins. Bimodal when a second local
// maximum above 0.2 % of the highest is separated from it by a valley below half its own height;
// of several such maxima the highest is the second mode.
CurvatureModes find_curvature_modes(const std::vector<double>& edges, const std::vector<double>& density);

}  // namespace memtube
