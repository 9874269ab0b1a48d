// The column queries of the field moves: every vertex within the radius of either centre is
// visited exactly once, across the periodic boundaries, and a small radius visits a small part of
// the membrane.
#include "kernels/field_columns.hpp"
#include "kernels/vertex_move.hpp"
#include "sampler_fixture.hpp"

namespace memtube {
namespace {

template <class Space>
struct ColumnViews {
  using memory_space = typename Space::memory_space;
  Kokkos::View<int**, Kokkos::LayoutRight, memory_space> column_offsets, column_members;
};

template <class Space>
class FieldColumnQueries : public ::testing::Test {};
TYPED_TEST_SUITE(FieldColumnQueries, testing_support::ExecutionSpaces);

// A free function: CUDA lambdas may not live in the private TestBody of a test class.
template <class Space>
void check_column_queries() {
  const Space exec;
  const ReplicaSetup setup = testing_support::membrane(24, 24, 1.3, 0, 17, 0.6);  // rough: 3D != xy
  const auto batch = make_replica_batch(exec, std::vector<ReplicaSetup>{setup});
  const Real radius = 3.0;
  const Real lx = setup.mesh.box.length[0], ly = setup.mesh.box.length[1];
  const int cx = field_columns_per_axis(lx, radius), cy = field_columns_per_axis(ly, radius);
  ASSERT_GT(cx, 20);  // about r / 4 wide
  const int n = batch.vertex_count;
  ColumnViews<Space> views{decltype(views.column_offsets)("offsets", 1, cx * cy + 1),
                           decltype(views.column_members)("members", 1, n)};
  const PeriodicBox box(lx, ly, true, true);
  const FieldColumns<ColumnViews<Space>> columns{views, 0, cx, cy, lx / cx, ly / cy, box};
  Kokkos::parallel_for(
      "build", Kokkos::RangePolicy<Space>(exec, 0, 1), KOKKOS_LAMBDA(int) { columns.build(batch); });

  // Centres at vertices near the corners, edges and middle; the second centre one link away.
  const std::vector<int> hosts = {0, 23, 24 * 23, n - 1, 12, 24 * 12, 24 * 12 + 12, 300, 451, 557};
  const int queries = static_cast<int>(hosts.size());
  Kokkos::View<int*, typename Space::memory_space> host_vertex("hosts", queries);
  auto hosts_mirror = Kokkos::create_mirror_view(host_vertex);
  for (int q = 0; q < queries; ++q) hosts_mirror(q) = hosts[q];
  Kokkos::deep_copy(exec, host_vertex, hosts_mirror);
  Kokkos::View<int**, typename Space::memory_space> visits("visits", queries, n);
  Kokkos::parallel_for(
      "query", Kokkos::RangePolicy<Space>(exec, 0, queries), KOKKOS_LAMBDA(int q) {
        const Vec3 a = vertex_position(batch, 0, host_vertex(q));
        const Vec3 b = wrap_into_box(box, a + Vec3{1.0, -0.8, 0.3});
        columns.for_each_near(a, b, radius, [&](int w) { visits(q, w) += 1; });
      });
  int missing = 0, repeated = 0, visited = 0;
  Kokkos::parallel_reduce(
      "check", Kokkos::RangePolicy<Space>(exec, 0, queries * n),
      KOKKOS_LAMBDA(int i, int& miss, int& again, int& seen) {
        const int q = i / n, w = i % n;
        const Vec3 a = vertex_position(batch, 0, host_vertex(q));
        const Vec3 b = wrap_into_box(box, a + Vec3{1.0, -0.8, 0.3});
        const Vec3 r = vertex_position(batch, 0, w);
        const bool in_reach =
            norm(box.minimum_image(r - a)) < radius || norm(box.minimum_image(r - b)) < radius;
        if (in_reach && visits(q, w) == 0) ++miss;
        if (visits(q, w) > 1) ++again;
        seen += visits(q, w) > 0;
      },
      missing, repeated, visited);
  EXPECT_EQ(missing, 0);
  EXPECT_EQ(repeated, 0);
  // Two discs of radius 3 cover about 5 % of the 31 x 27 box; the columns at most a few times that.
  EXPECT_LT(static_cast<double>(visited) / (queries * n), 0.15);
  EXPECT_GT(visited, 0);
}

TYPED_TEST(FieldColumnQueries, VisitEveryVertexInReachOnceAcrossTheBoundaries) {
  check_column_queries<TypeParam>();
}

}  // namespace
}  // namespace memtube
