#include "host/run/run_log.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace memtube {

namespace {

double seconds_since(RunLog::Clock::time_point start) {
  return std::chrono::duration<double>(RunLog::Clock::now() - start).count();
}

}  // namespace

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  std::ostringstream out;
  if (s >= 3600)
    out << s / 3600 << "h" << std::setw(2) << std::setfill('0') << (s % 3600) / 60 << "m";
  else if (s >= 60)
    out << s / 60 << "m" << std::setw(2) << std::setfill('0') << s % 60 << "s";
  else
    out << s << "s";
  return out.str();
}

void RunLog::line(const std::string& text) const {
  if (!stream_) return;
  if (starting_)
    held_.push_back(text);
  else
    *stream_ << text << "\n" << std::flush;
}

void RunLog::end_startup() const {
  starting_ = false;
  for (const std::string& text : held_) line(text);
  held_.clear();
}

void RunLog::start_progress(std::int64_t first_step, std::int64_t total, double vertex_moves_per_step) {
  first_step_ = first_step;
  total_ = total;
  vertex_moves_per_step_ = vertex_moves_per_step;
  const std::int64_t tenth = std::max<std::int64_t>(1, total / 10);
  next_tenth_ = (first_step / tenth + 1) * tenth;
}

void RunLog::progress(std::int64_t step, bool force) {
  if (!stream_) return;
  const double since = seconds_since(last_progress_);
  // A line per 10 % of the run whatever the stream (the first step boundary at or past each
  // tenth); terminals also get the line rewritten every second in between.
  const bool tenth = step >= next_tenth_;
  if (tenth)
    while (next_tenth_ <= step) next_tenth_ += std::max<std::int64_t>(1, total_ / 10);
  if (!force && !tenth && !(terminal_ && since >= 1.0)) return;
  if (step == last_progress_step_) return;
  last_progress_step_ = step;
  last_progress_ = Clock::now();
  const double elapsed = seconds_since(started_);
  const double rate = elapsed > 0 ? (step - first_step_) / elapsed : 0;
  const double moves = rate * vertex_moves_per_step_;
  std::ostringstream text;
  text << "step " << step << "/" << total_ << " (" << std::fixed << std::setprecision(1)
       << 100.0 * step / total_ << "%)  " << std::setprecision(1) << rate << " steps/s  " << std::scientific
       << std::setprecision(2) << moves << " vertex moves/s  ETA "
       << format_duration(rate > 0 ? (total_ - step) / rate : NAN);
  if (terminal_)
    *stream_ << "\r" << text.str() << "   " << (tenth ? "\n" : "") << std::flush;
  else
    *stream_ << text.str() << "\n" << std::flush;
}

void RunLog::end_progress() const {
  if (terminal_ && stream_) *stream_ << "\n";
}

void RunLog::open_text_log(const std::string& file, bool resume, std::int64_t step, std::int64_t total,
                           const std::string& header) {
  text_log_.open(file, resume ? std::ios::app : std::ios::trunc);
  last_log_time_ = Clock::now();
  last_log_step_ = resume ? step : 0;
  if (!text_log_) return;
  if (resume)
    text_log_ << "# resumed at step " << step << " of " << total << "\n";
  else
    text_log_ << header << "\n";
}

void RunLog::text_log_line(std::int64_t step, const std::vector<double>& means) {
  if (!text_log_) return;
  const double energy = means[0], excess_area = means[1], vertex_acceptance = means[2],
               flip_acceptance = means[3];
  const double since = seconds_since(last_log_time_);
  const double rate = since > 0 && step > last_log_step_ ? (step - last_log_step_) / since : 0;
  last_log_time_ = Clock::now();
  last_log_step_ = step;
  text_log_ << step << ' ' << std::setprecision(10) << energy << ' ' << excess_area << ' '
            << std::setprecision(4) << vertex_acceptance << ' ' << flip_acceptance << ' '
            << std::setprecision(4) << rate << '\n'
            << std::flush;
}

}  // namespace memtube
