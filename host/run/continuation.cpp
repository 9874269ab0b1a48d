#include "host/run/continuation.hpp"

#include <algorithm>

#include "host/run/run_setup.hpp"
#include "memtube/byte_codec.hpp"
#include "memtube/move_counters.hpp"
#include "memtube/record_partition.hpp"
#include "memtube/results_file.hpp"

namespace memtube {

namespace {

// A results file from before a move counter was added lists a prefix of today's counters: the
// new ones start at 0 on resume. Anything else is a file this memtube cannot continue.
void widen_move_counters(RunRecord& record, const std::string& path) {
  const std::vector<std::string>& names = move_counter_names();
  const std::size_t old_count = record.move_counter_names.size(), count = names.size();
  if (record.move_counter_names == names) return;
  if (old_count == 0 || old_count > count ||
      !std::equal(record.move_counter_names.begin(), record.move_counter_names.end(), names.begin()))
    throw ConfigError("--resume: " + path + " counts moves this memtube does not know");
  auto widen = [&](std::vector<std::int64_t>& counts) {
    const std::size_t replicas = counts.size() / old_count;
    std::vector<std::int64_t> widened(replicas * count, 0);
    for (std::size_t r = 0; r < replicas; ++r)
      std::copy_n(counts.begin() + r * old_count, old_count, widened.begin() + r * count);
    counts.swap(widened);
  };
  widen(record.chain.move_counts);
  widen(record.chain.window_counts);
  widen(record.chain.sample_counts);
  record.move_counter_names = names;
}

// The continued run's length: the stored one, a changed run.steps or the stored one plus
// --extend, with the length and memory checks of a fresh run (a stored total_steps or an
// --extend of 2^50 would otherwise start a run that never ends).
std::int64_t continued_length(const RunRecord& stored, const RunConfig& config, const RunOptions& options,
                              const std::string& path, int ranks, bool steps_changed) {
  std::int64_t total = stored.total_steps;
  if (steps_changed && options.extend_steps > 0)
    throw ConfigError("--extend: run.steps = " + std::to_string(config.run.steps) +
                      " in the config differs from the stored config's (" + path +
                      "); give the new length by --extend or by run.steps, not both");
  if (steps_changed) total = config.run.steps;
  if (options.extend_steps > 0) total += options.extend_steps;
  if (total < stored.chain.step)
    throw ConfigError("--resume: run.steps = " + std::to_string(total) + " is below the checkpoint step " +
                      std::to_string(stored.chain.step));
  if (total > kMaxRunSteps)
    throw ConfigError("--resume: the run would be " + std::to_string(total) +
                      " steps long, more than run.steps allows ([1, 2^50])");
  RunConfig longer = config;
  longer.run.steps = total;
  check_host_memory(longer, physical_memory_bytes(), ranks, options.ranks_on_node);
  return total;
}

}  // namespace

bool prepare_continuation(RunRecord& all, const RunConfig& config, const RunOptions& options,
                          const std::string& path, int ranks, const RunLog& log) {
  // Only the run length may change between a run and its continuation.
  const std::vector<std::string> differing = differing_config_keys(all.config_text, config.source_text);
  std::string others;
  for (const std::string& key : differing)
    if (key != "run.steps") others += (others.empty() ? "" : ", ") + key;
  if (!others.empty())
    throw ConfigError("--resume: the config differs from the one stored in " + path + " in " + others +
                      " (only run.steps may change, to extend the run)");
  const std::int64_t total = continued_length(all, config, options, path, ranks, !differing.empty());
  if (total != all.total_steps) {
    log.line("extending " + path + " from " + std::to_string(all.total_steps) + " to " +
             std::to_string(total) + " steps (equilibration stays " +
             std::to_string(all.equilibration_steps) + " steps)");
    all.total_steps = total;
    if (all.status == "completed" && total > all.chain.step) all.status = "interrupted";
  }
  all.config_text = config.source_text;
  if (all.format_version != results_format_version())
    throw ConfigError("--resume: " + path + " was written in results format " +
                      std::to_string(all.format_version) + " by memtube " + all.code_version +
                      "; this memtube continues format " + std::to_string(results_format_version()) +
                      " runs only (analyse it, or resume it with the memtube that wrote it)");
  widen_move_counters(all, path);
  if (all.status == "failed")
    throw ConfigError("--resume: the run in " + path + " failed (" + printable(all.message) +
                      "); a failed run is not resumed, start it again or change the config");
  if (all.status == "completed") {
    // A completed file from before this order of writes may still list segments.
    if (lists_history_segments(path)) consolidate_results_file(path, "completed");
    remove_unlisted_segments(path, {});
    log.line(path + " holds a completed run; nothing to resume");
    return true;
  }
  const int per_unit = std::max(1, all.staged.windows);
  if (static_cast<int>(all.replicas.size()) / per_unit < ranks)
    throw ConfigError(too_many_ranks(config, ranks, static_cast<int>(all.replicas.size()) / per_unit));
  return false;
}

bool read_continuation(RunState& run) {
  RankGroup& ranks = run.ranks;
  RunRecord all;
  bool completed = false;
  if (ranks.root())
    ranks.attempt([&] {
      try {
        all = read_results_file(run.path);
      } catch (const std::exception& error) {
        throw ConfigError(std::string("--resume: cannot read the results file: ") + error.what());
      }
      completed = prepare_continuation(all, run.config, run.options, run.path, ranks.size(), run.log);
    });
  ranks.agree();
  if (ranks.alone()) {
    run.record = std::move(all);
  } else {
    // Each rank's rows of the file, as rank_rows shares them among this many ranks.
    std::vector<Bytes> parts;
    if (ranks.root())
      ranks.attempt([&] {
        const int rows = static_cast<int>(all.replicas.size()), per_unit = std::max(1, all.staged.windows);
        for (int k = 0; k < ranks.size(); ++k) {
          ByteWriter message;
          message.put<std::uint8_t>(completed ? 1 : 0).put<std::int64_t>(all.chain.step);
          if (!completed)
            message.put_vector(results_image(select_rows(all, rank_rows(rows, per_unit, k, ranks.size()))));
          parts.push_back(message.bytes());
        }
      });
    ranks.agree();
    const Bytes mine = ranks.communicator().scatter(parts);
    ranks.attempt([&] {
      ByteReader in(mine);
      completed = in.get<std::uint8_t>() != 0;
      run.record.chain.step = in.get<std::int64_t>();
      if (!completed) run.record = read_results_image(in.get_vector<unsigned char>());
    });
    ranks.agree();
  }
  if (completed) return false;
  // The whole table's size: every rank's rows add up (rows are whole units on every rank).
  run.total_rows = ranks.sum(static_cast<int>(run.record.replicas.size()));
  run.rows = rank_rows(run.total_rows, std::max(1, run.record.staged.windows), ranks.rank(), ranks.size());
  return true;
}

}  // namespace memtube
