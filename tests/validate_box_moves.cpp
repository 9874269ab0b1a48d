// Thermodynamic consistency of the two frame tensions (label `validate`, not part of CI; about 5
// minutes on one core): at a fixed projected area A_0 the test-area method measures gamma(A_0);
// a box-move run at tau = gamma must then hold <A_p> = A_0 within the errors (the statistical
// error of <A_p> and the error of gamma carried through the area compressibility,
// d<A_p>/dtau = Var(A_p) in kT units). A mismatch points at the box move's Jacobian or at the
// test-area method's Jacobian and hard-constraint terms. 20 x 20 membranes (MEMTUBE_VALIDATE_SIZE), kappa 20,
// no proteins, two replicas per link length. Filter one state with --gtest_filter; set MEMTUBE_VALIDATE_STEPS
// (default 40000 production steps per run). Report (Markdown) to $MEMTUBE_VALIDATION_REPORT (default
// validation_box_moves.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "memtube/autocorrelation.hpp"
#include "memtube/lattice.hpp"
#include "memtube/sampler.hpp"
#include "memtube/test_area_tension.hpp"

namespace memtube {
namespace {

using Exec = Kokkos::DefaultExecutionSpace;

std::vector<ReplicaSetup> membranes(Real link_length, Real tau) {
  std::vector<ReplicaSetup> setups;
  for (int r = 0; r < 2; ++r) {
    LatticeSpec spec;
    // MEMTUBE_VALIDATE_SIZE: nx = ny (default 20).
    spec.nx = spec.ny =
        std::getenv("MEMTUBE_VALIDATE_SIZE") ? std::atoi(std::getenv("MEMTUBE_VALIDATE_SIZE")) : 20;
    spec.link_length = link_length;
    spec.z_noise = 0.05;
    spec.seed = 300 + r;
    ReplicaSetup s{build_hexagonal_lattice(spec), MembraneParameters{}, {}};
    s.parameters.kappa = 20;
    s.parameters.link_length = link_length;
    s.parameters.frame_tension = tau;
    s.replica_id = r;
    setups.push_back(s);
  }
  return setups;
}

struct Mean {
  double value = 0, error = 0, variance = 0;
};
Mean pooled_mean(const std::vector<std::vector<double>>& series) {
  Mean m;
  double n = 0, inefficiency = 0;
  for (const auto& s : series) {
    for (double v : s) m.value += v, n += 1;
    inefficiency += statistical_inefficiency(s) / series.size();
  }
  m.value /= n;
  for (const auto& s : series)
    for (double v : s) m.variance += (v - m.value) * (v - m.value) / n;
  m.error = std::sqrt(m.variance * inefficiency / n);
  return m;
}

// The test-area tension at epsilon -> 0, in case a residual O(epsilon) term remains (at 1e-4 on
// 20 x 20 a third of the grown states break a tether): gamma at each fit epsilon from the same
// samples, a weighted straight line in epsilon, its intercept; the error from the intercepts of 5
// blocks in time (each fitted alike).
struct ExtrapolatedTension {
  double gamma = 0, error = 0;
  std::vector<TestAreaTension> at;  // per epsilon, all samples
};
ExtrapolatedTension extrapolate_test_area(const std::vector<std::vector<std::vector<double>>>& plus,
                                          const std::vector<std::vector<std::vector<double>>>& minus,
                                          int vertices, double area, const std::vector<double>& epsilons) {
  ExtrapolatedTension out;
  for (std::size_t e = 0; e < epsilons.size(); ++e)
    out.at.push_back(test_area_tension(plus[e], minus[e], vertices, area, epsilons[e]));
  auto intercept = [&](double begin, double end) {
    double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t e = 0; e < epsilons.size(); ++e) {
      auto slice = [&](const std::vector<std::vector<double>>& series) {
        std::vector<std::vector<double>> part;
        for (const auto& s : series)
          part.emplace_back(s.begin() + static_cast<long>(begin * s.size()),
                            s.begin() + static_cast<long>(end * s.size()));
        return part;
      };
      const double g = test_area_tension(slice(plus[e]), slice(minus[e]), vertices, area, epsilons[e]).gamma;
      const double w = 1 / (out.at[e].gamma_err * out.at[e].gamma_err), x = epsilons[e];
      sw += w, sx += w * x, sy += w * g, sxx += w * x * x, sxy += w * x * g;
    }
    const double slope = (sw * sxy - sx * sy) / (sw * sxx - sx * sx);
    return (sy - slope * sx) / sw;
  };
  out.gamma = intercept(0, 1);
  const int blocks = 5;
  std::vector<double> b(blocks);
  double mean = 0, var = 0;
  for (int k = 0; k < blocks; ++k)
    mean += (b[k] = intercept(double(k) / blocks, double(k + 1) / blocks)) / blocks;
  for (double v : b) var += (v - mean) * (v - mean) / (blocks - 1);
  out.error = std::sqrt(var / blocks);
  return out;
}

void check_consistency(Real link_length) {
  const long steps =
      std::getenv("MEMTUBE_VALIDATE_STEPS") ? std::atol(std::getenv("MEMTUBE_VALIDATE_STEPS")) : 40000;
  const long equilibration = steps / 4, interval = 10;
  // Fit epsilons for gamma at epsilon -> 0, and memtube run's default (output.test_area_epsilon,
  // 1e-4; at 5e-3 nearly every scaled state of a 20 x 20 membrane breaks some tether).
  const std::vector<double> epsilons = {1e-5, 2e-5, 3e-5, 5e-5}, reported = {1e-4};
  std::vector<double> all_epsilons = epsilons;
  all_epsilons.insert(all_epsilons.end(), reported.begin(), reported.end());
  const Exec exec;
  SamplerSettings settings;
  settings.seed = 20261222;

  // 1. Fixed A_0: the test-area tension.
  const std::vector<ReplicaSetup> fixed_setups = membranes(link_length, 0);
  const double area0 = fixed_setups[0].mesh.box.length[0] * fixed_setups[0].mesh.box.length[1];
  const int n = fixed_setups[0].mesh.vertex_count();
  Sampler<Exec> fixed(exec, make_replica_batch(exec, fixed_setups), settings);
  fixed.tune_vertex_step(equilibration / 2);
  fixed.run(equilibration / 2);
  std::vector<std::vector<std::vector<double>>> plus(all_epsilons.size(),
                                                     std::vector<std::vector<double>>(2)),
      minus = plus;
  for (long done = 0; done < steps; done += interval) {
    fixed.run(interval);
    for (std::size_t e = 0; e < all_epsilons.size(); ++e) {
      const std::vector<double> changes = fixed.test_area_energies(all_epsilons[e]);
      for (int r = 0; r < 2; ++r)
        plus[e][r].push_back(changes[2 * r]), minus[e][r].push_back(changes[2 * r + 1]);
    }
  }
  const TestAreaTension at_default = test_area_tension(plus.back(), minus.back(), n, area0, reported[0]);
  plus.pop_back(), minus.pop_back();
  const ExtrapolatedTension extrapolated = extrapolate_test_area(plus, minus, n, area0, epsilons);
  TestAreaTension gamma;
  gamma.gamma = extrapolated.gamma;
  gamma.gamma_err = extrapolated.error;

  // 2. Box moves at tau = gamma, from the fixed run's last state (equilibrated at A_0, so a drift
  // of <A_p> is the mismatch, not a relaxation). Small steps, many of them: a box move is rejected
  // whenever any bond would cross a tether bound, and bonds sit at the bounds (scaling lengths by
  // 1 + 1e-4 breaks one in about a third of the states).
  SamplerSettings box_settings = settings;
  box_settings.box_moves = 10;
  box_settings.box_log_area_step = 3e-4;
  box_settings.vertex_step = 0.1;
  std::vector<ReplicaSetup> start = membranes(link_length, gamma.gamma);
  for (int r = 0; r < 2; ++r) start[r].mesh = download_mesh(exec, fixed.batch(), r);
  Sampler<Exec> boxed(exec, make_replica_batch(exec, start), box_settings);
  boxed.set_vertex_steps(fixed.vertex_steps());
  boxed.run(equilibration / 4);
  boxed.reset_statistics();
  std::vector<std::vector<double>> areas(2);  // per replica, every 10 steps
  for (long done = 0; done < steps; done += interval) {
    boxed.run(interval);
    const auto box = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), boxed.batch().box_length);
    for (int r = 0; r < 2; ++r) areas[r].push_back(box(r, 0) * box(r, 1));
  }
  const Mean area = pooled_mean(areas);
  const MoveStatistics stats = boxed.statistics();
  // gamma's error carried to <A_p>: d<A_p>/dtau = Var(A_p) / kT.
  const double carried = area.variance * gamma.gamma_err;
  const double tolerance = 3 * std::sqrt(area.error * area.error + carried * carried);

  const char* path = std::getenv("MEMTUBE_VALIDATION_REPORT");
  std::ofstream report(path ? path : "validation_box_moves.md", std::ios::app);
  // Drift: the pooled means of the first and the second half.
  std::vector<std::vector<double>> first, second;
  for (const auto& a : areas) {
    first.emplace_back(a.begin(), a.begin() + a.size() / 2);
    second.emplace_back(a.begin() + a.size() / 2, a.end());
  }
  report << std::setprecision(5) << "| " << link_length << " (" << n << " vertices) | " << area0 << " | ";
  for (const TestAreaTension& g : extrapolated.at) report << g.gamma << " +- " << g.gamma_err << " | ";
  report << at_default.gamma << " +- " << at_default.gamma_err << " | " << gamma.gamma << " +- "
         << gamma.gamma_err << " | " << area.value << " +- " << area.error << " | "
         << pooled_mean(first).value << " / " << pooled_mean(second).value << " | "
         << std::sqrt(area.variance) << " | " << carried << " | "
         << (area.value - area0) / std::sqrt(area.error * area.error + carried * carried) << " | "
         << stats.acceptance(0, box_attempts) << " | " << stats.count(0, box_floor_rejects) << " |\n";
  ASSERT_TRUE(std::isfinite(gamma.gamma)) << "no test-area sample had weight";
  EXPECT_EQ(stats.count(0, box_floor_rejects) + stats.count(1, box_floor_rejects), 0);
  EXPECT_LT(std::abs(area.value - area0), tolerance)
      << "l = " << link_length << ": gamma(A_0 = " << area0 << ") = " << gamma.gamma << " +- "
      << gamma.gamma_err << ", but at tau = gamma <A_p> = " << area.value << " +- " << area.error
      << " (carried " << carried << ")";
}

