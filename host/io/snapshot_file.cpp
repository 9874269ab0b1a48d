#include "memtube/snapshot_file.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "hdf5_io.hpp"
#include "memtube/topology_validator.hpp"
#include "results_layout.hpp"

namespace memtube {

using hdf5::Location;

std::vector<std::array<int, 3>> mesh_triangles(const Mesh& mesh) {
  std::vector<std::array<int, 3>> out;
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const auto& ring = mesh.rings[v];
    for (std::size_t k = 0; k < ring.size(); ++k) {
      const int a = ring[k], b = ring[(k + 1) % ring.size()];
      if (v < a && v < b) out.push_back({v, a, b});
    }
  }
  return out;
}

std::uint64_t write_snapshot_file(const std::string& path, const SnapshotFrame& frame) {
  const hsize_t R = frame.meshes.size();
  if (R == 0) throw std::invalid_argument("snapshot without replicas");
  const hsize_t N = frame.meshes.front().vertex_count();
  std::size_t max_proteins = 0;
  for (const auto& p : frame.proteins) max_proteins = std::max(max_proteins, p.size());
  return hdf5::write_atomically(path, [&](const Location& file) {
    file.set_attribute("format", std::string("memtube-snapshot"));
    file.set_attribute("step", frame.step);
    std::vector<double> positions, box, mean, field;
    std::vector<int> neighbors, proteins;
    for (hsize_t r = 0; r < R; ++r) {
      const Mesh& mesh = frame.meshes[r];
      if (static_cast<hsize_t>(mesh.vertex_count()) != N)
        throw std::invalid_argument("replicas differ in size");
      for (const auto& p : mesh.positions) positions.insert(positions.end(), p.begin(), p.end());
      for (const auto& ring : mesh.rings)
        for (int k = 0; k < kMaxDegree; ++k)
          neighbors.push_back(k < static_cast<int>(ring.size()) ? ring[k] : -1);
      box.push_back(mesh.box.length[0]);
      box.push_back(mesh.box.length[1]);
      for (std::size_t p = 0; p < max_proteins; ++p)
        proteins.push_back(p < frame.proteins[r].size() ? frame.proteins[r][p] : -1);
      mean.insert(mean.end(), frame.mean_curvature[r].begin(), frame.mean_curvature[r].end());
      field.insert(field.end(), frame.spontaneous_curvature[r].begin(), frame.spontaneous_curvature[r].end());
    }
    file.write("positions", positions, {R, N, 3});
    file.write("neighbors", neighbors, {R, N, hsize_t(kMaxDegree)});
    file.write("box_length", box, {R, 2});
    file.write("protein_vertex", proteins, {R, hsize_t(max_proteins)});
    file.write("mean_curvature", mean, {R, N});
    file.write("spontaneous_curvature", field, {R, N});

    // Display copy for ParaView: three points per triangle, unwrapped around its first corner.
    const Location display = file.create_group("display");
    std::vector<int> corners;
    hsize_t triangle_count = 0;
    for (hsize_t r = 0; r < R; ++r) {
      const Mesh& mesh = frame.meshes[r];
      const auto triangles = mesh_triangles(mesh);
      if (r == 0) {
        triangle_count = triangles.size();
        for (hsize_t i = 0; i < 3 * triangle_count; ++i) corners.push_back(static_cast<int>(i));
        display.write("triangles", corners, {triangle_count, 3});
      } else if (triangles.size() != triangle_count) {
        throw std::invalid_argument("replicas differ in triangle count");
      }
      std::vector<char> hosts(N, 0);
      for (int v : frame.proteins[r]) hosts[v] = 1;
      std::vector<double> points, h, h0;
      std::vector<int> has_field;
      for (const auto& t : triangles) {
        const auto& origin = mesh.positions[t[0]];
        for (int c = 0; c < 3; ++c) {
          const auto d = minimum_image_difference(mesh.box, mesh.positions[t[c]], origin);
          for (int a = 0; a < 3; ++a) points.push_back(origin[a] + d[a]);
          h.push_back(frame.mean_curvature[r][t[c]]);
          h0.push_back(frame.spontaneous_curvature[r][t[c]]);
          has_field.push_back(hosts[t[c]]);
        }
      }
      const Location g = display.create_group("replica_" + std::to_string(r));
      g.write("points", points, {3 * triangle_count, 3});
      g.write("mean_curvature", h);
      g.write("spontaneous_curvature", h0);
      g.write("field", has_field);
    }
  });
}

std::uint64_t snapshot_file_hash(const std::string& path) { return hdf5::file_hash(path); }

