#include "memtube/replica_batch.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "memtube/backends.hpp"

namespace memtube {

namespace {

template <class View>
auto host_mirror(const View& view) {
  return Kokkos::create_mirror_view(Kokkos::HostSpace(), view);
}

}  // namespace

namespace {

// A replica's fields and identity as make_replica_batch needs them (std::invalid_argument with
// the reason otherwise): one strength in [0, 1] per field, the test field one of its fields, field
// hosts distinct vertices of the mesh, a 32-bit replica id, a finite frame tension.
void check_fields(int r, const ReplicaSetup& setup, int N) {
  const std::string replica = "replica " + std::to_string(r);
  if (!setup.protein_strengths.empty() && setup.protein_strengths.size() != setup.protein_vertices.size())
    throw std::invalid_argument(replica + ": " + std::to_string(setup.protein_strengths.size()) +
                                " field strengths for " + std::to_string(setup.protein_vertices.size()) +
                                " fields");
  for (std::size_t p = 0; p < setup.protein_strengths.size(); ++p) {
    const Real s = setup.protein_strengths[p];
    if (!(s >= 0 && s <= 1))
      throw std::invalid_argument(replica + ": field " + std::to_string(p) + " has strength " +
                                  std::to_string(s) + " outside [0, 1]");
  }
  if (setup.test_field < -1 || setup.test_field >= static_cast<int>(setup.protein_vertices.size()))
    throw std::invalid_argument(replica + ": test field " + std::to_string(setup.test_field) +
                                " is not one of its " + std::to_string(setup.protein_vertices.size()) +
                                " fields");
  std::vector<char> hosted(N, 0);
  for (std::size_t p = 0; p < setup.protein_vertices.size(); ++p) {
    const int v = setup.protein_vertices[p];
    if (v < 0 || v >= N)
      throw std::invalid_argument(replica + ": protein " + std::to_string(p) + " sits on vertex " +
                                  std::to_string(v) + " outside [0, " + std::to_string(N) + ")");
    if (hosted[v]) throw std::invalid_argument(replica + ": two proteins on vertex " + std::to_string(v));
    hosted[v] = 1;
  }
  if (setup.replica_id < -1 || setup.replica_id > 0xffffffffLL)
    throw std::invalid_argument(replica + ": replica_id out of range");
  // A NaN tension would reject every box move silently (the Metropolis test fails on NaN).
  if (!std::isfinite(setup.parameters.frame_tension))
    throw std::invalid_argument(replica + ": frame_tension is not finite");
}

// The views of a batch of R replicas of N vertices and up to max_proteins fields.
template <class ExecutionSpace>
ReplicaBatch<ExecutionSpace> allocate_batch(int R, int N, int max_proteins, int cache_decision_fields) {
  ReplicaBatch<ExecutionSpace> b;
  b.replica_count = R;
  b.vertex_count = N;
  b.max_proteins = max_proteins;
  using B = ReplicaBatch<ExecutionSpace>;
  const auto alloc = [](const char* label) {
    return Kokkos::view_alloc(Kokkos::WithoutInitializing, std::string("memtube::") + label);
  };
  b.positions = typename B::template View<Real** [3]>(alloc("positions"), R, N);
  b.neighbors = typename B::template View<int***>(alloc("neighbors"), R, N, kMaxDegree);
  b.degree = typename B::template View<int**>(alloc("degree"), R, N);
  b.protein_vertex = typename B::template View<int**>(alloc("protein_vertex"), R, std::max(max_proteins, 1));
  b.protein_count = typename B::template View<int*>(alloc("protein_count"), R);
  b.protein_strength =
      typename B::template View<Real**>(alloc("protein_strength"), R, std::max(max_proteins, 1));
  b.test_field = typename B::template View<int*>(alloc("test_field"), R);
  b.vertex_protein = typename B::template View<int**>(alloc("vertex_protein"), R, N);
  b.replica_id = typename B::template View<std::uint32_t*>(alloc("replica_id"), R);
  b.kappa = typename B::template View<Real*>(alloc("kappa"), R);
  b.sigma_bare = typename B::template View<Real*>(alloc("sigma_bare"), R);
  b.c0 = typename B::template View<Real*>(alloc("c0"), R);
  b.epsilon2 = typename B::template View<Real*>(alloc("epsilon2"), R);
  b.field_cutoff = typename B::template View<Real*>(alloc("field_cutoff"), R);
  b.link_length = typename B::template View<Real*>(alloc("link_length"), R);
  b.frame_tension = typename B::template View<Real*>(alloc("frame_tension"), R);
  b.box_length = typename B::template View<Real* [2]>(alloc("box_length"), R);
  b.reference_box = typename B::template View<Real* [2]>(alloc("reference_box"), R);
  b.box_periodic = typename B::template View<int* [2]>(alloc("box_periodic"), R);
  b.vertex_area = typename B::template View<Real**>("memtube::vertex_area", R, N);
  b.vertex_normal = typename B::template View<Real** [3]>("memtube::vertex_normal", R, N);
  b.principal_curvatures = typename B::template View<Real** [2]>("memtube::principal_curvatures", R, N);
  b.mean_curvature = typename B::template View<Real**>("memtube::mean_curvature", R, N);
  b.spontaneous_curvature = typename B::template View<Real**>("memtube::spontaneous_curvature", R, N);
  if (cache_decision_fields >= 0 && cache_decision_fields < max_proteins)
    throw std::invalid_argument("make_replica_batch: the run's largest field count is below this batch's");
  const int deciding = cache_decision_fields >= 0 ? cache_decision_fields : max_proteins;
  b.cached_field_contributions = max_proteins > 0 && static_cast<long>(deciding) * N <= kCachedFieldEntries;
  if (b.cached_field_contributions)
    b.field_contributions =
        typename B::template View<Real***>("memtube::field_contributions", R, max_proteins, N);
  b.vertex_energy = typename B::template View<Real**>("memtube::vertex_energy", R, N);
  b.total_energy = typename B::template View<Real*>("memtube::total_energy", R);

  return b;
}

// Every replica's mesh, fields and parameters into the batch (one host mirror per view).
template <class ExecutionSpace>
void upload_replicas(const ExecutionSpace& exec, const std::vector<ReplicaSetup>& replicas,
                     ReplicaBatch<ExecutionSpace>& b) {
  const int R = b.replica_count, N = b.vertex_count;
  auto positions = host_mirror(b.positions);
  auto neighbors = host_mirror(b.neighbors);
  auto degree = host_mirror(b.degree);
  auto protein_vertex = host_mirror(b.protein_vertex);
  auto protein_count = host_mirror(b.protein_count);
  auto protein_strength = host_mirror(b.protein_strength);
  auto test_field = host_mirror(b.test_field);
  auto vertex_protein = host_mirror(b.vertex_protein);
  auto replica_id = host_mirror(b.replica_id);
  auto kappa = host_mirror(b.kappa);
  auto sigma_bare = host_mirror(b.sigma_bare);
  auto frame_tension = host_mirror(b.frame_tension);
  auto c0 = host_mirror(b.c0);
  auto epsilon2 = host_mirror(b.epsilon2);
  auto field_cutoff = host_mirror(b.field_cutoff);
  auto link_length = host_mirror(b.link_length);
  auto box_length = host_mirror(b.box_length);
  auto reference_box = host_mirror(b.reference_box);
  auto box_periodic = host_mirror(b.box_periodic);

  for (int r = 0; r < R; ++r) {
    const auto& setup = replicas[r];

    for (int v = 0; v < N; ++v) {
      for (int axis = 0; axis < 3; ++axis) positions(r, v, axis) = setup.mesh.positions[v][axis];
      const auto& ring = setup.mesh.rings[v];
      if (ring.size() < 3 || ring.size() > static_cast<std::size_t>(kMaxDegree)) {
        throw std::invalid_argument("replica " + std::to_string(r) + " vertex " + std::to_string(v) +
                                    " has degree " + std::to_string(ring.size()) + " outside [3, " +
                                    std::to_string(kMaxDegree) + "]");
      }
      degree(r, v) = static_cast<int>(ring.size());
      for (int k = 0; k < kMaxDegree; ++k) {
        neighbors(r, v, k) = k < static_cast<int>(ring.size()) ? ring[k] : -1;
      }
      vertex_protein(r, v) = -1;
    }
    protein_count(r) = static_cast<int>(setup.protein_vertices.size());
    for (int p = 0; p < static_cast<int>(protein_vertex.extent(1)); ++p) {
      protein_vertex(r, p) = -1;
      protein_strength(r, p) = 1;
    }
    check_fields(r, setup, N);
    for (std::size_t p = 0; p < setup.protein_strengths.size(); ++p)
      protein_strength(r, p) = setup.protein_strengths[p];
    test_field(r) = setup.test_field;
    for (int p = 0; p < protein_count(r); ++p) {
      const int v = setup.protein_vertices[p];
      vertex_protein(r, v) = p;
      protein_vertex(r, p) = v;
    }
    replica_id(r) = static_cast<std::uint32_t>(setup.replica_id >= 0 ? setup.replica_id : r);
    const auto& params = setup.parameters;
    kappa(r) = params.kappa;
    sigma_bare(r) = params.sigma_bare;
    c0(r) = params.c0;
    epsilon2(r) = params.epsilon2;
    field_cutoff(r) = params.field_cutoff;
    link_length(r) = params.link_length;
    frame_tension(r) = params.frame_tension;
    for (int axis = 0; axis < 2; ++axis) {
      box_length(r, axis) = setup.mesh.box.length[axis];
      reference_box(r, axis) =
          setup.reference_box[axis] > 0 ? setup.reference_box[axis] : setup.mesh.box.length[axis];
      box_periodic(r, axis) = setup.mesh.box.periodic[axis] ? 1 : 0;
    }
  }

  Kokkos::deep_copy(exec, b.positions, positions);
  Kokkos::deep_copy(exec, b.neighbors, neighbors);
  Kokkos::deep_copy(exec, b.degree, degree);
  Kokkos::deep_copy(exec, b.protein_vertex, protein_vertex);
  Kokkos::deep_copy(exec, b.protein_count, protein_count);
  Kokkos::deep_copy(exec, b.protein_strength, protein_strength);
  Kokkos::deep_copy(exec, b.test_field, test_field);
  Kokkos::deep_copy(exec, b.vertex_protein, vertex_protein);
  Kokkos::deep_copy(exec, b.replica_id, replica_id);
  Kokkos::deep_copy(exec, b.kappa, kappa);
  Kokkos::deep_copy(exec, b.sigma_bare, sigma_bare);
  Kokkos::deep_copy(exec, b.c0, c0);
  Kokkos::deep_copy(exec, b.epsilon2, epsilon2);
  Kokkos::deep_copy(exec, b.field_cutoff, field_cutoff);
  Kokkos::deep_copy(exec, b.link_length, link_length);
  Kokkos::deep_copy(exec, b.frame_tension, frame_tension);
  Kokkos::deep_copy(exec, b.box_length, box_length);
  Kokkos::deep_copy(exec, b.reference_box, reference_box);
  Kokkos::deep_copy(exec, b.box_periodic, box_periodic);
  exec.fence("memtube::make_replica_batch");  // the host mirrors go out of scope here
}

}  // namespace

template <class ExecutionSpace>
ReplicaBatch<ExecutionSpace> make_replica_batch(const ExecutionSpace& exec,
                                                const std::vector<ReplicaSetup>& replicas,
                                                int cache_decision_fields) {
  if (replicas.empty()) throw std::invalid_argument("a replica batch needs at least one replica");
  const int R = static_cast<int>(replicas.size());
  const int N = replicas.front().mesh.vertex_count();
  int max_proteins = 0;
  for (int r = 0; r < R; ++r) {
    const auto& setup = replicas[r];
    if (setup.mesh.vertex_count() != N || static_cast<int>(setup.mesh.rings.size()) != N) {
      throw std::invalid_argument("replica " + std::to_string(r) + " has " +
                                  std::to_string(setup.mesh.vertex_count()) + " vertices, replica 0 has " +
                                  std::to_string(N) + ": a batch holds meshes of one size");
    }
    max_proteins = std::max<int>(max_proteins, static_cast<int>(setup.protein_vertices.size()));
  }

  ReplicaBatch<ExecutionSpace> b = allocate_batch<ExecutionSpace>(R, N, max_proteins, cache_decision_fields);
  upload_replicas(exec, replicas, b);
  return b;
}

namespace {

template <class View>
std::vector<Real> to_vector(const View& view) {
  auto mirror = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), view);
  return std::vector<Real>(mirror.data(), mirror.data() + mirror.size());
}

}  // namespace

