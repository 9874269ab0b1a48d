#pragma once
// A quantity measured per replica, reduced to a point's mean and error: the standard deviation
// over the replicas with a finite value (as [S] reports its four replicas); with one such replica
// that replica's own error. Pure C++.
#include <cmath>
#include <vector>

namespace memtube {

struct Estimate {
  double mean = std::nan(""), error = std::nan("");
  int replicas = 0;  // replicas with a finite value
};

// errors[i] is replica i's own error (used only when it is the one finite replica). All values
// infinite (e.g. mu_t without a tubular site): mean = the first value, error NaN.
Estimate over_replicas(const std::vector<double>& values, const std::vector<double>& errors);
// The same where a single replica's error is `single_error` (a block error of its series).
Estimate over_replicas(const std::vector<double>& values, double single_error);

}  // namespace memtube
