// /spectrum: the undulation spectrum accumulators of every replica.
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

void write_spectrum(const Location& file, const RunRecord& record) {
  const Location g = file.create_group("spectrum");
  g.set_attribute("q_max", record.spectrum_q_max);
  std::vector<std::int64_t> offsets{0}, frames;
  std::vector<int> n, m;
  std::vector<double> qx, qy, q, hh, h_h0, h0h0, hh_sum, h_h0_sum, h0h0_sum;
  for (const auto& s : record.spectrum) {
    offsets.push_back(offsets.back() + static_cast<std::int64_t>(s.q.size()));
    frames.push_back(s.frames);
    for (std::size_t i = 0; i < s.q.size(); ++i) {
      n.push_back(s.q[i].n);
      m.push_back(s.q[i].m);
      qx.push_back(s.q[i].qx);
      qy.push_back(s.q[i].qy);
      q.push_back(s.q[i].q);
      hh_sum.push_back(s.hh[i]);
      h_h0_sum.push_back(s.h_h0[i]);
      h0h0_sum.push_back(s.h0h0[i]);
      const double f = s.frames > 0 ? 1.0 / s.frames : std::nan("");
      hh.push_back(s.hh[i] * f);
      h_h0.push_back(s.h_h0[i] * f);
      h0h0.push_back(s.h0h0[i] * f);
    }
  }
  g.write("offsets", offsets);
  g.write("frames", frames);
  g.write("n", n);
  g.write("m", m);
  g.write("qx", qx);
  g.write("qy", qy);
  g.write("q", q);
  g.write("hh", hh);
  g.write("h_h0", h_h0);
  g.write("h0h0", h0h0);
  g.write("hh_sum", hh_sum);
  g.write("h_h0_sum", h_h0_sum);
  g.write("h0h0_sum", h0h0_sum);
}

void read_spectrum(const Location& file, RunRecord& record) {
  const Location g = file.open_group("spectrum");
  record.spectrum_q_max = g.real_attribute("q_max");
  const auto offsets = g.read<std::int64_t>("offsets");
  const auto frames = g.read<std::int64_t>("frames");
  const auto n = g.read<int>("n"), m = g.read<int>("m");
  const auto qx = g.read<double>("qx"), qy = g.read<double>("qy"), q = g.read<double>("q");
  const auto hh = g.read<double>("hh_sum"), h_h0 = g.read<double>("h_h0_sum"),
             h0h0 = g.read<double>("h0h0_sum");
  const std::size_t K = q.size(), R = record.replicas.size();
  require(offsets.size() == R + 1, "spectrum/offsets",
          count_text(offsets.size()) + " entries for " + count_text(R) + " replicas");
  require(frames.size() == R, "spectrum/frames",
          count_text(frames.size()) + " entries for " + count_text(R) + " replicas");
  require(n.size() == K && m.size() == K && qx.size() == K && qy.size() == K && hh.size() == K &&
              h_h0.size() == K && h0h0.size() == K,
          "spectrum", "mode arrays of different lengths");
  require(offsets.front() == 0 && offsets.back() == static_cast<std::int64_t>(K), "spectrum/offsets",
          "must run from 0 to the mode count " + count_text(K));
  for (std::size_t r = 0; r + 1 < offsets.size(); ++r)
    require(offsets[r] <= offsets[r + 1], "spectrum/offsets", "not increasing");
  for (auto f : frames) require(f >= 0, "spectrum/frames", "negative frame count");
  // The config's range (output.spectrum_q_max in [0, 10]): the modes below are listed from it.
  require(std::isfinite(record.spectrum_q_max) && record.spectrum_q_max >= 0 && record.spectrum_q_max <= 10,
          "spectrum", "q_max out of range");
  record.spectrum.clear();
  for (std::size_t r = 0; r + 1 < offsets.size(); ++r) {
    // The modes are those of the replica's box and q_max, exactly: a resumed run indexes its
    // transform grid with n and m (a mode out of the grid would write out of bounds).
    const ReplicaInfo& info = record.replicas[r];
    const std::vector<WaveVector> expected =
        record.spectrum_q_max > 0
            ? wave_vectors(Box{{info.box_x, info.box_y}, {true, true}}, record.spectrum_q_max)
            : std::vector<WaveVector>{};
    require(offsets[r + 1] - offsets[r] == static_cast<std::int64_t>(expected.size()), "spectrum/offsets",
            "replica " + count_text(r) + " holds " + std::to_string(offsets[r + 1] - offsets[r]) +
                " modes, its box and q_max give " + count_text(expected.size()));
    for (std::size_t k = 0; k < expected.size(); ++k) {
      const std::size_t i = static_cast<std::size_t>(offsets[r]) + k;
      const WaveVector& w = expected[k];
      const bool same = n[i] == w.n && m[i] == w.m && std::abs(qx[i] - w.qx) <= 1e-9 * (1 + std::abs(w.qx)) &&
                        std::abs(qy[i] - w.qy) <= 1e-9 * (1 + std::abs(w.qy)) &&
                        std::abs(q[i] - w.q) <= 1e-9 * (1 + w.q);
      require(same, "spectrum/n, m, qx, qy, q",
              "mode " + count_text(i) + " is not mode " + count_text(k) + " of replica " + count_text(r) +
                  "'s box");
      require(std::isfinite(hh[i]) && hh[i] >= 0 && std::isfinite(h0h0[i]) && h0h0[i] >= 0 &&
                  std::isfinite(h_h0[i]),
              "spectrum/hh_sum, h_h0_sum, h0h0_sum", "mode " + count_text(i) + ": not a sum of squares");
    }
    SpectrumAccumulator s;
    s.reference_area = info.box_x * info.box_y;
    s.frames = frames[r];
    for (auto i = offsets[r]; i < offsets[r + 1]; ++i) {
      s.q.push_back({n[i], m[i], qx[i], qy[i], q[i]});
      s.hh.push_back(hh[i]);
      s.h_h0.push_back(h_h0[i]);
      s.h0h0.push_back(h0h0[i]);
    }
    record.spectrum.push_back(std::move(s));
  }
}

}  // namespace memtube
