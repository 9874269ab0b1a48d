#include "memtube/spectrum_fit.hpp"

#include <fftw3.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <limits>
#include <stdexcept>
#include <unsupported/Eigen/NonLinearOptimization>

namespace memtube {

namespace {

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / v.size();
}

double standard_error(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = mean_of(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / (v.size() - 1) / v.size());
}

// Weighted least squares A x = b; rows with weight 0 are ignored.
TensionFit solve_fit(const std::string& method, const Eigen::MatrixXd& a, const Eigen::VectorXd& b,
                     const Eigen::VectorXd& weight, double q_max) {
  TensionFit fit;
  fit.method = method;
  fit.q_max = q_max;
  fit.bins = static_cast<int>(a.rows());
  if (a.rows() < 3) return fit;
  const Eigen::MatrixXd w = weight.asDiagonal();
  const Eigen::Matrix2d normal = a.transpose() * w * a;
  if (!(std::abs(normal.determinant()) > 0)) return fit;
  const Eigen::Matrix2d inverse = normal.inverse();
  const Eigen::Vector2d x = inverse * (a.transpose() * w * b);
  const Eigen::VectorXd r = a * x - b;
  const double chi2 = r.dot(w * r);
  fit.reduced_chi2 = chi2 / (a.rows() - 2);
  const double scale = std::max(1.0, fit.reduced_chi2);
  fit.kappa = x(0);
  fit.sigma = x(1);
  fit.kappa_err = std::sqrt(inverse(0, 0) * scale);
  fit.sigma_err = std::sqrt(inverse(1, 1) * scale);
  fit.ok = std::isfinite(fit.kappa) && std::isfinite(fit.sigma);
  return fit;
}

// A fit that does not describe the data is kept in the tables but marked (never used further).
TensionFit flagged(TensionFit fit) {
  if (fit.bins < 3) {
    fit.flag = "too few bins";
  } else if (!fit.ok) {
    if (fit.flag.empty()) fit.flag = "no solution";
  } else if (!(fit.kappa > 0)) {
    fit.flag = "kappa <= 0";
  } else if (fit.reduced_chi2 > kMaxReducedChi2) {
    fit.flag = "chi2_r > 5";
  }
  fit.ok = fit.ok && fit.flag.empty();
  return fit;
}

std::vector<const SpectrumBin*> usable(const std::vector<SpectrumBin>& bins, double q_max) {
  std::vector<const SpectrumBin*> out;
  for (const auto& b : bins)
    if (b.q <= q_max && b.hh > 0 && b.modes > 0) out.push_back(&b);
  return out;
}

// Relative errors of the bins' S_hh for the weights. For Gaussian modes the relative error of a
// bin scales as 1/sqrt(modes); the bins' own error estimates (a few replicas) are noisy, and
// weights that follow that noise bias the fit, so the weights use the pooled constant
// c = mean(rel_err sqrt(modes)). The fit errors come out of the reduced chi^2 scaling.
std::vector<double> pooled_relative_errors(const std::vector<const SpectrumBin*>& bins) {
  double c = 0;
  int n = 0;
  for (const auto* b : bins)
    if (b->hh_err > 0) {
      c += b->hh_err / b->hh * std::sqrt(double(b->modes));
      ++n;
    }
  c = n > 0 ? c / n : 0.1;
  std::vector<double> out;
  for (const auto* b : bins) out.push_back(c / std::sqrt(double(b->modes)));
  return out;
}

}  // namespace