// The test-area tension against epsilon in one fixed-box run: scaled states that break a tether
// have weight 0, and their fraction f grows linearly with epsilon (bonds sit at the bounds). With
// the contact term counted in full (host/analysis/test_area_tension.cpp) gamma is the same at
// every epsilon within its errors; at 1e-6 the few zero-weight samples make it noisy. Reports gamma
// and the zero-weight fractions at 1e-6, 1e-5 and 1e-4.
TEST(ValidateBoxMoves, TestAreaTensionAgainstEpsilonAtL140) {
  const long steps =
      std::getenv("MEMTUBE_VALIDATE_STEPS") ? std::atol(std::getenv("MEMTUBE_VALIDATE_STEPS")) : 40000;
  const long equilibration = steps / 4, interval = 10;
  const Exec exec;
  SamplerSettings settings;
  settings.seed = 20261222;
  const std::vector<ReplicaSetup> setups = membranes(1.40, 0);
  const double area0 = setups[0].mesh.box.length[0] * setups[0].mesh.box.length[1];
  Sampler<Exec> fixed(exec, make_replica_batch(exec, setups), settings);
  fixed.tune_vertex_step(equilibration / 2);
  fixed.run(equilibration / 2);
  const std::vector<double> epsilons = {1e-6, 1e-5, 1e-4};
  std::vector<std::vector<std::vector<double>>> plus(3, std::vector<std::vector<double>>(2)), minus = plus;
  for (long done = 0; done < steps; done += interval) {
    fixed.run(interval);
    for (std::size_t e = 0; e < epsilons.size(); ++e) {
      const std::vector<double> changes = fixed.test_area_energies(epsilons[e]);
      for (int r = 0; r < 2; ++r)
        plus[e][r].push_back(changes[2 * r]), minus[e][r].push_back(changes[2 * r + 1]);
    }
  }
  const char* path = std::getenv("MEMTUBE_VALIDATION_REPORT");
  std::ofstream report(path ? path : "validation_box_moves.md", std::ios::app);
  std::vector<TestAreaTension> gammas;
  for (std::size_t e = 0; e < epsilons.size(); ++e) {
    gammas.push_back(test_area_tension(plus[e], minus[e], setups[0].mesh.vertex_count(), area0, epsilons[e]));
    report << std::setprecision(5) << "| 1.4 | " << epsilons[e] << " | " << gammas.back().gamma << " +- "
           << gammas.back().gamma_err << " | " << gammas.back().zero_weight_plus << " | "
           << gammas.back().zero_weight_minus << " |\n";
  }
  for (const TestAreaTension& g : gammas) EXPECT_TRUE(std::isfinite(g.gamma));
}

