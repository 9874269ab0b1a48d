// /replicas: the replica table, checked against what the stored config gives.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <utility>

#include "memtube/autocorrelation.hpp"
#include "memtube/curvature_histogram.hpp"
#include "memtube/run_config.hpp"
#include "memtube/sampler_settings.hpp"
#include "memtube/series_observables.hpp"
#include "memtube/undulation_spectrum.hpp"
#include "record_consistency.hpp"
#include "results_groups.hpp"
#include "results_layout.hpp"

namespace memtube {

void write_replica_table(const Location& file, const RunRecord& record) {
  const Location g = file.create_group("replicas");
  const auto& rs = record.replicas;
  g.write("point", column<int>(rs, [](auto& r) { return r.point; }));
  g.write("replica_in_point", column<int>(rs, [](auto& r) { return r.replica_in_point; }));
  g.write("replica_id", column<std::uint32_t>(rs, [](auto& r) { return r.replica_id; }));
  g.write("kappa", column<double>(rs, [](auto& r) { return r.parameters.kappa; }));
  g.write("sigma_bare", column<double>(rs, [](auto& r) { return r.parameters.sigma_bare; }));
  g.write("c0", column<double>(rs, [](auto& r) { return r.parameters.c0; }));
  g.write("epsilon2", column<double>(rs, [](auto& r) { return r.parameters.epsilon2; }));
  g.write("field_cutoff", column<double>(rs, [](auto& r) { return r.parameters.field_cutoff; }));
  g.write("link_length", column<double>(rs, [](auto& r) { return r.parameters.link_length; }));
  g.write("n_p", column<int>(rs, [](auto& r) { return r.protein_count; }));
  g.write("excess_area_target", column<double>(rs, [](auto& r) { return r.excess_area_target; }));
  if (record.format_version >= 4)
    g.write("frame_tension", column<double>(rs, [](auto& r) { return r.parameters.frame_tension; }));
  g.write("box_x", column<double>(rs, [](auto& r) { return r.box_x; }));
  g.write("box_y", column<double>(rs, [](auto& r) { return r.box_y; }));
  g.write("projected_area", column<double>(rs, [](auto& r) { return r.box_x * r.box_y; }));
  if (std::all_of(rs.begin(), rs.end(), [](const ReplicaInfo& r) { return r.cells_x > 0; })) {
    g.write("checkerboard_cells_x", column<int>(rs, [](auto& r) { return r.cells_x; }));
    g.write("checkerboard_cells_y", column<int>(rs, [](auto& r) { return r.cells_y; }));
    g.write("protein_checkerboard", column<int>(rs, [](auto& r) { return r.protein_checkerboard; }));
  }
  if (record.staged.windows > 0) {
    g.write("ladder", column<int>(rs, [](auto& r) { return r.ladder; }));
    g.write("window", column<int>(rs, [](auto& r) { return r.window; }));
  }
}

// The replica table (types, shapes and ranges already checked by the layout).
void read_replica_table(const Location& file, RunRecord& record, bool part) {
  const Location g = file.open_group("replicas");
  const auto point = g.read<int>("point"), in_point = g.read<int>("replica_in_point"),
             n_p = g.read<int>("n_p");
  const auto id = g.read<std::uint32_t>("replica_id");
  const auto kappa = g.read<double>("kappa"), sigma = g.read<double>("sigma_bare"), c0 = g.read<double>("c0"),
             eps2 = g.read<double>("epsilon2"), cutoff = g.read<double>("field_cutoff"),
             link = g.read<double>("link_length"), target = g.read<double>("excess_area_target"),
             bx = g.read<double>("box_x"), by = g.read<double>("box_y");
  require(g.has("frame_tension") == (record.format_version >= 4), "replicas/frame_tension",
          record.format_version >= 4 ? "missing (format 4 records it)"
                                     : "present in a format " + std::to_string(record.format_version) +
                                           " file, which does not record it");
  const std::vector<double> tension =
      record.format_version >= 4 ? g.read<double>("frame_tension") : std::vector<double>{};
  const std::size_t R = point.size();
  require(R >= 1, "replicas/point", "no replicas");
  require(record.point_count >= 1, "point_count", "no sweep point");
  std::vector<char> seen(record.point_count, 0);
  for (std::size_t r = 0; r < R; ++r) {
    require(point[r] < record.point_count, "replicas/point",
            "replica " + count_text(r) + " names point " + std::to_string(point[r]) + " of " +
                std::to_string(record.point_count));
    seen[point[r]] = 1;
    ReplicaInfo info;
    info.point = point[r];
    info.replica_in_point = in_point[r];
    info.replica_id = id[r];
    info.parameters = {kappa[r], sigma[r], c0[r], eps2[r], cutoff[r], link[r]};
    info.protein_count = n_p[r];
    info.excess_area_target = target[r];
    if (!tension.empty()) info.parameters.frame_tension = tension[r];
    info.box_x = bx[r];
    info.box_y = by[r];
    record.replicas.push_back(info);
  }
  for (int p = 0; p < record.point_count && !part; ++p)
    require(
        seen[p], "point_count",
        std::to_string(record.point_count) + " points, but point " + std::to_string(p) + " has no replica");
  if (g.has("checkerboard_cells_x")) {
    const auto cx = g.read<int>("checkerboard_cells_x"), cy = g.read<int>("checkerboard_cells_y"),
               fields = g.read<int>("protein_checkerboard");
    for (std::size_t r = 0; r < R; ++r) {
      record.replicas[r].cells_x = cx[r];
      record.replicas[r].cells_y = cy[r];
      record.replicas[r].protein_checkerboard = fields[r];
    }
  }
  if (g.has("window")) {
    const auto ladder = g.read<int>("ladder"), window = g.read<int>("window");
    for (std::size_t r = 0; r < R; ++r) {
      record.replicas[r].ladder = ladder[r];
      record.replicas[r].window = window[r];
    }
  }
}

}  // namespace memtube
