#include "memtube/series_observables.hpp"

#include <cmath>

#include <stdexcept>

#include "memtube/move_counters.hpp"

namespace memtube {

Real SampleView::area() const {
  Real sum = 0;
  for (int v = 0; v < vertex_count; ++v) sum += vertex_area[v];
  return sum;
}

double SampleView::acceptance(int attempts_counter) const {
  const auto tried = counts[attempts_counter] - counts_before[attempts_counter];
  const auto taken = counts[attempts_counter + 1] - counts_before[attempts_counter + 1];
  return tried > 0 ? static_cast<double>(taken) / tried : 0.0;
}

const std::vector<SeriesObservable>& series_observables() {
  static const std::vector<SeriesObservable> table{
      {"energy", "Helfrich energy (kT)", Tabulated::mean_and_error, false,
       [](const SampleView& s) { return s.total_energy; }},
      {"area", "membrane area A (a0^2)", Tabulated::no, false, [](const SampleView& s) { return s.area(); }},
      {"excess_area", "A / A_p", Tabulated::mean_and_error, false,
       [](const SampleView& s) { return s.area() / (s.box_x * s.box_y); }},
      {"vertex_acceptance", "vertex-move acceptance over the last sample interval", Tabulated::mean, false,
       [](const SampleView& s) { return static_cast<Real>(s.acceptance(vertex_attempts)); }},
      {"flip_acceptance", "link-flip acceptance over the last sample interval", Tabulated::mean, false,
       [](const SampleView& s) { return static_cast<Real>(s.acceptance(flip_attempts)); }},
      {"exchange_acceptance",
       "Kawasaki exchange acceptance over the last sample interval (picks with one occupied end)",
       Tabulated::mean, false,
       [](const SampleView& s) { return static_cast<Real>(s.acceptance(exchange_attempts)); }},
      {"vertex_step", "vertex-move step delta (a0)", Tabulated::mean, false,
       [](const SampleView& s) { return s.vertex_step; }},
      {"mean_curvature_squared", "area-weighted mean of H^2 over the vertices (1/a0^2)", Tabulated::mean,
       false,
       [](const SampleView& s) {
         Real weighted = 0;
         for (int v = 0; v < s.vertex_count; ++v)
           weighted += s.vertex_area[v] * s.mean_curvature[v] * s.mean_curvature[v];
         return weighted / s.area();
       },
       2},
      {"projected_area", "projected area A_p = L_x L_y (a0^2; fluctuates at constant frame tension)",
       Tabulated::mean_and_error, false, [](const SampleView& s) { return s.box_x * s.box_y; }, 4},
      {"test_area_plus",
       "energy change (kT) of the frozen state scaled by 1 + epsilon in x, y and the box (+inf: weight 0)",
       Tabulated::no, true, [](const SampleView& s) { return static_cast<Real>(s.test_area[0]); }},
      {"test_area_minus", "the same for 1 - epsilon", Tabulated::no, true,
       [](const SampleView& s) { return static_cast<Real>(s.test_area[1]); }},
  };
  return table;
}

std::size_t series_column(const std::string& name) {
  const auto& table = series_observables();
  for (std::size_t k = 0; k < table.size(); ++k)
    if (name == table[k].name) return k;
  throw std::out_of_range("no series observable named " + name);
}

std::vector<Real> TimeSeries::production_values(const std::string& name, std::size_t R, std::size_t r) const {
  const std::vector<Real>& values = column(name);
  std::vector<Real> out;
  for (std::size_t s = 0; s < samples(); ++s)
    if (production[s]) out.push_back(values[s * R + r]);
  return out;
}

double mean_or_nan(const std::vector<Real>& values) {
  if (values.empty()) return std::nan("");
  double sum = 0;
  for (double v : values) sum += v;
  return sum / values.size();
}

const std::vector<Real>& TimeSeries::column(const std::string& name) const {
  static const std::vector<Real> none;
  const std::size_t k = series_column(name);
  return k < columns.size() ? columns[k] : none;
}

std::vector<Real>& TimeSeries::column(const std::string& name) {
  const std::size_t k = series_column(name);
  if (columns.size() < series_observables().size()) columns.resize(series_observables().size());
  return columns[k];
}

}  // namespace memtube