template <class ExecutionSpace>
HostGeometry download_geometry(const ExecutionSpace& exec, const ReplicaBatch<ExecutionSpace>& batch) {
  exec.fence("memtube::download_geometry");
  HostGeometry g;
  g.replica_count = batch.replica_count;
  g.vertex_count = batch.vertex_count;
  g.vertex_area = to_vector(batch.vertex_area);
  g.vertex_normal = to_vector(batch.vertex_normal);
  g.principal_curvatures = to_vector(batch.principal_curvatures);
  g.mean_curvature = to_vector(batch.mean_curvature);
  g.spontaneous_curvature = to_vector(batch.spontaneous_curvature);
  g.vertex_energy = to_vector(batch.vertex_energy);
  g.total_energy = to_vector(batch.total_energy);
  g.box_length = to_vector(batch.box_length);
  return g;
}

template <class ExecutionSpace>
Mesh download_mesh(const ExecutionSpace& exec, const ReplicaBatch<ExecutionSpace>& batch, int replica) {
  if (replica < 0 || replica >= batch.replica_count) throw std::out_of_range("replica index out of range");
  exec.fence("memtube::download_mesh");
  const auto positions = Kokkos::create_mirror_view_and_copy(
      Kokkos::HostSpace(), Kokkos::subview(batch.positions, replica, Kokkos::ALL, Kokkos::ALL));
  const auto neighbors = Kokkos::create_mirror_view_and_copy(
      Kokkos::HostSpace(), Kokkos::subview(batch.neighbors, replica, Kokkos::ALL, Kokkos::ALL));
  const auto degree = Kokkos::create_mirror_view_and_copy(
      Kokkos::HostSpace(), Kokkos::subview(batch.degree, replica, Kokkos::ALL));
  const auto box_length = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), batch.box_length);
  const auto box_periodic = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), batch.box_periodic);
  Mesh mesh;
  const int N = batch.vertex_count;
  mesh.positions.resize(N);
  mesh.rings.resize(N);
  for (int v = 0; v < N; ++v) {
    mesh.positions[v] = {positions(v, 0), positions(v, 1), positions(v, 2)};
    for (int k = 0; k < degree(v); ++k) mesh.rings[v].push_back(neighbors(v, k));
  }
  for (int axis = 0; axis < 2; ++axis) {
    mesh.box.length[axis] = box_length(replica, axis);
    mesh.box.periodic[axis] = box_periodic(replica, axis) != 0;
  }
  return mesh;
}