SnapshotFrame read_snapshot_file(const std::string& path) {
  const Location file = Location::open_file(path);
  if (file.string_attribute("format") != "memtube-snapshot")
    throw std::runtime_error(path + " is not a snapshot");
  // Every dataset's type, shape and values as declared, then each replica's mesh as a valid
  // membrane and its fields on distinct vertices, before anything is indexed.
  LayoutSymbols symbols;
  const std::string where = "snapshot " + std::filesystem::path(path).filename().string() + ": ";
  check_results_layout(file, symbols, where, LayoutTable::snapshot);
  SnapshotFrame frame;
  frame.step = file.integer_attribute("step");
  const auto dims = file.dims("positions");
  const std::size_t R = dims[0], N = dims[1], P = file.dims("protein_vertex")[1];
  const auto positions = file.read<double>("positions");
  const auto neighbors = file.read<int>("neighbors");
  const auto box = file.read<double>("box_length");
  const auto proteins = file.read<int>("protein_vertex");
  const auto mean = file.read<double>("mean_curvature");
  const auto field = file.read<double>("spontaneous_curvature");
  for (std::size_t r = 0; r < R; ++r) {
    Mesh mesh;
    mesh.box.length = {box[2 * r], box[2 * r + 1]};
    mesh.box.periodic = {true, true};
    for (std::size_t v = 0; v < N; ++v) {
      const std::size_t i = r * N + v;
      mesh.positions.push_back({positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]});
      std::vector<int> ring;
      for (int k = 0; k < kMaxDegree; ++k) {
        const int u = neighbors[i * kMaxDegree + k];
        if (u >= 0 && static_cast<int>(ring.size()) < k)
          throw std::runtime_error("damaged results file: " + where + "replica " + std::to_string(r) +
                                   ": vertex " + std::to_string(v) + ": a neighbour after the -1 padding");
        if (u >= 0) ring.push_back(u);
      }
      mesh.rings.push_back(ring);
    }
    TopologyRules rules;
    rules.check_tethers = true;
    const TopologyReport report = validate_topology(mesh, rules);
    if (!report.ok())
      throw std::runtime_error("damaged results file: " + where + "replica " + std::to_string(r) +
                               ": not a valid membrane (" + report.problems.front() + ")");
    frame.meshes.push_back(std::move(mesh));
    std::vector<int> sites;
    for (std::size_t p = 0; p < P && proteins[r * P + p] >= 0; ++p) sites.push_back(proteins[r * P + p]);
    for (std::size_t p = sites.size(); p < P; ++p)
      if (proteins[r * P + p] >= 0)
        throw std::runtime_error("damaged results file: " + where + "replica " + std::to_string(r) +
                                 ": a field after the -1 padding");
    if (std::set<int>(sites.begin(), sites.end()).size() != sites.size())
      throw std::runtime_error("damaged results file: " + where + "replica " + std::to_string(r) +
                               ": two fields on one vertex");
    frame.proteins.push_back(sites);
    frame.mean_curvature.emplace_back(mean.begin() + r * N, mean.begin() + (r + 1) * N);
    frame.spontaneous_curvature.emplace_back(field.begin() + r * N, field.begin() + (r + 1) * N);
  }
  return frame;
}

void write_xdmf(const std::string& xdmf_path, const std::vector<std::int64_t>& steps,
                const std::vector<std::string>& files, int replica_count, int triangle_count) {
  std::ostringstream x;
  const int points = 3 * triangle_count;
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
    << "  <Grid Name=\"membranes\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t s = 0; s < steps.size(); ++s) {
    x << "   <Grid Name=\"step_" << steps[s] << "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n"
      << "    <Time Value=\"" << steps[s] << "\"/>\n";
    for (int r = 0; r < replica_count; ++r) {
      const std::string group = files[s] + ":/display/replica_" + std::to_string(r);
      x << "    <Grid Name=\"replica_" << r << "\" GridType=\"Uniform\">\n"
        << "     <Topology TopologyType=\"Triangle\" NumberOfElements=\"" << triangle_count << "\">\n"
        << "      <DataItem Dimensions=\"" << triangle_count << " 3\" NumberType=\"Int\" Format=\"HDF\">"
        << files[s] << ":/display/triangles</DataItem>\n     </Topology>\n"
        << "     <Geometry GeometryType=\"XYZ\">\n"
        << "      <DataItem Dimensions=\"" << points
        << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << group
        << "/points</DataItem>\n     </Geometry>\n";
      const char* attributes[3][2] = {{"mean_curvature", "Float\" Precision=\"8"},
                                      {"spontaneous_curvature", "Float\" Precision=\"8"},
                                      {"field", "Int"}};
      for (const auto& a : attributes) {
        x << "     <Attribute Name=\"" << a[0] << "\" AttributeType=\"Scalar\" Center=\"Node\">\n"
          << "      <DataItem Dimensions=\"" << points << "\" NumberType=\"" << a[1] << "\" Format=\"HDF\">"
          << group << "/" << a[0] << "</DataItem>\n     </Attribute>\n";
      }
      x << "    </Grid>\n";
    }
    x << "   </Grid>\n";
  }
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  const std::string text = x.str();
  hdf5::write_bytes_atomically(xdmf_path, std::vector<unsigned char>(text.begin(), text.end()));
}

}  // namespace memtube
