// Physics validation (label `validate`, not part of CI: about 12 minutes on 2 cores).
// 30 x 30 membrane, kappa = 20, no proteins, for several link lengths in one batch: the excess
// area A/A_p against l, and the undulation spectrum A_p <|h_q|^2> kappa q^4 with fits of kappa
// and sigma. The link length fixes the projected area, so it decides the frame tension: the
// tensionless membrane (sigma ~ 0) is the one at l = 1.35 (a first run found the spectrum flat
// there and rising towards small q, negative tension, at l = 1.3), and kappa is checked there.
// Writes a Markdown report to $MEMTUBE_VALIDATION_REPORT (default validation_membrane.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "memtube/geometry.hpp"
#include "memtube/lattice.hpp"
#include "memtube/sampler.hpp"
#include "memtube/spectrum_fit.hpp"
#include "memtube/undulation_spectrum.hpp"

namespace memtube {
namespace {

using Exec = Kokkos::DefaultExecutionSpace;

TEST(Validate, TensionlessSpectrumAndExcessArea) {
  const std::vector<Real> link_lengths = {1.25, 1.3, 1.35, 1.35, 1.4, 1.5, 1.6};
  const long equilibration = std::getenv("MEMTUBE_VALIDATE_EQUILIBRATION")
                                 ? std::atol(std::getenv("MEMTUBE_VALIDATE_EQUILIBRATION"))
                                 : 20000;
  const long production = std::getenv("MEMTUBE_VALIDATE_PRODUCTION")
                              ? std::atol(std::getenv("MEMTUBE_VALIDATE_PRODUCTION"))
                              : 100000;
  const long interval = 100;
  std::vector<ReplicaSetup> setups;
  for (std::size_t r = 0; r < link_lengths.size(); ++r) {
    LatticeSpec spec;
    spec.link_length = link_lengths[r];
    spec.z_noise = 0.05;
    spec.seed = 100 + r;
    ReplicaSetup s{build_hexagonal_lattice(spec), MembraneParameters{}, {}};
    s.parameters.kappa = 20;
    s.parameters.link_length = spec.link_length;
    setups.push_back(s);
  }
  const Exec exec;
  SamplerSettings settings;
  settings.seed = 20261212;
  Sampler<Exec> sampler(exec, make_replica_batch(exec, setups), settings);
  sampler.tune_vertex_step(equilibration / 2);
  sampler.run(equilibration / 2);
  sampler.reset_statistics();

  const int R = static_cast<int>(setups.size());
  std::vector<SpectrumAccumulator> spectra;
  for (int r = 0; r < R; ++r) spectra.emplace_back(setups[r].mesh.box, 1.0);
  std::vector<double> area_sum(R, 0), area_sq_sum(R, 0);
  long frames = 0;
  for (long done = 0; done < production; done += interval) {
    sampler.run(interval);
    const HostGeometry g = download_geometry(exec, sampler.batch());
    for (int r = 0; r < R; ++r) {
      spectra[r].add(download_mesh(exec, sampler.batch(), r), {});
      double area = 0;
      for (int v = 0; v < g.vertex_count; ++v) area += g.vertex_area[r * g.vertex_count + v];
      area_sum[r] += area;
      area_sq_sum[r] += area * area;
    }
    ++frames;
  }
  const MoveStatistics stats = sampler.statistics();

  std::ostringstream report;
  report << std::fixed << std::setprecision(4);
  report << "Backend " << Exec::name() << ", " << R
         << " replicas of 30 x 30 (N = 900), kappa = 20, sigma_bare = 0, "
         << "no proteins; " << equilibration << " equilibration steps (half of them tuning delta), "
         << production << " production steps, frames every " << interval << " steps (" << frames
         << " frames).\n\n";
  report << "| l | A/A_p | sd(A/A_p) | vertex acc. | flip acc. | delta |\n|---|---|---|---|---|---|\n";
  const auto deltas = sampler.vertex_steps();
  for (int r = 0; r < R; ++r) {
    const double ap = projected_area(LatticeSpec{30, 30, link_lengths[r], 0, 0});
    const double mean = area_sum[r] / frames,
                 sd = std::sqrt(std::max(0.0, area_sq_sum[r] / frames - mean * mean));
    report << "| " << link_lengths[r] << " | " << mean / ap << " | " << sd / ap << " | "
           << stats.acceptance(r, vertex_attempts) << " | " << stats.acceptance(r, flip_attempts) << " | "
           << deltas[r] << " |\n";
  }
  // Spectrum in |q| bins of width 0.1: A_p <|h_q|^2> kappa q^4 (1 for a tensionless membrane).
  report << "\nA_p <|h_q|^2> kappa q^4 by |q| bin (mean over the modes of the bin):\n\n| q bin |";
  for (int r = 0; r < R; ++r) report << " l = " << link_lengths[r] << " |";
  report << "\n|---|";
  for (int r = 0; r < R; ++r) report << "---|";
  report << "\n";
  std::vector<double> small_q_ratio(R, 0.0);
  std::vector<int> small_q_modes(R, 0);
  for (double lo = 0.1; lo < 1.0 - 1e-9; lo += 0.1) {
    report << "| " << std::setprecision(1) << lo << "-" << lo + 0.1 << std::setprecision(3) << " |";
    for (int r = 0; r < R; ++r) {
      const auto& s = spectra[r];
      const double ap = setups[r].mesh.box.length[0] * setups[r].mesh.box.length[1];
      double sum = 0;
      int modes = 0;
      for (std::size_t i = 0; i < s.q.size(); ++i) {
        if (s.q[i].q < lo || s.q[i].q >= lo + 0.1) continue;
        const double ratio = ap * s.mean_hh(i) * 20.0 * std::pow(s.q[i].q, 4);
        sum += ratio;
        ++modes;
        if (s.q[i].q >= 0.3 && s.q[i].q < 0.7) {
          small_q_ratio[r] += ratio;
          ++small_q_modes[r];
        }
      }
      report << " " << (modes ? sum / modes : 0.0) << " |";
    }
    report << "\n";
  }
  report << "\nMean over 0.3 <= q < 0.7:";
  for (int r = 0; r < R; ++r)
    report << " l = " << link_lengths[r] << ": " << small_q_ratio[r] / small_q_modes[r] << ";";
  report << "\n";
  // Fits of kappa and sigma (simple relation, |q| bins of 0.05 up to q_max = 0.7).
  report << "\nFits 1 / (A_p <|h_q|^2>) = kappa q^4 + sigma q^2 over q <= 0.7 (bins of 0.05):\n\n"
         << "| l | kappa | sigma | reduced chi^2 |\n|---|---|---|---|\n";
  std::vector<TensionFit> fits;
  for (int r = 0; r < R; ++r) {
    const double ap = setups[r].mesh.box.length[0] * setups[r].mesh.box.length[1];
    const auto bins = bin_spectrum({spectra[r]}, 0.05, 1.0);
    fits.push_back(fit_simple(bins, ap, 0.7));
    report << "| " << link_lengths[r] << " | " << fits[r].kappa << " +- " << fits[r].kappa_err << " | "
           << fits[r].sigma << " +- " << fits[r].sigma_err << " | " << fits[r].reduced_chi2 << " |\n";
  }
  std::cout << report.str();
  const char* path = std::getenv("MEMTUBE_VALIDATION_REPORT");
  std::ofstream(path ? path : "validation_membrane.md") << report.str();

  for (int r = 2; r <= 3; ++r) {  // the two tensionless l = 1.35 replicas
    EXPECT_NEAR(small_q_ratio[r] / small_q_modes[r], 1.0, 0.15)
        << "kappa recovery at l = 1.35, replica " << r;
  }
  // Stretching the frame raises the tension and lowers the excess area (l >= 1.3: no buckling).
  for (int r = 2; r < R; ++r) {
    EXPECT_GT(fits[r].sigma, fits[r - 1].sigma - 2 * std::hypot(fits[r].sigma_err, fits[r - 1].sigma_err))
        << "sigma against l at l = " << link_lengths[r];
    const double excess = area_sum[r] / frames / projected_area(LatticeSpec{30, 30, link_lengths[r], 0, 0});
    const double before =
        area_sum[r - 1] / frames / projected_area(LatticeSpec{30, 30, link_lengths[r - 1], 0, 0});
    EXPECT_LT(excess, before + 0.002) << "A/A_p against l at l = " << link_lengths[r];
  }
  EXPECT_LT(fits[1].sigma, 0.0) << "l = 1.3 is under compression";
  EXPECT_GT(fits[6].sigma, 0.0) << "l = 1.6 is under tension";
  for (int r = 0; r < R; ++r)
    EXPECT_GT(area_sum[r] / frames, projected_area(LatticeSpec{30, 30, link_lengths[r], 0, 0}));
}

}  // namespace
}  // namespace memtube
