#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <complex>
#include <random>

#include "memtube/curvature_modes.hpp"
#include "memtube/lattice.hpp"
#include "memtube/replica_estimate.hpp"
#include "memtube/results_file.hpp"
#include "memtube/spectrum_fit.hpp"
#include "memtube/test_area_tension.hpp"
#include "memtube/transition_analysis.hpp"
#include "memtube/tubule_analysis.hpp"

namespace memtube {
namespace {

// Spectra of replicas whose modes are drawn from the Gaussian theory:
// h_q complex normal with <|h_q|^2> = 1 / (A_p (kappa q^4 + sigma q^2)).
std::vector<SpectrumAccumulator> gaussian_spectra(const Box& box, double kappa, double sigma, int replicas,
                                                  int frames, unsigned seed) {
  std::mt19937_64 engine(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double area = box.length[0] * box.length[1];
  std::vector<SpectrumAccumulator> out;
  for (int r = 0; r < replicas; ++r) {
    SpectrumAccumulator s(box, 1.0);
    for (int f = 0; f < frames; ++f) {
      for (std::size_t i = 0; i < s.q.size(); ++i) {
        const double q2 = s.q[i].q * s.q[i].q;
        const double variance = 1.0 / (area * (kappa * q2 * q2 + sigma * q2));
        const double re = normal(engine) * std::sqrt(variance / 2),
                     im = normal(engine) * std::sqrt(variance / 2);
        s.hh[i] += re * re + im * im;
      }
      ++s.frames;
    }
    out.push_back(s);
  }
  return out;
}

TEST(SpectrumFit, RecoversKappaAndSigmaOfTheGaussianTheory) {
  LatticeSpec spec;  // 30 x 30, l = 1.3
  const Mesh mesh = build_hexagonal_lattice(spec);
  const double area = mesh.box.length[0] * mesh.box.length[1];
  for (unsigned seed : {1u, 2u, 3u, 4u, 5u, 6u}) {
    const auto spectra = gaussian_spectra(mesh.box, 20.0, 0.5, 4, 200, seed);
    const auto bins = bin_spectrum(spectra, 0.02, 1.0);
    ASSERT_GE(bins.size(), 5u);
    const TensionFit simple = fit_simple(bins, area, 1.0);
    ASSERT_TRUE(simple.ok);
    EXPECT_NEAR(simple.kappa, 20.0, 3 * simple.kappa_err) << "seed " << seed;
    EXPECT_NEAR(simple.sigma, 0.5, 3 * simple.sigma_err) << "seed " << seed;
    EXPECT_LT(simple.kappa_err, 2.0);  // the test can fail: errors are of a useful size
    // Without fields the paper's and the exact relation are the simple one.
    for (const TensionFit& field : {fit_paper(bins, area, 1.0), fit_exact(bins, area, 1.0)}) {
      ASSERT_TRUE(field.ok) << field.method << " " << field.flag;
      EXPECT_NEAR(field.kappa, 20.0, 3 * field.kappa_err) << field.method;
      EXPECT_NEAR(field.sigma, 0.5, 3 * field.sigma_err) << field.method;
    }
  }
}

TEST(SpectrumFit, TheFieldRelationRemovesTheSpontaneousCurvatureTerms) {
  // Exact averages of a membrane coupled to a field: S_hh from the relation with given X, S_00.
  LatticeSpec spec;
  const Mesh mesh = build_hexagonal_lattice(spec);
  const double area = mesh.box.length[0] * mesh.box.length[1], kappa = 15.0, sigma = 1.2;
  SpectrumAccumulator s(mesh.box, 1.0);
  s.frames = 1;
  for (std::size_t i = 0; i < s.q.size(); ++i) {
    const double q2 = s.q[i].q * s.q[i].q;
    s.h0h0[i] = 2e-4;
    s.h_h0[i] = 1e-3 / (1 + q2);
    s.hh[i] = (1.0 / area - kappa * (s.h0h0[i] - 2 * q2 * s.h_h0[i])) / (kappa * q2 * q2 + sigma * q2);
  }
  const auto bins = bin_spectrum({s}, 0.02, 1.0);
  const TensionFit field = fit_paper(bins, area, 1.0);
  // Exact up to the binning (modes of one bin differ slightly in |q|).
  EXPECT_NEAR(field.kappa, kappa, 1e-3 * kappa);
  EXPECT_NEAR(field.sigma, sigma, 1e-3 * sigma);
  const TensionFit simple = fit_simple(bins, area, 1.0);
  EXPECT_GT(std::abs(simple.kappa - kappa), 0.5);  // the simple relation is biased here
}

// A membrane coupled to n_fields Gaussian fields (C0, eps^2) at uniformly random positions, drawn
// from the linear theory: h0_q the continuum transform of the fields, h_q = c h0_q + d_q with
// c = kappa / (kappa q^2 + sigma) (the energy minimum) and d_q complex normal of variance
// 1 / (A_p (kappa q^4 + sigma q^2)).
std::vector<SpectrumAccumulator> field_spectra(const Box& box, double kappa, double sigma, int n_fields,
                                               int replicas, int frames, unsigned seed) {
  constexpr double c0 = 0.8, epsilon2 = 6.3;
  std::mt19937_64 engine(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double area = box.length[0] * box.length[1];
  std::vector<SpectrumAccumulator> out;
  for (int r = 0; r < replicas; ++r) {
    SpectrumAccumulator s(box, 1.0);
    for (int f = 0; f < frames; ++f) {
      std::vector<std::array<double, 2>> centres(n_fields);
      for (auto& c : centres) c = {uniform(engine) * box.length[0], uniform(engine) * box.length[1]};
      for (std::size_t i = 0; i < s.q.size(); ++i) {
        const WaveVector& w = s.q[i];
        const double q2 = w.q * w.q;
        std::complex<double> h0 = 0;
        for (const auto& c : centres)
          h0 += std::polar(c0 * 2 * kPi * epsilon2 * std::exp(-0.5 * q2 * epsilon2) / area,
                           -(w.qx * c[0] + w.qy * c[1]));
        const double variance = 1.0 / (area * (kappa * q2 * q2 + sigma * q2));
        const std::complex<double> h =
            kappa / (kappa * q2 + sigma) * h0 +
            std::complex<double>(normal(engine), normal(engine)) * std::sqrt(variance / 2);
        s.hh[i] += std::norm(h);
        s.h_h0[i] += (h * std::conj(h0)).real();
        s.h0h0[i] += std::norm(h0);
      }
      ++s.frames;
    }
    out.push_back(s);
  }
  return out;
}

// With fields at nonzero tension the paper's Eq. 9 is off by A_p kappa sigma S_00 / (kappa q^2 +
// sigma) (docs/analysis.md): the exact conditional relation recovers (kappa, sigma), the paper's
// relation only at sigma = 0.
TEST(SpectrumFit, TheExactRelationRecoversKappaAndSigmaWithFields) {
  LatticeSpec spec;  // 30 x 30, l = 1.3
  const Mesh mesh = build_hexagonal_lattice(spec);
  const double area = mesh.box.length[0] * mesh.box.length[1], kappa = 20.0;
  for (double sigma : {0.0, 0.3, 1.0}) {
    const auto spectra = field_spectra(mesh.box, kappa, sigma, 14, 4, 200, 11);
    const auto bins = bin_spectrum(spectra, 0.02, 1.0);
    const TensionFit exact = fit_exact(bins, area, 1.0);
    ASSERT_TRUE(exact.ok) << "sigma " << sigma << ": " << exact.flag;
    EXPECT_NEAR(exact.kappa, kappa, 3 * exact.kappa_err) << "sigma " << sigma;
    EXPECT_NEAR(exact.sigma, sigma, 3 * exact.sigma_err) << "sigma " << sigma;
    EXPECT_LT(exact.kappa_err, 2.0);
    EXPECT_LT(exact.sigma_err, 0.2);
    EXPECT_LT(exact.reduced_chi2, 2.0);
    const TensionFit paper = fit_paper(bins, area, 1.0);
    if (sigma == 0.0) {
      ASSERT_TRUE(paper.ok) << paper.flag;
      EXPECT_NEAR(paper.kappa, kappa, 3 * paper.kappa_err);
    }
    if (sigma == 0.3) {
      // Why the method changed: the paper's relation misses kappa by far more than its error
      // (or is rejected outright).
      EXPECT_TRUE(!paper.ok || std::abs(paper.kappa - kappa) > 5 * paper.kappa_err)
          << "paper kappa " << paper.kappa << " +- " << paper.kappa_err;
    }
  }
}

// Exact averages of the conditional Gaussian model (no noise): S_00 of 14 fields, X = c S_00,
// S = c^2 S_00 + 1 / (A_p P). The exact relation must return (kappa, sigma) to round-off with
// narrow and wide bins alike: it is nonlinear in q, so a fit on bin averages at the bin's mean q
// misses (kappa 18.4 at width 0.05), and the minimiser must go to the bottom of a narrow valley.
TEST(SpectrumFit, TheExactRelationIsExactOnModelAveragesForAnyBinWidth) {
  LatticeSpec spec;
  const Mesh mesh = build_hexagonal_lattice(spec);
  const double area = mesh.box.length[0] * mesh.box.length[1], kappa = 20.0;
  for (double sigma : {0.3, 1.0}) {
    SpectrumAccumulator s(mesh.box, 1.0);
    s.frames = 1;
    for (std::size_t i = 0; i < s.q.size(); ++i) {
      const double q2 = s.q[i].q * s.q[i].q, c = kappa / (kappa * q2 + sigma);
      const double amplitude = 0.8 * 2 * kPi * 6.3 * std::exp(-0.5 * q2 * 6.3) / area;
      s.h0h0[i] = 14 * amplitude * amplitude;
      s.h_h0[i] = c * s.h0h0[i];
      s.hh[i] = c * c * s.h0h0[i] + 1.0 / (area * (kappa * q2 * q2 + sigma * q2));
    }
    for (double width : {0.02, 0.05}) {
      const TensionFit fit = fit_exact(bin_spectrum({s}, width, 1.0), area, 1.0);
      ASSERT_TRUE(fit.ok) << fit.flag;
      EXPECT_NEAR(fit.kappa, kappa, 1e-6 * kappa) << "sigma " << sigma << ", width " << width;
      EXPECT_NEAR(fit.sigma, sigma, 1e-6) << "sigma " << sigma << ", width " << width;
    }
  }
}

TEST(SpectrumFit, FitsWithoutMeaningAreFlagged) {
  LatticeSpec spec;
  const Mesh mesh = build_hexagonal_lattice(spec);
  const double area = mesh.box.length[0] * mesh.box.length[1];
  auto spectra = gaussian_spectra(mesh.box, 20.0, 0.5, 4, 200, 3);
  // A spectrum that grows with q (no membrane): kappa <= 0 or no fit, never ok.
  for (auto& s : spectra)
    for (std::size_t i = 0; i < s.q.size(); ++i) s.hh[i] = s.frames * 1e-3 * (1 + s.q[i].q);
  const auto bins = bin_spectrum(spectra, 0.02, 1.0);
  for (const TensionFit& f : fits_against_q_max(bins, area, {0.5, 1.0})) {
    EXPECT_FALSE(f.ok) << f.method << " " << f.q_max;
    EXPECT_FALSE(f.flag.empty());
  }
  // Too few bins.
  EXPECT_EQ(fit_exact(bins, area, 0.2).flag, "too few bins");
}

TEST(GridSpectrum, FftwEqualsTheDirectSum) {
  const int gx = 30, gy = 26;
  std::mt19937_64 engine(5);
  std::uniform_real_distribution<double> uniform(-1, 1);
  std::vector<double> heights(gx * gy);
  for (double& h : heights) h = uniform(engine);
  Box box;
  box.length = {39.0, 33.77};
  box.periodic = {true, true};
  const auto q = wave_vectors(box, 2.0);
  const auto fast = grid_power(heights, gx, gy, q), slow = grid_power_direct(heights, gx, gy, q);
  ASSERT_EQ(fast.size(), q.size());
  for (std::size_t i = 0; i < q.size(); ++i) EXPECT_NEAR(fast[i], slow[i], 1e-14 + 1e-10 * slow[i]) << i;
}

TEST(GridSpectrum, InterpolatedHeightsRecoverASingleMode) {
  LatticeSpec spec;
  Mesh mesh = build_hexagonal_lattice(spec);
  const double qx = 2 * kPi * 2 / mesh.box.length[0], qy = 2 * kPi / mesh.box.length[1], a = 0.3;
  for (auto& p : mesh.positions) p[2] = a * std::cos(qx * p[0] + qy * p[1]);
  const auto heights = grid_heights(mesh, 30, 26);
  const auto q = wave_vectors(mesh.box, 1.0);
  const auto power = grid_power(heights, 30, 26, q);
  for (std::size_t i = 0; i < q.size(); ++i) {
    if (q[i].n == 2 && q[i].m == 1) {
      EXPECT_NEAR(power[i], a * a / 4, 0.03 * a * a / 4);  // |h_q|^2 = (a/2)^2, linear interpolation
    } else {
      EXPECT_LT(power[i], 1e-3 * a * a / 4);
    }
  }
}

// Frames of a Gaussian membrane (kappa, sigma; modes up to q = 1.5) on the 30 x 30 lattice with
// three tubules at random places: height kTubeHeight over a cap of radius kCap (H = 1 there, the
// H >= 0.5 cluster) and a neck z = kTubeHeight exp(-(d - kCap)^2 / (2 kNeck^2)) around it (H = 0:
// outside the cluster). Each frame goes to `whole` unmasked, to `cores` with the H clusters removed and to
// `necks` with tubule_mask.
constexpr double kCap = 1.3, kNeck = 1.0, kTubeHeight = 5.0;
void tubule_frames(double kappa, double sigma, int frames, unsigned seed, SpectrumAccumulator& whole,
                   SpectrumAccumulator& cores, SpectrumAccumulator& necks) {
  LatticeSpec spec;
  Mesh mesh = build_hexagonal_lattice(spec);
  const double lx = mesh.box.length[0], ly = mesh.box.length[1], area = lx * ly;
  const auto modes = wave_vectors(mesh.box, 1.5);
  std::mt19937_64 engine(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const int n = mesh.vertex_count();
  for (int f = 0; f < frames; ++f) {
    std::vector<double> z(n, 0.0), h(n, 0.0);
    for (const WaveVector& w : modes) {
      const double q2 = w.q * w.q, sd = std::sqrt(0.5 / (area * (kappa * q2 * q2 + sigma * q2)));
      const std::complex<double> c(normal(engine) * sd, normal(engine) * sd);
      for (int v = 0; v < n; ++v)
        z[v] += 2 * (c * std::polar(1.0, w.qx * mesh.positions[v][0] + w.qy * mesh.positions[v][1])).real();
    }
    for (int t = 0; t < 3; ++t) {
      const double cx = uniform(engine) * lx, cy = uniform(engine) * ly;
      for (int v = 0; v < n; ++v) {
        double dx = std::abs(mesh.positions[v][0] - cx), dy = std::abs(mesh.positions[v][1] - cy);
        dx = std::min(dx, lx - dx);
        dy = std::min(dy, ly - dy);
        const double d = std::hypot(dx, dy);
        if (d <= kCap) {
          z[v] += kTubeHeight;
          h[v] = 1.0;
        } else {
          z[v] += kTubeHeight * std::exp(-(d - kCap) * (d - kCap) / (2 * kNeck * kNeck));
        }
      }
    }
    for (int v = 0; v < n; ++v) mesh.positions[v][2] = z[v];
    const TubeCensus census = count_tubes(mesh, h, {}, 0.5, 3);
    std::vector<char> core_mask(n);
    for (int v = 0; v < n; ++v) core_mask[v] = census.cluster_of[v] >= 0;
    whole.add(mesh, {});
    cores.add_planar(mesh, core_mask, {});
    necks.add_planar(mesh, tubule_mask(mesh, census), {});
  }
}

// [S] fits only the planar regions; the H >= 0.5 clusters alone leave the tubules' necks in.
TEST(Tubules, RemovingTubulesWithTheirNecksRecoversThePlanarTension) {
  LatticeSpec spec;
  const Mesh mesh = build_hexagonal_lattice(spec);
  const double area = mesh.box.length[0] * mesh.box.length[1], kappa = 20.0, sigma = 0.3;
  std::vector<SpectrumAccumulator> whole, cores, necks;
  for (unsigned r = 0; r < 4; ++r) {
    whole.emplace_back(mesh.box, 1.0);
    cores.emplace_back(mesh.box, 1.0);
    necks.emplace_back(mesh.box, 1.0);
    tubule_frames(kappa, sigma, 60, 100 + r, whole.back(), cores.back(), necks.back());
  }
  const TensionFit planar = fit_exact(bin_spectrum(necks, 0.05, 1.0), area, 0.7);
  ASSERT_TRUE(planar.ok) << planar.flag;
  EXPECT_NEAR(planar.kappa, kappa, 3 * planar.kappa_err);
  EXPECT_NEAR(planar.sigma, sigma, 3 * planar.sigma_err);
  EXPECT_LT(planar.kappa_err, 0.2 * kappa);  // a useful error bar
  for (const auto* spectra : {&whole, &cores}) {
    const TensionFit biased = fit_exact(bin_spectrum(*spectra, 0.05, 1.0), area, 0.7);
    const bool recovers = biased.ok && std::abs(biased.kappa - kappa) < 3 * biased.kappa_err &&
                          std::abs(biased.sigma - sigma) < 3 * biased.sigma_err;
    EXPECT_FALSE(recovers) << (spectra == &whole ? "whole" : "cores") << ": kappa " << biased.kappa << " +- "
                           << biased.kappa_err << ", sigma " << biased.sigma << " +- " << biased.sigma_err;
  }
}

TEST(Tubules, ClustersFollowEdgesAcrossThePeriodicBoundary) {
  LatticeSpec spec;
  spec.nx = 10;
  spec.ny = 10;
  const Mesh mesh = build_hexagonal_lattice(spec);
  std::vector<double> h(100, 0.0);
  // Cluster A: a row segment across the x boundary (vertices 8, 9 and 0, 1 of row 0).
  for (int v : {8, 9, 0, 1}) h[v] = 0.9;
  // Cluster B: three vertices in the middle of row 5.
  for (int v : {54, 55, 56}) h[v] = 0.6;
  // Too small to count: two vertices of row 8.
  for (int v : {84, 85}) h[v] = 0.7;
  const TubeCensus c = count_tubes(mesh, h, {0, 55, 56, 84, 30}, 0.5, 3);
  EXPECT_EQ(c.tubes, 2);
  EXPECT_DOUBLE_EQ(c.vertices_per_tube, 3.5);
  EXPECT_DOUBLE_EQ(c.proteins_per_tube, 1.5);  // one field in A, two in B
  EXPECT_EQ(c.proteins_outside, 2);            // on the small cluster and on flat vertex 30
  EXPECT_EQ(c.cluster_of[9], c.cluster_of[0]);
  EXPECT_NE(c.cluster_of[0], c.cluster_of[55]);
  EXPECT_EQ(c.cluster_of[84], -1);
  // Raising the cut below 0.6 removes cluster B.
  EXPECT_EQ(count_tubes(mesh, h, {}, 0.65, 3).tubes, 1);
}

TEST(Transition, PaperCriterionAndDropOnASyntheticCurve) {
  std::vector<ChemicalPotentialPoint> curve;
  for (int n = 0; n <= 20; n += 2) {
    ChemicalPotentialPoint p;
    p.n_p = n;
    p.mu_ex = n < 12 ? 50 + 3 * n : 40;  // rises, then drops at 12
    p.mu_ex_err = 2;
    p.mu_p = p.mu_ex + (n < 12 ? 0 : 30);
    p.mu_t = n < 10 ? INFINITY : (n < 12 ? 60 : p.mu_ex - 30 - (n - 12));  // split 60 + (n - 12)
    p.mu_p_err = p.mu_t_err = 1;
    curve.push_back(p);
  }
  std::swap(curve[1], curve[7]);  // order does not matter
  const Transition t = find_transition(curve);
  EXPECT_EQ(t.n_p_crit, 12);  // mu_p - mu_t = 60 > mu_ex = 40 first at 12
  EXPECT_EQ(t.n_p_crit_resolution, 2);
  EXPECT_DOUBLE_EQ(t.mu_max, 50 + 3 * 10);
  EXPECT_DOUBLE_EQ(t.dmu_pt_at_crit, 60);
  EXPECT_NEAR(t.dmu_pt_at_crit_err, std::sqrt(2.0), 1e-12);
  // Table I's <mu_p - mu_t>: the mean over n_P > n_P^crit (62, 64, 66, 68), not the value at it.
  EXPECT_DOUBLE_EQ(t.dmu_pt_after, 65);
  EXPECT_NEAR(t.dmu_pt_after_sd, std::sqrt(20.0 / 3.0), 1e-12);
  EXPECT_EQ(t.dmu_pt_after_points, 4);
  EXPECT_EQ(t.n_p_drop, 12);
  // No tubular insertions anywhere: no transition.
  for (auto& p : curve) p.mu_t = INFINITY;
  EXPECT_EQ(find_transition(curve).n_p_crit, -1);
}

TEST(TestAreaTension, KnownFreeEnergyChanges) {
  const int n = 900;
  const double area = 1317.0, epsilon = 1e-3, s = 0.4;
  // A frozen flat membrane of tension s: dE = s A ((1 +- eps)^2 - 1) in every sample.
  const std::vector<std::vector<double>> plus(
      2, std::vector<double>(50, s * area * (2 * epsilon + epsilon * epsilon))),
      minus(2, std::vector<double>(50, s * area * (-2 * epsilon + epsilon * epsilon)));
  const TestAreaTension flat = test_area_tension(plus, minus, n, area, epsilon);
  EXPECT_NEAR(flat.energy, s, 1e-9);
  const double jacobian = -2.0 * n * (std::log1p(epsilon) - std::log1p(-epsilon)) / (4 * epsilon * area);
  EXPECT_NEAR(flat.gamma, s + jacobian, 1e-9);
  EXPECT_NEAR(jacobian, -n / area, 1e-6);  // -N / A_p to first order
  EXPECT_EQ(flat.samples, 100);
  // Gaussian dE(+-) = +-m + noise of variance v(+-): -ln <exp(-dE)> = +-m - v(+-) / 2 over the
  // samples with weight; half the shrinks have none, a contact term 2 [ln(1/2) - ln 1] / 2dA.
  std::mt19937_64 engine(9);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double m = 0.8, sd = 0.5, sd_minus = 1.0;
  std::vector<std::vector<double>> gp(4), gm(4);
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 5000; ++k) {
      gp[r].push_back(m + sd * normal(engine));
      gm[r].push_back(k % 2 ? INFINITY : -m + sd_minus * normal(engine));
    }
  const TestAreaTension g = test_area_tension(gp, gm, n, area, epsilon);
  const double expected_energy = (2 * m + (sd_minus * sd_minus - sd * sd) / 2) / (4 * epsilon * area);
  EXPECT_NEAR(g.energy, expected_energy, 3 * g.energy_err);
  EXPECT_GT(g.energy_err, 0);
  EXPECT_LT(g.energy_err, 0.05 * std::abs(expected_energy));
  EXPECT_NEAR(g.zero_weight_minus, 0.5, 1e-12);
  EXPECT_NEAR(g.contact, -2 * std::log(2.0) / (4 * epsilon * area), 1e-9);
  // The naive estimate, the mean dE of the samples with weight, is no free energy: it misses
  // the unequal variances.
  double naive_plus = 0, naive_minus = 0;
  int finite_minus = 0;
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 5000; ++k) {
      naive_plus += gp[r][k] / 20000;
      if (std::isfinite(gm[r][k])) {
        naive_minus += gm[r][k];
        ++finite_minus;
      }
    }
  const double naive_energy = (naive_plus - naive_minus / finite_minus) / (4 * epsilon * area);
  EXPECT_GT(std::abs(naive_energy - expected_energy), 5 * g.energy_err);
  EXPECT_NEAR(g.gamma - g.energy - g.contact, jacobian, 1e-12);
}

// The hard-constraint (contact) term against an exact answer. M independent in-plane bonds of
// length b = u sqrt(A_p), u uniform where 1 < b^2 < 3 (no energy): Z(A_p) = A_p^N (A_p^(-1/2))^M
// up to a constant, so gamma = -dlnZ/dA_p = -N / A_p + M / (2 A_p). Growing the frame by 1 + eps
// breaks the bonds within eps of sqrt 3, shrinking those within eps of 1: a one-sided average
// over A_p's states counts M / (4 A_p), half the contact term, and must be told apart.
TEST(TestAreaTension, TheContactTermOfTwoSidedTethersIsExact) {
  const int n = 100, bonds = 50;
  const double area = 100, epsilon = 1e-4, root3 = std::sqrt(3.0);
  std::mt19937_64 engine(2026);
  std::uniform_real_distribution<double> length(1.0, root3);  // b itself: uniform in b too
  std::vector<std::vector<double>> plus(2), minus(2);
  for (int r = 0; r < 2; ++r)
    for (int k = 0; k < 200000; ++k) {
      bool grown = true, shrunk = true;
      for (int j = 0; j < bonds; ++j) {
        const double b = length(engine);
        grown = grown && b * (1 + epsilon) < root3;
        shrunk = shrunk && b * (1 - epsilon) > 1;
      }
      plus[r].push_back(grown ? 0.0 : INFINITY);
      minus[r].push_back(shrunk ? 0.0 : INFINITY);
    }
  const TestAreaTension g = test_area_tension(plus, minus, n, area, epsilon);
  const double exact = -n / area + bonds / (2 * area), one_sided = -n / area + bonds / (4 * area);
  EXPECT_NEAR(g.gamma, exact, 4 * g.gamma_err) << "contact " << g.contact << " +- " << g.contact_err;
  EXPECT_GT(std::abs(one_sided - exact), 8 * g.gamma_err) << "the test cannot tell the two apart";
  EXPECT_NEAR(g.energy, 0, 1e-12);
  // Each side breaks bonds linearly in epsilon: M eps sqrt3 / (sqrt3 - 1) and M eps / (sqrt3 - 1).
  EXPECT_NEAR(g.zero_weight_plus, 1 - std::exp(-bonds * epsilon * root3 / (root3 - 1)), 0.001);
}

// Replicas of Widom insertions with dH ~ N(m, s^2): exactly -ln <exp(-dH)> = m - s^2 / 2, blocks
// of 100 insertions.
std::vector<WidomRecord> gaussian_widom(double m, double s, int replicas, int insertions, unsigned seed) {
  const WidomSettings settings;
  std::mt19937_64 engine(seed);
  std::normal_distribution<double> normal(m, s);
  std::vector<WidomRecord> out;
  for (int r = 0; r < replicas; ++r) {
    WidomRecord record{WidomAccumulator(settings), {}, WidomAccumulator(settings)};
    for (int i = 0; i < insertions; ++i) {
      const double dh = normal(engine);
      record.total.add(settings, dh, 0.0, false);
      record.current_block.add(settings, dh, 0.0, false);
      if ((i + 1) % 100 == 0) {
        record.blocks.push_back(record.current_block);
        record.current_block = WidomAccumulator(settings);
      }
    }
    out.push_back(record);
  }
  return out;
}

TEST(PooledWidom, PoolingBeatsTheMeanOfReplicasAndFlagsLowEss) {
  // Broad weights (s = 4): a few insertions carry each replica; the mean of the per-replica
  // -ln<w> is biased upward (Jensen), the pooled log-sum-exp much less, and both are flagged.
  const double m = 40, broad = 4.0, exact_broad = m - broad * broad / 2;
  const auto wide = gaussian_widom(m, broad, 16, 200, 5);
  std::vector<const WidomRecord*> pointers;
  double mean_of_replicas = 0;
  for (const auto& r : wide) {
    pointers.push_back(&r);
    mean_of_replicas += summarize_widom(r, WidomKind::overall).mu / wide.size();
  }
  const PooledWidom pooled = pool_widom(pointers, WidomKind::overall);
  EXPECT_EQ(pooled.insertions, 3200);
  EXPECT_EQ(pooled.replicas, 16);
  EXPECT_GT(mean_of_replicas - exact_broad, 1.0);  // the naive estimate fails by > 1 kT
  EXPECT_GT(mean_of_replicas - pooled.mu, 0.2);    // pooling removes part of that bias
  EXPECT_LT(std::abs(pooled.mu - exact_broad), mean_of_replicas - exact_broad);
  EXPECT_LT(pooled.effective_sample_size, kMinConvergedWidomEss);
  EXPECT_FALSE(pooled.converged);
  // Narrow weights (s = 0.5): converged, and the pooled value within its bootstrap error.
  const double narrow = 0.5, exact_narrow = m - narrow * narrow / 2;
  const auto tight = gaussian_widom(m, narrow, 4, 2000, 6);
  std::vector<const WidomRecord*> tight_pointers;
  for (const auto& r : tight) tight_pointers.push_back(&r);
  const PooledWidom good = pool_widom(tight_pointers, WidomKind::overall);
  EXPECT_TRUE(good.converged);
  EXPECT_GT(good.effective_sample_size, 1000);
  EXPECT_GT(good.bootstrap_error, 0);
  EXPECT_NEAR(good.mu, exact_narrow, 3 * good.bootstrap_error);
  // Both errors against the exact one: independent lognormal weights give Var(mu) = (e^{s^2} - 1) / N
  // for N = 8000 pooled insertions. The bootstrap over 80 blocks scatters by about 8 % (within 30 %:
  // ~4 sd); the spread of 4 replicas over sqrt(4) follows sqrt(chi^2_3 / 3), whose 0.5 % and 99.5 %
  // points are 0.155 and 2.07.
  const double exact_error = std::sqrt((std::exp(narrow * narrow) - 1) / 8000);
  EXPECT_NEAR(good.bootstrap_error, exact_error, 0.3 * exact_error);
  EXPECT_GT(good.replica_spread / 2, 0.155 * exact_error);
  EXPECT_LT(good.replica_spread / 2, 2.07 * exact_error);
  EXPECT_DOUBLE_EQ(good.error(), good.replica_spread);
}

TEST(ReplicaEstimate, OneFiniteReplicaKeepsItsOwnError) {
  // mu_t of two replicas, only the first with tubular sites: its value and its own error.
  const Estimate t = over_replicas({40.0, INFINITY}, std::vector<double>{2.0, 9.0});
  EXPECT_DOUBLE_EQ(t.mean, 40.0);
  EXPECT_DOUBLE_EQ(t.error, 2.0);
  EXPECT_EQ(t.replicas, 1);
  const Estimate both = over_replicas({40.0, 44.0, INFINITY}, std::vector<double>{2.0, 9.0, 1.0});
  EXPECT_DOUBLE_EQ(both.mean, 42.0);
  EXPECT_NEAR(both.error, std::sqrt(8.0), 1e-12);  // standard deviation over the two finite
  EXPECT_EQ(both.replicas, 2);
  const Estimate none = over_replicas({INFINITY, INFINITY}, std::vector<double>{1.0, 1.0});
  EXPECT_TRUE(std::isinf(none.mean));
  EXPECT_EQ(none.replicas, 0);
}

TEST(Micelle, FitRecoversTheModelParameters) {
  const double zeta = 8.0, n_star = 14.0, n_ppt = 4.0;
  std::vector<double> n_p, n_1, ppt;
  for (int n = 2; n <= 30; n += 2) {
    n_p.push_back(n);
    n_1.push_back(micelle_free_fields(n, zeta, n_ppt, n_star));
    ppt.push_back(n_ppt);
  }
  EXPECT_NEAR(micelle_total(n_1[5], zeta, n_ppt, n_star), n_p[5], 1e-9);
  const MicelleFit fit = fit_micelle_model(n_p, n_1, ppt);
  ASSERT_TRUE(fit.converged);
  EXPECT_NEAR(fit.zeta, zeta, 1e-3 * zeta);
  EXPECT_NEAR(fit.n_star, n_star, 1e-3 * n_star);
  EXPECT_LT(fit.rms, 1e-6);
  EXPECT_NEAR(fit.m, zeta * n_ppt, 1e-3 * zeta * n_ppt);  // only M = zeta n_ppt is determined
  EXPECT_NEAR(fit.m_err, fit.zeta_err * n_ppt, 1e-12);
}

TEST(CurvatureModes, BimodalOnlyWithASeparatedSecondPeak) {
  std::vector<double> edges, one, two;
  for (int b = 0; b <= 100; ++b) edges.push_back(-1.0 + 0.025 * b);
  for (int b = 0; b < 100; ++b) {
    const double h = 0.5 * (edges[b] + edges[b + 1]);
    one.push_back(std::exp(-h * h / (2 * 0.1 * 0.1)));
    two.push_back(one.back() + 0.05 * std::exp(-(h - 0.8) * (h - 0.8) / (2 * 0.08 * 0.08)));
  }
  const CurvatureModes flat = find_curvature_modes(edges, one);
  EXPECT_FALSE(flat.bimodal);
  EXPECT_NEAR(flat.main_mode, 0.0, 0.03);
  const CurvatureModes tubes = find_curvature_modes(edges, two);
  EXPECT_TRUE(tubes.bimodal);
  EXPECT_NEAR(tubes.second_mode, 0.8, 0.05);
  EXPECT_GT(tubes.cut, 0.3);
  EXPECT_LT(tubes.cut, 0.7);
}

}  // namespace
}  // namespace memtube