// Box moves alone on a frozen equilibrated shape (no vertex moves, no flips): the chain samples
// x = ln A_p from p(x) ~ exp((N + 1) x - E(s(x)) + tau A_p(x)) wherever the scaled shape is valid,
// s = exp((x - x_0) / 2). E(s) and validity come from the test-area energies of the same state on
// a fine grid of scalings, so the exact <x> is known; the chain's must match it. The test-area
// tension pooled over the chain's samples is reported beside tau.
TEST(ValidateBoxMoves, FrozenShapeBoxEnsembleIsTheExactOneAtL135) {
  const Exec exec;
  SamplerSettings settings;
  settings.seed = 4242;
  const std::vector<ReplicaSetup> setups = membranes(1.35, 0);
  Sampler<Exec> fixed(exec, make_replica_batch(exec, setups), settings);
  fixed.tune_vertex_step(2000);
  fixed.run(8000);
  const double tau = 0.3;
  std::vector<ReplicaSetup> start = membranes(1.35, tau);
  for (int r = 0; r < 2; ++r) start[r].mesh = download_mesh(exec, fixed.batch(), r);
  const int n = start[0].mesh.vertex_count();
  // The exact distribution of the scale s on a grid: E(s) - E(1) and validity, per replica.
  const std::vector<double> base = fixed.test_area_energies(1e-6);  // warms the call
  (void)base;
  const int grid = 2000;
  const double reach = 0.002;  // |s - 1|: beyond the nearest tether wall of an equilibrated shape
  std::vector<double> exact_mean(2, 0), weight_sum(2, 0);
  const double area0 = start[0].mesh.box.length[0] * start[0].mesh.box.length[1];
  for (int k = 1; k <= grid; ++k) {
    const double epsilon = reach * k / grid;
    const std::vector<double> changes = fixed.test_area_energies(epsilon);
    for (int r = 0; r < 2; ++r)
      for (int sign = 0; sign < 2; ++sign) {
        const double s = sign == 0 ? 1 + epsilon : 1 - epsilon, x = 2 * std::log(s);  // x - x_0
        const double dE = changes[2 * r + sign];
        if (!std::isfinite(dE)) continue;
        const double area = area0 * s * s;
        // Density in x: (N + 1) x from the coordinates and the ln A_p measure; grid in s: dx/ds.
        const double w = std::exp((n + 1) * x - dE + tau * (area - area0)) * 2 / s;
        exact_mean[r] += w * x, weight_sum[r] += w;
      }
  }
  SamplerSettings box_settings = settings;
  box_settings.vertex_moves_per_vertex = 0;
  box_settings.link_flips_per_vertex = 0;
  box_settings.protein_exchanges_per_vertex = 0;
  box_settings.box_moves = 4;
  box_settings.box_log_area_step = 2e-4;
  Sampler<Exec> boxed(exec, make_replica_batch(exec, start), box_settings);
  std::vector<std::vector<double>> x(2), plus(2), minus(2);
  for (int step = 0; step < 20000; ++step) {
    boxed.run(1);
    const auto box = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), boxed.batch().box_length);
    if (step % 5 != 4) continue;
    for (int r = 0; r < 2; ++r) x[r].push_back(std::log(box(r, 0) * box(r, 1) / area0));
    const std::vector<double> changes = boxed.test_area_energies(1e-5);
    for (int r = 0; r < 2; ++r) plus[r].push_back(changes[2 * r]), minus[r].push_back(changes[2 * r + 1]);
  }
  const char* path = std::getenv("MEMTUBE_VALIDATION_REPORT");
  std::ofstream report(path ? path : "validation_box_moves.md", std::ios::app);
  for (int r = 0; r < 2; ++r) {
    const Mean m = pooled_mean({x[r]});
    const double exact = exact_mean[r] / weight_sum[r];
    const TestAreaTension g = test_area_tension({plus[r]}, {minus[r]}, n, area0 * std::exp(m.value), 1e-5);
    report << std::setprecision(6) << "| frozen 1.35, replica " << r << " | tau " << tau << " | <x> "
           << m.value << " +- " << m.error << " | exact " << exact << " | sd " << std::sqrt(m.variance)
           << " | gamma " << g.gamma << " +- " << g.gamma_err << " | zero weight " << g.zero_weight_plus
           << " / " << g.zero_weight_minus << " |\n";
    EXPECT_LT(std::abs(m.value - exact), 4 * m.error + 1e-7) << r;
  }
}

// The buckled side: negative frame tension, A/A_p 1.019 on 20 x 20.
TEST(ValidateBoxMoves, TestAreaTensionHoldsItsAreaAtL130) { check_consistency(1.30); }
TEST(ValidateBoxMoves, TestAreaTensionHoldsItsAreaAtL135) { check_consistency(1.35); }
TEST(ValidateBoxMoves, TestAreaTensionHoldsItsAreaAtL140) { check_consistency(1.40); }
TEST(ValidateBoxMoves, TestAreaTensionHoldsItsAreaAtL160) { check_consistency(1.60); }

}  // namespace
}  // namespace memtube
