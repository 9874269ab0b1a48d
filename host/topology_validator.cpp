#include "memtube/topology_validator.hpp"

#include <algorithm>
#include <array>
#include <set>
#include <sstream>

namespace memtube {

namespace {

constexpr std::size_t kMaxReported = 20;

// Rotation of (a, b, c) that starts with its smallest index: same triangle, same orientation.
std::array<int, 3> canonical_triangle(int a, int b, int c) {
  if (a < b && a < c) return {a, b, c};
  if (b < a && b < c) return {b, c, a};
  return {c, a, b};
}

int position_in_ring(const std::vector<int>& ring, int vertex) {
  const auto it = std::find(ring.begin(), ring.end(), vertex);
  return it == ring.end() ? -1 : static_cast<int>(it - ring.begin());
}

}  // namespace

std::string TopologyReport::summary() const {
  std::ostringstream out;
  out << "V=" << vertices << " E=" << edges << " F=" << faces;
  if (ok()) {
    out << ": valid";
  } else {
    out << ": " << problems.size() << " problem(s)";
    for (const auto& p : problems) out << "\n  " << p;
  }
  return out.str();
}

TopologyReport validate_topology(const Mesh& mesh, const TopologyRules& rules) {
  TopologyReport report;
  auto problem = [&report](const std::string& text) {
    if (report.problems.size() < kMaxReported) report.problems.push_back(text);
  };
  const int n = mesh.vertex_count();
  report.vertices = n;
  if (static_cast<int>(mesh.rings.size()) != n) {
    problem("rings.size() != positions.size()");
    return report;
  }

  long degree_sum = 0;
  for (int v = 0; v < n; ++v) {
    const auto& ring = mesh.rings[v];
    const int degree = static_cast<int>(ring.size());
    degree_sum += degree;
    if (degree < rules.min_degree || degree > rules.max_degree) {
      problem("vertex " + std::to_string(v) + " has degree " + std::to_string(degree) + " outside [" +
              std::to_string(rules.min_degree) + ", " + std::to_string(rules.max_degree) + "]");
    }
    std::set<int> seen;
    for (const int u : ring) {
      if (u < 0 || u >= n || u == v) {
        problem("vertex " + std::to_string(v) + " has an invalid neighbour " + std::to_string(u));
      } else if (!seen.insert(u).second) {
        problem("vertex " + std::to_string(v) + " lists neighbour " + std::to_string(u) + " twice");
      }
    }
  }
  if (!report.ok()) return report;  // later checks index rings and would only repeat the problem

  for (int v = 0; v < n; ++v) {
    const auto& ring = mesh.rings[v];
    const int degree = static_cast<int>(ring.size());
    for (int k = 0; k < degree; ++k) {
      const int a = ring[k], b = ring[(k + 1) % degree];
      if (position_in_ring(mesh.rings[a], v) < 0) {
        problem("edge " + std::to_string(v) + "-" + std::to_string(a) + " is not in the ring of " +
                std::to_string(a));
        continue;
      }
      // Triangle (v, a, b) seen from a is (a, b, v): in ring(a), v must follow b.
      const auto& ring_a = mesh.rings[a];
      const int at_b = position_in_ring(ring_a, b);
      if (at_b < 0 || ring_a[(at_b + 1) % ring_a.size()] != v) {
        problem("triangle (" + std::to_string(v) + ", " + std::to_string(a) + ", " + std::to_string(b) +
                ") is missing or reversed in the ring of " + std::to_string(a));
      }
    }
  }

  std::set<std::array<int, 3>> triangles;
  for (int v = 0; v < n; ++v) {
    const auto& ring = mesh.rings[v];
    for (std::size_t k = 0; k < ring.size(); ++k) {
      triangles.insert(canonical_triangle(v, ring[k], ring[(k + 1) % ring.size()]));
    }
  }
  report.edges = static_cast<int>(degree_sum / 2);
  report.faces = static_cast<int>(triangles.size());
  if (degree_sum % 2 != 0) problem("odd degree sum: adjacency is not symmetric");
  if (3 * static_cast<long>(report.faces) != degree_sum) {
    problem("3F = " + std::to_string(3 * report.faces) + " != sum of degrees " + std::to_string(degree_sum) +
            ": some edge does not border exactly two triangles");
  }
  const int euler = report.vertices - report.edges + report.faces;
  if (euler != rules.euler_characteristic) {
    problem("V - E + F = " + std::to_string(euler) + ", expected " +
            std::to_string(rules.euler_characteristic));
  }

  if (rules.check_tethers) {
    for (int v = 0; v < n; ++v) {
      for (const int u : mesh.rings[v]) {
        if (u < v) continue;
        const auto d = minimum_image_difference(mesh.box, mesh.positions[u], mesh.positions[v]);
        const Real length_sq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        if (!(length_sq > rules.min_tether_sq && length_sq < rules.max_tether_sq)) {
          std::ostringstream text;
          text << "tether " << v << "-" << u << " has l^2 = " << length_sq << " outside ("
               << rules.min_tether_sq << ", " << rules.max_tether_sq << ")";
          problem(text.str());
        }
      }
    }
  }
  return report;
}

}  // namespace memtube