std::vector<SpectrumBin> bin_spectrum(const std::vector<SpectrumAccumulator>& replicas, double bin_width,
                                      double q_max) {
  if (replicas.empty() || !(bin_width > 0)) return {};
  const auto& q = replicas.front().q;
  for (const auto& r : replicas)
    if (r.q.size() != q.size()) throw std::invalid_argument("replicas of a point differ in their modes");
  const int bin_count = static_cast<int>(std::ceil(q_max / bin_width));
  std::vector<SpectrumBin> bins;
  for (int k = 0; k < bin_count; ++k) {
    std::vector<std::size_t> modes;
    for (std::size_t i = 0; i < q.size(); ++i)
      if (q[i].q >= k * bin_width && q[i].q < (k + 1) * bin_width && q[i].q <= q_max) modes.push_back(i);
    if (modes.empty()) continue;
    SpectrumBin bin;
    bin.modes = static_cast<int>(modes.size());
    for (std::size_t i : modes) bin.q += q[i].q / modes.size();
    std::vector<double> hh, h_h0, h0h0, per_mode;
    bin.mode_hh.assign(modes.size(), 0.0);
    bin.mode_h_h0 = bin.mode_h0h0 = bin.mode_hh;
    for (std::size_t i : modes) bin.mode_q.push_back(q[i].q);
    for (const auto& r : replicas) {
      if (r.frames == 0) continue;
      double a = 0, b = 0, c = 0;
      for (std::size_t m = 0; m < modes.size(); ++m) {
        const std::size_t i = modes[m];
        a += r.hh[i] / r.frames;
        b += r.h_h0[i] / r.frames;
        c += r.h0h0[i] / r.frames;
        per_mode.push_back(r.hh[i] / r.frames);
        bin.mode_hh[m] += r.hh[i] / r.frames;
        bin.mode_h_h0[m] += r.h_h0[i] / r.frames;
        bin.mode_h0h0[m] += r.h0h0[i] / r.frames;
      }
      hh.push_back(a / modes.size());
      h_h0.push_back(b / modes.size());
      h0h0.push_back(c / modes.size());
    }
    if (hh.empty()) continue;
    bin.replicas = static_cast<int>(hh.size());
    for (std::size_t m = 0; m < modes.size(); ++m) {
      bin.mode_hh[m] /= bin.replicas;
      bin.mode_h_h0[m] /= bin.replicas;
      bin.mode_h0h0[m] /= bin.replicas;
    }
    bin.hh = mean_of(hh);
    bin.h_h0 = mean_of(h_h0);
    bin.h0h0 = mean_of(h0h0);
    bin.hh_err = hh.size() > 1 ? standard_error(hh) : standard_error(per_mode);
    bins.push_back(bin);
  }
  return bins;
}

// One weighted row (a0, a1 | b, relative error of b) per usable bin, then the fit.
template <class Row>
TensionFit fit_rows(const std::string& method, const std::vector<SpectrumBin>& bins, double q_max,
                    Row&& row) {
  const auto use = usable(bins, q_max);
  const auto relative = pooled_relative_errors(use);
  Eigen::MatrixXd a(use.size(), 2);
  Eigen::VectorXd b(use.size()), w(use.size());
  for (std::size_t i = 0; i < use.size(); ++i) {
    double error = 0;
    row(*use[i], relative[i], a(i, 0), a(i, 1), b(i), error);
    w(i) = 1.0 / (error * error);
  }
  return flagged(solve_fit(method, a, b, w, q_max));
}

TensionFit fit_simple(const std::vector<SpectrumBin>& bins, double projected_area, double q_max) {
  // 1 / (A_p S) = kappa q^4 + sigma q^2; var(1/S) / (1/S)^2 = var(S) / S^2.
  return fit_rows(
      "simple", bins, q_max,
      [&](const SpectrumBin& s, double relative, double& a0, double& a1, double& b, double& error) {
        const double q2 = s.q * s.q;
        a0 = q2 * q2;
        a1 = q2;
        b = 1.0 / (projected_area * s.hh);
        error = relative * b;
      });
}

TensionFit fit_paper(const std::vector<SpectrumBin>& bins, double projected_area, double q_max) {
  // A_p {kappa [q^4 S - 2 q^2 X + S0] + sigma q^2 S} = 1; the left side scales with S.
  return fit_rows(
      "paper", bins, q_max,
      [&](const SpectrumBin& s, double relative, double& a0, double& a1, double& b, double& error) {
        const double q2 = s.q * s.q;
        a0 = projected_area * (q2 * q2 * s.hh - 2 * q2 * s.h_h0 + s.h0h0);
        a1 = projected_area * q2 * s.hh;
        b = 1.0;
        error = relative;
      });
}

