#pragma once
// Choice of the staged-insertion couplings from a pilot (docs/sampler.md, staged insertion): the
// windows are spaced evenly in thermodynamic length L(lambda) = int_0^lambda sd(du/dlambda') dlambda'
// (Shenfeld, Xu, Eastwood, Dror & Shaw, Phys. Rev. E 80, 046705, 2009), with
// du/dlambda = 2 lambda a - 2 b and its standard deviation at every lambda reweighted by MBAR
// from the pilot's samples. Neighbours a length dL apart overlap about as two Gaussians dL
// standard deviations apart, so even spacing in L equalises the neighbour overlaps. Pure C++.
#include <vector>

#include "memtube/staged_estimate.hpp"

namespace memtube {

struct LadderSpacing {
  std::vector<double> lambdas;      // K couplings, 0 ... 1
  double thermodynamic_length = 0;  // L(1)
  double length_per_gap = 0;        // L(1) / (K - 1): ~1 or less for good overlap
};

// samples: pooled pilot samples (window indices into pilot_lambdas); windows: K of the new ladder.
// Falls back to even spacing where the pilot gives no spread (L(1) = 0).
LadderSpacing space_by_thermodynamic_length(const std::vector<StagedSample>& samples,
                                            const std::vector<double>& pilot_lambdas, int windows);

}  // namespace memtube
