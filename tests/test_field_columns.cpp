// The column queries of the field moves: every vertex within the radius of either centre is
// visited exactly once, across the periodic boundaries, and a small radius visits a small part of
// the membrane; the index of the fields by their host's column finds every field whose host lies
// within the radius of a point, once.
#include "kernels/field_columns.hpp"
#include "kernels/vertex_move.hpp"
#include "sampler_fixture.hpp"

namespace memtube {
namespace {

template <class Space>
struct ColumnViews {
  using memory_space = typename Space::memory_space;
  Kokkos::View<int**, Kokkos::LayoutRight, memory_space> column_offsets, column_members, host_offsets,
      host_members;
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
                           decltype(views.column_members)("members", 1, n),
                           {},
                           {}};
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

// The columns of a box for `radius` and the index of the batch's `fields` fields by their
// hosts' columns, built once.
template <class Space, class Batch>
FieldColumns<ColumnViews<Space>> host_index(const Space& exec, const Batch& batch, const PeriodicBox& box,
                                            Real radius, int fields) {
  const Real lx = box.length_x, ly = box.length_y;
  const int cx = field_columns_per_axis(lx, radius), cy = field_columns_per_axis(ly, radius);
  using Index = Kokkos::View<int**, Kokkos::LayoutRight, typename Space::memory_space>;
  ColumnViews<Space> views{Index("offsets", 1, cx * cy + 1), Index("members", 1, batch.vertex_count),
                           Index("host_offsets", 1, cx * cy + 1), Index("host_members", 1, fields)};
  const FieldColumns<ColumnViews<Space>> columns{views, 0, cx, cy, lx / cx, ly / cy, box};
  Kokkos::parallel_for(
      "build", Kokkos::RangePolicy<Space>(exec, 0, 1), KOKKOS_LAMBDA(int) { columns.build_hosts(batch); });
  return columns;
}

template <class Space>
void check_field_index_queries() {
  const Space exec;
  const int fields = 150;
  const ReplicaSetup setup = testing_support::membrane(24, 24, 1.3, fields, 23, 0.6);
  const auto batch = make_replica_batch(exec, std::vector<ReplicaSetup>{setup});
  const Real radius = 4.5;
  const Real lx = setup.mesh.box.length[0], ly = setup.mesh.box.length[1];
  const PeriodicBox box(lx, ly, true, true);
  const FieldColumns<ColumnViews<Space>> columns = host_index(exec, batch, box, radius, fields);
  // Query points on a grid over the box, also right at the edges (wrapping both ways).
  const int per_axis = 9, queries = per_axis * per_axis;
  Kokkos::View<int**, typename Space::memory_space> visits("visits", queries, fields);
  auto point = KOKKOS_LAMBDA(int q) {
    return Vec3{lx * (q % per_axis) / (per_axis - 1) * 0.999999,
                ly * (q / per_axis) / (per_axis - 1) * 0.999999, 0};
  };
  Kokkos::parallel_for(
      "query", Kokkos::RangePolicy<Space>(exec, 0, queries), KOKKOS_LAMBDA(int q) {
        const Vec3 a = point(q);
        columns.for_each_field_near(a.x, a.y, radius, [&](int p) { visits(q, p) += 1; });
      });
  int missing = 0, repeated = 0, visited = 0;
  Kokkos::parallel_reduce(
      "check", Kokkos::RangePolicy<Space>(exec, 0, queries * fields),
      KOKKOS_LAMBDA(int i, int& miss, int& again, int& seen) {
        const int q = i / fields, p = i % fields;
        Vec3 d = box.minimum_image(vertex_position(batch, 0, batch.protein_vertex(0, p)) - point(q));
        d.z = 0;
        if (norm(d) < radius && visits(q, p) == 0) ++miss;
        if (visits(q, p) > 1) ++again;
        seen += visits(q, p) > 0;
      },
      missing, repeated, visited);
  EXPECT_EQ(missing, 0);
  EXPECT_EQ(repeated, 0);
  EXPECT_GT(visited, 0);
  EXPECT_LT(static_cast<double>(visited) / (queries * fields), 0.35);  // a disc is ~8 % of the box
}

TYPED_TEST(FieldColumnQueries, FieldIndexFindsEveryHostInReachOnce) {
  check_field_index_queries<TypeParam>();
}

// Hosts that moved after the index was built stay listed in their old columns (what the sampler's
// host moves leave behind until the next build): a query at the plain radius misses some of them,
// one widened by their path finds them all. The sampler's slack (a host's own path and the
// longest path of the hosts moved in earlier colours, kernels/mc_sweeps.hpp) rests on this.
template <class Space>
void check_stale_index_queries() {
  const Space exec;
  const int fields = 150;
  const ReplicaSetup setup = testing_support::membrane(24, 24, 1.3, fields, 23, 0.6);
  const auto batch = make_replica_batch(exec, std::vector<ReplicaSetup>{setup});
  const Real radius = 1.5, path = 0.6;
  const Real lx = setup.mesh.box.length[0], ly = setup.mesh.box.length[1];
  const PeriodicBox box(lx, ly, true, true);
  const FieldColumns<ColumnViews<Space>> columns = host_index(exec, batch, box, radius, fields);
  // Every host walks `path` along x (and back into the box) after the build.
  Kokkos::parallel_for(
      "move", Kokkos::RangePolicy<Space>(exec, 0, fields), KOKKOS_LAMBDA(int p) {
        const int v = batch.protein_vertex(0, p);
        Real x = batch.positions(0, v, 0) + path;
        if (x >= lx) x -= lx;
        batch.positions(0, v, 0) = x;
      });
  const int per_axis = 15, queries = per_axis * per_axis;
  Kokkos::View<int* [2], typename Space::memory_space> misses("misses", queries);
  Kokkos::parallel_for(
      "query", Kokkos::RangePolicy<Space>(exec, 0, queries), KOKKOS_LAMBDA(int q) {
        const Vec3 a{lx * (q % per_axis) / per_axis, ly * (q / per_axis) / per_axis, 0};
        for (int widened = 0; widened < 2; ++widened) {
          const Real reach = radius + (widened ? path : Real(0));
          int found = 0, in_reach = 0;
          columns.for_each_field_near(a.x, a.y, reach, [&](int p) {
            Vec3 d = box.minimum_image(vertex_position(batch, 0, batch.protein_vertex(0, p)) - a);
            d.z = 0;
            found += norm(d) < radius;
          });
          for (int p = 0; p < fields; ++p) {
            Vec3 d = box.minimum_image(vertex_position(batch, 0, batch.protein_vertex(0, p)) - a);
            d.z = 0;
            in_reach += norm(d) < radius;
          }
          misses(q, widened) = in_reach - found;
        }
      });
  const auto m = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), misses);
  int plain = 0, widened = 0;
  for (int q = 0; q < queries; ++q) plain += m(q, 0), widened += m(q, 1);
  EXPECT_GT(plain, 0) << "the stale index never missed a host: the test cannot see a missing widening";
  EXPECT_EQ(widened, 0);
}

TYPED_TEST(FieldColumnQueries, AHostMovedAfterTheBuildIsFoundOnlyByAQueryWidenedByItsPath) {
  check_stale_index_queries<TypeParam>();
}

}  // namespace
}  // namespace memtube