namespace {

// Residuals of the exact relation, f_i = A_p [P S - 2 k q^2 X + k^2 q^4 S0 / P] - 1 with
// P = k q^4 + s q^2 (= A_p P <|h - c h0|^2> - 1), divided by the bin's relative error.
struct ExactRelation {
  using Scalar = double;
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };

  std::vector<const SpectrumBin*> bins;
  std::vector<double> relative;
  double area = 0;

  int inputs() const { return 2; }
  int values() const { return static_cast<int>(bins.size()); }

  // P <= 0 (a negative tension beyond the smallest mode) has no Gaussian spectrum.
  static constexpr double kWall = 1e6;

  // Calls visit(q, S, X, S0, weight) for each mode of bin b (the bin itself without modes).
  template <class Visit>
  static void for_each_mode(const SpectrumBin& b, Visit&& visit) {
    if (b.mode_q.empty()) return visit(b.q, b.hh, b.h_h0, b.h0h0, 1.0);
    for (std::size_t m = 0; m < b.mode_q.size(); ++m)
      visit(b.mode_q[m], b.mode_hh[m], b.mode_h_h0[m], b.mode_h0h0[m], 1.0 / b.mode_q.size());
  }

  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& f) const {
    const double k = x(0), s = x(1);
    for (std::size_t i = 0; i < bins.size(); ++i) {
      double mean = 0;
      bool wall = false;
      for_each_mode(*bins[i], [&](double q, double hh, double h_h0, double h0h0, double weight) {
        const double q2 = q * q, p = k * q2 * q2 + s * q2;
        if (!(p > 0)) wall = true;
        mean += weight * (p * hh - 2 * k * q2 * h_h0 + k * k * q2 * q2 * h0h0 / p);
      });
      f(i) = wall ? kWall : (area * mean - 1) / relative[i];
    }
    return 0;
  }
  int df(const Eigen::VectorXd& x, Eigen::MatrixXd& j) const {
    const double k = x(0), s = x(1);
    for (std::size_t i = 0; i < bins.size(); ++i) {
      double dk = 0, ds = 0;
      for_each_mode(*bins[i], [&](double q, double hh, double h_h0, double h0h0, double weight) {
        const double q2 = q * q, q4 = q2 * q2, p = k * q4 + s * q2;
        if (!(p > 0)) return;
        const double tail = k * k * q4 * h0h0 / (p * p);
        dk += weight * (q4 * hh - 2 * q2 * h_h0 + 2 * k * q4 * h0h0 / p - tail * q4);
        ds += weight * (q2 * hh - tail * q2);
      });
      j(i, 0) = area * dk / relative[i];
      j(i, 1) = area * ds / relative[i];
    }
    return 0;
  }
};

}  // namespace

