#include "memtube/replica_table.hpp"

#include "memtube/lattice.hpp"

namespace memtube {

int windows_per_ladder(const RunConfig& config) {
  return config.insertion.staged() ? config.insertion.windows : 1;
}

std::vector<ReplicaInfo> replica_table(const RunConfig& config, const std::vector<SweepPoint>& points) {
  const int windows = windows_per_ladder(config);
  std::vector<ReplicaInfo> rows;
  for (std::size_t p = 0; p < points.size(); ++p)
    for (int k = 0; k < config.run.replicas; ++k)
      for (int w = 0; w < windows; ++w) {
        const int ladder = static_cast<int>(p) * config.run.replicas + k;
        LatticeSpec spec;
        spec.nx = config.membrane.nx;
        spec.ny = config.membrane.ny;
        spec.link_length = points[p].parameters.link_length;
        const Box box = hexagonal_lattice_box(spec);
        ReplicaInfo info;
        if (config.insertion.staged()) {
          info.ladder = ladder;
          info.window = w;
        }
        info.point = static_cast<int>(p);
        info.replica_in_point = k;
        info.replica_id = static_cast<std::uint32_t>(ladder * windows + w);
        info.parameters = points[p].parameters;
        info.protein_count = points[p].protein_count;
        info.excess_area_target = points[p].excess_area_target;
        info.box_x = box.length[0];
        info.box_y = box.length[1];
        rows.push_back(info);
      }
  return rows;
}

}  // namespace memtube
