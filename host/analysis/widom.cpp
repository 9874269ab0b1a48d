#include "memtube/widom.hpp"

#include <cmath>

namespace memtube {

void LogSumExp::add(double log_weight) {
  if (log_weight == -std::numeric_limits<double>::infinity()) return;
  if (log_weight > max_) {
    scaled_sum_ = scaled_sum_ * std::exp(max_ - log_weight) + 1.0;
    max_ = log_weight;
  } else {
    scaled_sum_ += std::exp(log_weight - max_);
  }
}

void LogSumExp::merge(const LogSumExp& other) {
  if (other.empty()) return;
  if (empty()) {
    *this = other;
    return;
  }
  if (other.max_ > max_) {
    scaled_sum_ = scaled_sum_ * std::exp(max_ - other.max_) + other.scaled_sum_;
    max_ = other.max_;
  } else {
    scaled_sum_ += other.scaled_sum_ * std::exp(other.max_ - max_);
  }
}

double LogSumExp::log_sum() const { return empty() ? max_ : max_ + std::log(scaled_sum_); }

LogSumExp LogSumExp::from_parts(double max, double scaled_sum) {
  LogSumExp l;
  l.max_ = max;
  l.scaled_sum_ = scaled_sum;
  return l;
}

void WidomEstimate::add(double insertion_energy, bool occupied) {
  ++insertions;
  if (occupied) return;  // one field per vertex: weight 0
  weights.add(-insertion_energy);
  squared_weights.add(-2.0 * insertion_energy);
}

void WidomEstimate::merge(const WidomEstimate& other) {
  weights.merge(other.weights);
  squared_weights.merge(other.squared_weights);
  insertions += other.insertions;
}

double WidomEstimate::excess_chemical_potential() const {
  if (weights.empty() || insertions == 0) return std::numeric_limits<double>::infinity();
  return -(weights.log_sum() - std::log(static_cast<double>(insertions)));
}

double WidomEstimate::effective_sample_size() const {
  if (weights.empty()) return 0.0;
  return std::exp(2.0 * weights.log_sum() - squared_weights.log_sum());
}

WidomAccumulator::WidomAccumulator(const WidomSettings& settings) : by_curvature(settings.histogram_bins) {}

void WidomAccumulator::add(const WidomSettings& settings, double insertion_energy, double site_curvature,
                           bool occupied) {
  overall.add(insertion_energy, occupied);
  (site_curvature < settings.curvature_cut ? planar : tubular).add(insertion_energy, occupied);
  const double width = (settings.histogram_max - settings.histogram_min) / settings.histogram_bins;
  const int bin = static_cast<int>(std::floor((site_curvature - settings.histogram_min) / width));
  if (bin >= 0 && bin < settings.histogram_bins) by_curvature[bin].add(insertion_energy, occupied);
}

}  // namespace memtube