template <class ExecutionSpace>
std::vector<int> download_proteins(const ExecutionSpace& exec, const ReplicaBatch<ExecutionSpace>& batch,
                                   int replica) {
  if (replica < 0 || replica >= batch.replica_count) throw std::out_of_range("replica index out of range");
  exec.fence("memtube::download_proteins");
  const auto count = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), batch.protein_count);
  const auto sites = Kokkos::create_mirror_view_and_copy(
      Kokkos::HostSpace(), Kokkos::subview(batch.protein_vertex, replica, Kokkos::ALL));
  return std::vector<int>(sites.data(), sites.data() + count(replica));
}

template <class ExecutionSpace>
HostConfigurations download_configurations(const ExecutionSpace& exec,
                                           const ReplicaBatch<ExecutionSpace>& batch) {
  exec.fence("memtube::download_configurations");
  const auto positions = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), batch.positions);
  const auto neighbors = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), batch.neighbors);
  const auto degree = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), batch.degree);
  const auto box_length = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), batch.box_length);
  const auto box_periodic = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), batch.box_periodic);
  const auto count = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), batch.protein_count);
  const auto sites = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), batch.protein_vertex);
  HostConfigurations out;
  const int R = batch.replica_count, N = batch.vertex_count;
  out.meshes.resize(R);
  out.proteins.resize(R);
  for (int r = 0; r < R; ++r) {
    Mesh& mesh = out.meshes[r];
    mesh.positions.resize(N);
    mesh.rings.resize(N);
    for (int v = 0; v < N; ++v) {
      mesh.positions[v] = {positions(r, v, 0), positions(r, v, 1), positions(r, v, 2)};
      for (int k = 0; k < degree(r, v); ++k) mesh.rings[v].push_back(neighbors(r, v, k));
    }
    for (int axis = 0; axis < 2; ++axis) {
      mesh.box.length[axis] = box_length(r, axis);
      mesh.box.periodic[axis] = box_periodic(r, axis) != 0;
    }
    for (int p = 0; p < count(r); ++p) out.proteins[r].push_back(sites(r, p));
  }
  return out;
}

#define MEMTUBE_INSTANTIATE_BATCH(SPACE)                                                                \
  template ReplicaBatch<SPACE> make_replica_batch(const SPACE&, const std::vector<ReplicaSetup>&, int); \
  template HostGeometry download_geometry(const SPACE&, const ReplicaBatch<SPACE>&);                    \
  template Mesh download_mesh(const SPACE&, const ReplicaBatch<SPACE>&, int);                           \
  template std::vector<int> download_proteins(const SPACE&, const ReplicaBatch<SPACE>&, int);           \
  template HostConfigurations download_configurations(const SPACE&, const ReplicaBatch<SPACE>&);
MEMTUBE_INSTANTIATE(MEMTUBE_INSTANTIATE_BATCH)

}  // namespace memtube