TensionFit fit_exact(const std::vector<SpectrumBin>& bins, double projected_area, double q_max) {
  TensionFit fit;
  fit.method = "exact";
  fit.q_max = q_max;
  ExactRelation relation;
  relation.bins = usable(bins, q_max);
  relation.relative = pooled_relative_errors(relation.bins);
  relation.area = projected_area;
  fit.bins = relation.values();
  if (fit.bins < 3) return flagged(fit);
  // Starts: the linear fits and a grid over (kappa, sigma); the lowest converged chi^2 wins. The
  // chi^2 surface has more than one minimum with fields (tests/test_analysis.cpp: from (20, 0)
  // alone the minimiser can settle 0.6 % off in kappa and 2 % in sigma on exact model data).
  std::vector<Eigen::Vector2d> starts;
  for (double kappa : {2.0, 5.0, 10.0, 20.0, 40.0, 80.0})
    for (double sigma : {-0.1, 0.0, 0.1, 0.3, 1.0, 3.0}) starts.push_back({kappa, sigma});
  for (const TensionFit& f :
       {fit_paper(bins, projected_area, q_max), fit_simple(bins, projected_area, q_max)})
    if (std::isfinite(f.kappa) && f.kappa > 0 && std::isfinite(f.sigma)) starts.push_back({f.kappa, f.sigma});
  double best = std::numeric_limits<double>::infinity();
  Eigen::VectorXd solution;
  for (const auto& start : starts) {
    Eigen::VectorXd x = start;
    Eigen::LevenbergMarquardt<ExactRelation> solver(relation);
    // The valley is narrow and curved: Eigen's default tolerances (1.5e-8) stop short of it.
    solver.parameters.ftol = solver.parameters.xtol = 1e-15;
    solver.parameters.maxfev = 5000;
    const auto status = solver.minimize(x);
    if (status == Eigen::LevenbergMarquardtSpace::ImproperInputParameters) continue;
    Eigen::VectorXd f(fit.bins);
    relation(x, f);
    // Gauss-Newton steps with backtracking finish the minimisation.
    Eigen::MatrixXd jacobian(fit.bins, 2);
    for (int polish = 0; polish < 50; ++polish) {
      relation.df(x, jacobian);
      const Eigen::Vector2d step = (jacobian.transpose() * jacobian).ldlt().solve(jacobian.transpose() * f);
      if (!step.allFinite()) break;
      bool improved = false;
      for (double scale = 1; scale > 1e-6; scale *= 0.5) {
        Eigen::VectorXd trial = x - scale * step, trial_f(fit.bins);
        relation(trial, trial_f);
        if (trial_f.squaredNorm() < f.squaredNorm()) {
          x = trial;
          f = trial_f;
          improved = true;
          break;
        }
      }
      if (!improved) break;
    }
    const double chi2 = f.squaredNorm();
    if (std::isfinite(chi2) && chi2 < best && f.maxCoeff() < ExactRelation::kWall) {
      best = chi2;
      solution = x;
    }
  }
  if (solution.size() != 2) {
    fit.flag = "no convergence";
    return flagged(fit);
  }
  Eigen::MatrixXd j(fit.bins, 2);
  relation.df(solution, j);
  const Eigen::Matrix2d normal = j.transpose() * j;
  if (!(std::abs(normal.determinant()) > 0)) {
    fit.flag = "singular";
    return flagged(fit);
  }
  const Eigen::Matrix2d covariance = normal.inverse();
  fit.kappa = solution(0);
  fit.sigma = solution(1);
  fit.reduced_chi2 = best / (fit.bins - 2);
  const double scale = std::max(1.0, fit.reduced_chi2);
  fit.kappa_err = std::sqrt(covariance(0, 0) * scale);
  fit.sigma_err = std::sqrt(covariance(1, 1) * scale);
  fit.ok = std::isfinite(fit.kappa) && std::isfinite(fit.sigma) && std::isfinite(fit.kappa_err);
  return flagged(fit);
}

std::vector<TensionFit> fits_against_q_max(const std::vector<SpectrumBin>& bins, double projected_area,
                                           const std::vector<double>& q_max_values) {
  std::vector<TensionFit> out;
  for (double q_max : q_max_values) {
    out.push_back(fit_simple(bins, projected_area, q_max));
    out.push_back(fit_exact(bins, projected_area, q_max));
    out.push_back(fit_paper(bins, projected_area, q_max));
  }
  return out;
}

