#pragma once
// What a run tells its user while it runs (rank 0 only): lines on the log stream, held back
// until the run has started so that a run refused during setup prints its one error line and
// nothing else; a progress line per 10 % of the run (rewritten every second on a terminal); and
// the text log <stem>.log, one line per sample.
#include <chrono>
#include <cstdint>
#include <fstream>
#include <ostream>
#include <string>
#include <vector>

namespace memtube {

// "1h05m", "3m07s", "42s"; "?" for a negative or non-finite time.
std::string format_duration(double seconds);

class RunLog {
 public:
  using Clock = std::chrono::steady_clock;
  // `stream` may be null (nothing logged); only the root rank logs.
  RunLog(std::ostream* stream, bool terminal, bool root)
      : stream_(root ? stream : nullptr), terminal_(terminal) {}

  void line(const std::string& text) const;
  // The run has passed its checks: the held lines go out, later ones at once.
  void end_startup() const;

  // Progress from `first_step` of `total` steps, counting from now; rates in steps/s and
  // vertex moves/s for `vertex_moves_per_step`.
  void start_progress(std::int64_t first_step, std::int64_t total, double vertex_moves_per_step);
  void progress(std::int64_t step, bool force);
  // Ends a terminal's rewritten line.
  void end_progress() const;

  // The text log <stem>.log: truncated with a header by a fresh run, continued by a resume.
  void open_text_log(const std::string& file, bool resume, std::int64_t step, std::int64_t total,
                     const std::string& header);
  // One sample's line: step, the batch means (energy, A/A_p, vertex and flip acceptance) and the
  // rate since the last line.
  void text_log_line(std::int64_t step, const std::vector<double>& means);

 private:
  std::ostream* stream_;
  bool terminal_;
  mutable bool starting_ = true;
  mutable std::vector<std::string> held_;
  Clock::time_point started_ = Clock::now(), last_progress_ = Clock::now();
  std::int64_t first_step_ = 0, total_ = 0, last_progress_step_ = -1, next_tenth_ = 0;
  double vertex_moves_per_step_ = 0;
  std::ofstream text_log_;
  Clock::time_point last_log_time_ = Clock::now();
  std::int64_t last_log_step_ = 0;
};

}  // namespace memtube
