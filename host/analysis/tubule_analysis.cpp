#include "memtube/tubule_analysis.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>

namespace memtube {

namespace {

int find_root(std::vector<int>& parent, int v) {
  while (parent[v] != v) {
    parent[v] = parent[parent[v]];
    v = parent[v];
  }
  return v;
}

}  // namespace

TubeCensus count_tubes(const Mesh& mesh, const std::vector<double>& mean_curvature,
                       const std::vector<int>& protein_vertices, double cut, int min_size) {
  const int n = mesh.vertex_count();
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  for (int v = 0; v < n; ++v) {
    if (mean_curvature[v] < cut) continue;
    for (int u : mesh.rings[v]) {
      if (mean_curvature[u] < cut) continue;
      const int a = find_root(parent, v), b = find_root(parent, u);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  }
  std::vector<int> size(n, 0);
  for (int v = 0; v < n; ++v)
    if (mean_curvature[v] >= cut) ++size[find_root(parent, v)];
  TubeCensus census;
  census.cluster_of.assign(n, -1);
  std::vector<int> index(n, -1);
  int total_vertices = 0;
  for (int v = 0; v < n; ++v) {
    if (mean_curvature[v] < cut) continue;
    const int root = find_root(parent, v);
    if (size[root] < min_size) continue;
    if (index[root] < 0) index[root] = census.tubes++;
    census.cluster_of[v] = index[root];
    ++total_vertices;
  }
  int inside = 0;
  for (int v : protein_vertices) {
    if (census.cluster_of[v] >= 0) {
      ++inside;
    } else {
      ++census.proteins_outside;
    }
  }
  if (census.tubes > 0) {
    census.vertices_per_tube = static_cast<double>(total_vertices) / census.tubes;
    census.proteins_per_tube = static_cast<double>(inside) / census.tubes;
  }
  return census;
}

std::vector<char> tubule_mask(const Mesh& mesh, const TubeCensus& census, double band_width, int iterations,
                              int margin_rings) {
  const int n = mesh.vertex_count();
  std::vector<char> removed(n, 0);
  if (census.tubes == 0) return removed;
  for (int v = 0; v < n; ++v) removed[v] = census.cluster_of[v] >= 0;
  const std::vector<char> core = removed;
  for (int iteration = 0; iteration < iterations; ++iteration) {
    // The planar band from the vertices not removed so far.
    double mean = 0, square = 0;
    int planar = 0;
    for (int v = 0; v < n; ++v)
      if (!removed[v]) {
        mean += mesh.positions[v][2];
        ++planar;
      }
    if (planar < 2) break;
    mean /= planar;
    for (int v = 0; v < n; ++v)
      if (!removed[v]) square += (mesh.positions[v][2] - mean) * (mesh.positions[v][2] - mean);
    const double limit = band_width * std::sqrt(square / (planar - 1));
    // Which side of the plane each tube stands on (mean height of its core).
    std::vector<double> side(census.tubes, 0.0);
    for (int v = 0; v < n; ++v)
      if (census.cluster_of[v] >= 0) side[census.cluster_of[v]] += mesh.positions[v][2] - mean;
    // Grow every core from scratch through edges while the height stays beyond the band.
    std::vector<int> owner(census.cluster_of), frontier;
    for (int v = 0; v < n; ++v)
      if (core[v]) frontier.push_back(v);
    while (!frontier.empty()) {
      const int v = frontier.back();
      frontier.pop_back();
      const double sign = side[owner[v]] >= 0 ? 1.0 : -1.0;
      for (int u : mesh.rings[v]) {
        if (owner[u] >= 0) continue;
        if ((mesh.positions[u][2] - mean) * sign > limit) {
          owner[u] = owner[v];
          frontier.push_back(u);
        }
      }
    }
    for (int v = 0; v < n; ++v) removed[v] = owner[v] >= 0;
  }
  // The foot of the neck inside the band is still part of the tubule's shape: a margin of
  // `margin_rings` edge rings around what was grown.
  for (int ring = 0; ring < margin_rings; ++ring) {
    std::vector<char> grown = removed;
    for (int v = 0; v < n; ++v)
      if (removed[v])
        for (int u : mesh.rings[v]) grown[u] = 1;
    removed.swap(grown);
  }
  return removed;
}

double micelle_total(double n_1, double zeta, double n_ppt, double n_star) {
  const double m = zeta * n_ppt;
  return n_1 * (1.0 + std::pow(2.0 * n_1 / n_star, m - 1.0));
}

double micelle_free_fields(double n_p, double zeta, double n_ppt, double n_star) {
  double low = 0, high = n_p;
  for (int i = 0; i < 200 && high - low > 1e-12 * std::max(1.0, n_p); ++i) {
    const double mid = 0.5 * (low + high);
    (micelle_total(mid, zeta, n_ppt, n_star) < n_p ? low : high) = mid;
  }
  return 0.5 * (low + high);
}

MicelleFit fit_micelle_model(const std::vector<double>& n_p, const std::vector<double>& n_1,
                             const std::vector<double>& n_ppt) {
  MicelleFit fit;
  const int count = static_cast<int>(n_p.size());
  if (count < 3 || n_1.size() != n_p.size() || n_ppt.size() != n_p.size()) return fit;
  // Points without tubes carry no n_ppt; they follow n_1 = n_P whatever the parameters, so the
  // model uses the mean measured n_ppt there.
  double mean_ppt = 0;
  int with_tubes = 0;
  for (double v : n_ppt)
    if (v > 0) {
      mean_ppt += v;
      ++with_tubes;
    }
  if (with_tubes == 0) return fit;
  mean_ppt /= with_tubes;
  auto residuals = [&](double zeta, double n_star) {
    Eigen::VectorXd r(count);
    for (int i = 0; i < count; ++i) {
      const double ppt = n_ppt[i] > 0 ? n_ppt[i] : mean_ppt;
      r(i) = micelle_free_fields(n_p[i], zeta, ppt, n_star) - n_1[i];
    }
    return r;
  };
  // Coarse grid, then Gauss-Newton with step halving on (zeta, n_P*).
  const double max_np = *std::max_element(n_p.begin(), n_p.end());
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector2d x(1, 1);
  for (double zeta = 0.5; zeta <= 40; zeta *= 1.15)
    for (double n_star = 0.5; n_star <= 4 * max_np; n_star *= 1.1) {
      const double cost = residuals(zeta, n_star).squaredNorm();
      if (cost < best) {
        best = cost;
        x = {zeta, n_star};
      }
    }
  Eigen::MatrixXd jacobian(count, 2);
  auto jacobian_at = [&](const Eigen::Vector2d& p) {
    const Eigen::VectorXd r0 = residuals(p(0), p(1));
    for (int k = 0; k < 2; ++k) {
      Eigen::Vector2d q = p;
      const double h = 1e-6 * std::max(1.0, std::abs(p(k)));
      q(k) += h;
      jacobian.col(k) = (residuals(q(0), q(1)) - r0) / h;
    }
    return r0;
  };
  for (int iteration = 0; iteration < 100; ++iteration) {
    const Eigen::VectorXd r = jacobian_at(x);
    const Eigen::Matrix2d normal = jacobian.transpose() * jacobian + 1e-9 * Eigen::Matrix2d::Identity();
    const Eigen::Vector2d step = normal.ldlt().solve(-jacobian.transpose() * r);
    double scale = 1;
    bool improved = false;
    for (int halving = 0; halving < 30; ++halving, scale *= 0.5) {
      const Eigen::Vector2d trial = x + scale * step;
      if (trial(0) <= 0 || trial(1) <= 0) continue;
      const double cost = residuals(trial(0), trial(1)).squaredNorm();
      if (cost < best) {
        best = cost;
        x = trial;
        improved = true;
        break;
      }
    }
    if (!improved || (scale * step).norm() < 1e-10 * x.norm()) break;
  }
  const Eigen::VectorXd r = jacobian_at(x);
  fit.zeta = x(0);
  fit.n_star = x(1);
  fit.rms = std::sqrt(best / count);
  fit.converged = std::isfinite(best);
  if (count > 2) {
    const double variance = best / (count - 2);
    const Eigen::Matrix2d normal = jacobian.transpose() * jacobian;
    if (std::abs(normal.determinant()) > 0) {
      const Eigen::Matrix2d covariance = variance * normal.inverse();
      fit.zeta_err = std::sqrt(std::max(0.0, covariance(0, 0)));
      fit.n_star_err = std::sqrt(std::max(0.0, covariance(1, 1)));
    }
  }
  fit.m = fit.zeta * mean_ppt;
  fit.m_err = fit.zeta_err * mean_ppt;
  (void)r;
  return fit;
}

}  // namespace memtube