std::vector<double> grid_heights(const Mesh& mesh, int grid_x, int grid_y) {
  if (!mesh.box.periodic[0] || !mesh.box.periodic[1])
    throw std::invalid_argument("grid heights need a periodic box");
  const double lx = mesh.box.length[0], ly = mesh.box.length[1];
  const double dx = lx / grid_x, dy = ly / grid_y;
  double mean = 0;
  for (const auto& p : mesh.positions) mean += p[2];
  mean /= mesh.vertex_count();
  std::vector<double> heights(static_cast<std::size_t>(grid_x) * grid_y, 0.0);
  std::vector<char> filled(heights.size(), 0);
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const auto& ring = mesh.rings[v];
    for (std::size_t k = 0; k < ring.size(); ++k) {
      const int a = ring[k], b = ring[(k + 1) % ring.size()];
      if (!(v < a && v < b)) continue;  // each triangle once
      const auto& o = mesh.positions[v];
      const auto pa = minimum_image_difference(mesh.box, mesh.positions[a], o);
      const auto pb = minimum_image_difference(mesh.box, mesh.positions[b], o);
      const double x[3] = {o[0], o[0] + pa[0], o[0] + pb[0]}, y[3] = {o[1], o[1] + pa[1], o[1] + pb[1]};
      const double z[3] = {o[2] - mean, o[2] + pa[2] - mean, o[2] + pb[2] - mean};
      const double det = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
      if (std::abs(det) < 1e-14) continue;
      const int i0 = static_cast<int>(std::floor(std::min({x[0], x[1], x[2]}) / dx)) - 1;
      const int i1 = static_cast<int>(std::ceil(std::max({x[0], x[1], x[2]}) / dx)) + 1;
      const int j0 = static_cast<int>(std::floor(std::min({y[0], y[1], y[2]}) / dy)) - 1;
      const int j1 = static_cast<int>(std::ceil(std::max({y[0], y[1], y[2]}) / dy)) + 1;
      for (int j = j0; j <= j1; ++j) {
        for (int i = i0; i <= i1; ++i) {
          const double gx = i * dx, gy = j * dy;
          const double l1 = ((gx - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (gy - y[0])) / det;
          const double l2 = ((x[1] - x[0]) * (gy - y[0]) - (gx - x[0]) * (y[1] - y[0])) / det;
          const double l0 = 1 - l1 - l2;
          constexpr double tolerance = -1e-12;
          if (l0 < tolerance || l1 < tolerance || l2 < tolerance) continue;
          const int wi = ((i % grid_x) + grid_x) % grid_x, wj = ((j % grid_y) + grid_y) % grid_y;
          const std::size_t g = static_cast<std::size_t>(wj) * grid_x + wi;
          if (filled[g]) continue;  // a point on a shared edge: the first triangle decides
          heights[g] = l0 * z[0] + l1 * z[1] + l2 * z[2];
          filled[g] = 1;
        }
      }
    }
  }
  for (char f : filled)
    if (!f) throw std::runtime_error("grid_heights: a grid point lies under no triangle (overhangs?)");
  return heights;
}

std::vector<double> grid_power(const std::vector<double>& heights, int grid_x, int grid_y,
                               const std::vector<WaveVector>& q) {
  // Row-major (y, x) real input; r2c output has grid_x / 2 + 1 columns along x.
  const int columns = grid_x / 2 + 1;
  std::vector<double> input(heights);
  fftw_complex* output = fftw_alloc_complex(static_cast<std::size_t>(grid_y) * columns);
  fftw_plan plan = fftw_plan_dft_r2c_2d(grid_y, grid_x, input.data(), output, FFTW_ESTIMATE);
  fftw_execute(plan);
  const double norm = 1.0 / (static_cast<double>(grid_x) * grid_y);
  std::vector<double> power;
  for (const auto& w : q) {
    if (std::abs(w.n) > grid_x / 2 || std::abs(w.m) > grid_y / 2) {
      fftw_destroy_plan(plan);
      fftw_free(output);
      throw std::invalid_argument("grid_power: mode beyond the grid's Nyquist limit");
    }
    // h(n, m) with n < 0 is the conjugate of h(-n, -m).
    int n = w.n, m = w.m;
    if (n < 0) {
      n = -n;
      m = -m;
    }
    const std::size_t index = static_cast<std::size_t>((m % grid_y + grid_y) % grid_y) * columns + n;
    const std::complex<double> h(output[index][0] * norm, output[index][1] * norm);
    power.push_back(std::norm(h));
  }
  fftw_destroy_plan(plan);
  fftw_free(output);
  return power;
}

std::vector<double> grid_power_direct(const std::vector<double>& heights, int grid_x, int grid_y,
                                      const std::vector<WaveVector>& q) {
  std::vector<double> power;
  for (const auto& w : q) {
    std::complex<double> h = 0;
    for (int j = 0; j < grid_y; ++j)
      for (int i = 0; i < grid_x; ++i) {
        const double phase =
            2 * kPi * (static_cast<double>(w.n) * i / grid_x + static_cast<double>(w.m) * j / grid_y);
        h += heights[static_cast<std::size_t>(j) * grid_x + i] * std::polar(1.0, -phase);
      }
    power.push_back(std::norm(h / static_cast<double>(grid_x * grid_y)));
  }
  return power;
}

}  // namespace memtube
