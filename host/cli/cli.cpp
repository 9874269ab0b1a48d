#include "cli.hpp"

#include "output_guard.hpp"
#include "output_sidecars.hpp"

#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <exception>
#include <functional>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>

#include "memtube/analyze.hpp"
#include "memtube/atomic_file.hpp"
#include "memtube/byte_codec.hpp"
#include "memtube/convergence_advice.hpp"
#include "memtube/mpi_session.hpp"
#include "memtube/results_file.hpp"
#include "memtube/results_summary.hpp"
#include "memtube/run_config.hpp"
#include "memtube/run_driver.hpp"
#include "memtube/runtime.hpp"
#include "memtube/staged_results.hpp"

namespace memtube {

namespace {

// Exit codes (docs/cli.md).
constexpr int kExitSuccess = 0;
constexpr int kExitFailure = 1;      // the run or the self-check failed
constexpr int kExitBadInput = 2;     // bad command line, config or file
constexpr int kExitInterrupted = 3;  // stopped by SIGINT/SIGTERM after writing a checkpoint

// Which command the signals serve: 0 before the command line is parsed, 1 for `run` (a signal
// stops it at the next step boundary with a checkpoint), 2 for every other command (the signal's
// default action). A signal before the choice is held and served once the choice is made.
std::atomic<int> signal_mode{0};
volatile std::sig_atomic_t pending_signal = 0;

extern "C" void on_signal(int number) {
  const int mode = signal_mode.load();
  if (mode == 1) {
    request_stop();
  } else if (mode == 2) {
    std::signal(number, SIG_DFL);
    std::raise(number);
  } else {
    pending_signal = number;
  }
}

void serve_signals_for(int mode) {
  signal_mode.store(mode);
  const int pending = pending_signal;
  if (pending == 0) return;
  if (mode == 1) {
    request_stop();
  } else {
    std::signal(pending, SIG_DFL);
    std::raise(pending);
  }
}

// More host threads than this is a typo, not a machine (Kokkos would abort inside its setup).
int thread_limit() { return 4 * static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

// Why a --threads value is refused ("" when it is fine); every command that takes it asks this.
std::string thread_refusal(int threads) {
  if (threads <= thread_limit()) return "";
  return "--threads " + std::to_string(threads) + ": more than 4 x the " +
         std::to_string(std::max(1u, std::thread::hardware_concurrency())) +
         " hardware threads of this machine";
}

// Discards what non-root MPI ranks would print a second time.
std::ostream& quiet_stream() {
  static std::ostream sink(nullptr);
  return sink;
}

// The first non-empty message of any rank (in rank order), known to every rank.
std::string first_message(RunCommunicator& comm, const std::string& mine) {
  if (comm.size() == 1) return mine;
  ByteWriter out;
  out.put_string(mine);
  for (const Bytes& b : comm.all_gather(out.bytes())) {
    ByteReader in(b);
    const std::string message = in.get_string();
    if (!message.empty()) return message;
  }
  return {};
}

int run_command(const std::string& config_path, const std::string& output, bool resume, bool force,
                std::int64_t extend, int threads, MpiSession& mpi) {
  RunCommunicator& comm = mpi.communicator();
  const bool root = comm.rank() == 0;
  // Errors are printed once, by rank 0, and every rank exits with the same code.
  std::ostream& err = root ? std::cerr : quiet_stream();
  RunConfig config;
  std::unique_ptr<OutputLock> lock;
  std::string refusal;
  try {
    require_regular_file(config_path, "config file");
    config = load_run_config(config_path);
    if (!thread_refusal(threads).empty()) throw PathError(thread_refusal(threads));
    check_host_memory(config, physical_memory_bytes(), comm.size(), mpi.local_size());
    const std::string out = output.empty() ? config.output.file : output;
    // Rank 0 owns the results file and its lock.
    if (root) {
      const FolderSetupLock folder_lock(out);
      check_output_path(out, config_path, resume || extend > 0, force);
      check_output_sidecars(out, config_path, resume || extend > 0 || force);
      lock = std::make_unique<OutputLock>(out);
    }
  } catch (const ConfigError& error) {
    refusal = error.what();
  } catch (const PathError& error) {
    refusal = error.what();
  }
  refusal = first_message(comm, refusal);
  if (!refusal.empty()) {
    err << "memtube run: " << printable(refusal) << "\n";
    return kExitBadInput;
  }
  RunOptions options;
  options.output_file = output;
  options.resume = resume || extend > 0;
  options.extend_steps = extend;
  options.ranks_on_node = mpi.local_size();
  options.progress = root && isatty(STDERR_FILENO) != 0;
  options.log = root ? &std::cerr : nullptr;
  if (comm.size() > 1) options.communicator = &comm;
  try {
    KokkosRuntime runtime(threads, mpi.local_rank());
    const RunSummary summary = run_simulation(config, options);
    err << "memtube run: " << (summary.completed ? "completed" : "interrupted") << " at step "
        << summary.last_step << " in " << summary.wall_seconds << " s (MC " << summary.sampling_seconds
        << " s";
    // Operations under a millisecond in all are left out of the line (the markers, say).
    for (const auto& [name, seconds] : summary.operation_seconds)
      if (seconds >= 1e-3) err << ", " << name << " " << std::setprecision(3) << seconds << " s";
    err << "); results in " << summary.output_file << "\n";
    if (root) {
      try {
        const RunRecord record = read_results_file(summary.output_file);
        err << describe_convergence_advice(convergence_advice(record), config_path, summary.output_file,
                                           record.chain.step < record.total_steps);
      } catch (const std::exception& error) {
        err << "memtube run: no convergence summary (" << printable(error.what()) << ")\n";
      }
    }
    return summary.interrupted ? kExitInterrupted : kExitSuccess;
  } catch (const ConfigError& error) {
    err << "memtube run: " << printable(error.what()) << "\n";
    return kExitBadInput;
  } catch (const RunFailure& error) {
    err << "memtube run: failed: " << printable(error.what()) << "\n";
    return kExitFailure;
  } catch (const std::exception& error) {
    err << "memtube run: " << printable(error.what()) << "\n";
    return kExitFailure;
  }
}

}  // namespace

void install_signal_handlers() {
  // The stop signals (the launcher, host/cli/launcher.c, blocks the same three). Open MPI's mpirun
  // passes SIGUSR1 on to every rank without killing them afterwards (docs/mpi.md).
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  for (const int number : {SIGINT, SIGTERM, SIGUSR1}) {
    std::signal(number, on_signal);
    sigaddset(&stop_signals, number);
  }
  // A file-size limit (ulimit -f) then fails the write with EFBIG: the full-disk path, exit 1.
  std::signal(SIGXFSZ, SIG_IGN);
  // The launcher started this program with the stop signals blocked; now that they have a
  // handler, a signal held since then is delivered to it.
  sigprocmask(SIG_UNBLOCK, &stop_signals, nullptr);
}

namespace {

// Option validators that refuse NaN too (CLI11's PositiveNumber lets "nan" through), and
// integers in decimal only (CLI11 would read "0x10" as 16 and "010" as 8).
struct Validators {
  CLI::Validator finite_positive, finite_number, decimal_integer;
  std::function<CLI::Validator(double, double)> finite_range;
};

Validators option_validators() {
  // The whole text must be the number: "" and "1x" are refused, not read as 0 and 1.
  const auto number_of = [](const std::string& text, double& v) {
    char* end = nullptr;
    v = std::strtod(text.c_str(), &end);
    // Decimal only: strtod also reads hexadecimal ("0x10" = 16), which no user means here.
    return !text.empty() && end == text.c_str() + text.size() && std::isfinite(v) &&
           text.find_first_of("xX") == std::string::npos;
  };
  const CLI::Validator finite_positive(
      [number_of](std::string& text) {
        double v = 0;
        return number_of(text, v) && v > 0 ? std::string()
                                           : "Value \"" + text + "\" is not a finite number > 0";
      },
      "POSITIVE");
  const CLI::Validator finite_number(
      [number_of](std::string& text) {
        double v = 0;
        return number_of(text, v) ? std::string() : "Value \"" + text + "\" is not a finite number";
      },
      "NUMBER");
  // Integers in decimal: CLI11 would read "0x10" as 16 and "010" as 8.
  const CLI::Validator decimal_integer(
      [](std::string& text) {
        std::size_t first = text.find_first_not_of(" \t");
        if (first != std::string::npos && (text[first] == '+' || text[first] == '-')) ++first;
        const bool digits = first != std::string::npos && first < text.size() &&
                            text.find_first_not_of("0123456789", first) == std::string::npos;
        const bool leading_zero = digits && text[first] == '0' && text.size() - first > 1;
        return digits && !leading_zero ? std::string() : "Value \"" + text + "\" is not a decimal integer";
      },
      "INTEGER");
  const auto finite_range = [number_of](double low, double high) {
    return CLI::Validator(
        [number_of, low, high](std::string& text) {
          double v = 0;
          std::ostringstream range;
          range << "[" << low << ", " << high << "]";
          return number_of(text, v) && v >= low && v <= high
                     ? std::string()
                     : "Value \"" + text + "\" is not a number in " + range.str();
        },
        "NUMBER");
  };
  return {finite_positive, finite_number, decimal_integer, finite_range};
}

struct RunArguments {
  std::string config_path, output;
  bool resume = false, force = false;
  int threads = 0;
  std::int64_t extend = 0;
};

CLI::App* add_run_command(CLI::App& app, const Validators& v, RunArguments& a) {
  auto* run = app.add_subcommand("run", "Run the sweep a TOML config describes (docs/config.md)");
  run->add_option("CONFIG", a.config_path, "TOML run config")->required();
  run->add_option("--output,-o", a.output, "Results file (default: the config's output.file)");
  auto* resume_flag =
      run->add_flag("--resume", a.resume, "Continue the run from the checkpoint in the results file");
  auto* force_flag =
      run->add_flag("--force", a.force, "Replace an existing results file (a fresh run; refused without it)");
  force_flag->excludes(resume_flag);
  run->add_option("--extend", a.extend,
                  "Continue a completed or interrupted run by this many more steps (implies --resume)")
      ->check(v.decimal_integer)
      ->check(CLI::Range(std::int64_t(1), kMaxRunSteps))
      ->excludes(force_flag);
  run->add_option("--threads", a.threads, "Host threads for the OpenMP backend (default: Kokkos' choice)")
      ->check(v.decimal_integer)
      ->check(CLI::Range(0, 1 << 16));

  return run;
}

CLI::App* add_analyze_command(CLI::App& app, const Validators& v, std::string& path,
                              AnalyzeOptions& options) {
  auto* analyze =
      app.add_subcommand("analyze", "The paper's tables from a results file, as CSV (docs/analysis.md)");
  analyze->add_option("RESULTS", path, "memtube results file (.h5)")->required();
  analyze->add_option("--out", options.out_dir, "Folder for the CSV tables (default: .)");
  analyze->add_option("--q-max", options.fit_q_max, "Largest |q| of the kappa, sigma fits (1/a0)")
      ->check(v.finite_positive);
  analyze->add_option("--bin-width", options.spectrum_bin_width, "|q| bin width of the spectrum (1/a0)")
      ->check(v.finite_positive);
  analyze->add_option("--tube-cut", options.tube_cut, "H threshold of tubule vertices (1/a0)")
      ->check(v.finite_number);
  analyze->add_option("--tube-min-size", options.tube_min_size, "Vertices of the smallest tubule")
      ->check(v.decimal_integer)
      ->check(CLI::Range(1, 1 << 30));
  analyze
      ->add_option("--staged-from", options.staged_from,
                   "Staged estimates from the samples after this step (default: the production start)")
      ->check(v.decimal_integer)
      ->check(CLI::Range(std::int64_t(0), kMaxRunSteps));
  analyze
      ->add_option("--staged-until", options.staged_until,
                   "Staged estimates from the samples up to this step (default: the last)")
      ->check(v.decimal_integer)
      ->check(CLI::Range(std::int64_t(1), kMaxRunSteps));

  return analyze;
}

struct InfoArguments {
  std::string results_path;
  int threads = 0;
  int nx = 30, ny = 30;
  double link_length = 1.3;
  CLI::Option* file = nullptr;
};

CLI::App* add_info_command(CLI::App& app, const Validators& v, InfoArguments& a) {
  auto* info =
      app.add_subcommand("info", "What a results file holds, or (without FILE) the build and a self-check");
  a.file = info->add_option("FILE", a.results_path, "memtube results file (.h5)");
  info->add_option("--threads", a.threads, "Host threads for the OpenMP backend (default: Kokkos' choice)")
      ->check(v.decimal_integer)
      ->check(CLI::Range(0, 1 << 16));
  // At most 1000 x 1000 (about 0.5 GB): the self-check builds and measures every vertex at once.
  info->add_option("--nx", a.nx, "Self-check lattice vertices per row")
      ->check(v.decimal_integer)
      ->check(CLI::Range(3, 1000));
  info->add_option("--ny", a.ny, "Self-check lattice rows (even)")
      ->check(v.decimal_integer)
      ->check(CLI::Range(4, 1000));
  info->add_option("--link-length", a.link_length, "Self-check link length l in a0, in (1, sqrt 3)")
      ->check(v.finite_range(1.0000001, 1.7320508));

  return info;
}

int analyze_command(const std::string& path, const AnalyzeOptions& options) {
  try {
    const AnalyzeReport report = analyze_results(path, options);
    std::cout << report.summary;
    for (const auto& file : report.files) std::cout << "  wrote " << file << "\n";
    return kExitSuccess;
  } catch (const FileWriteError& error) {
    std::cerr << "memtube analyze: " << printable(error.what()) << "\n";
    return kExitFailure;
  } catch (const std::exception& error) {
    std::cerr << "memtube analyze: " << printable(error.what()) << "\n";
    return kExitBadInput;
  }
}

int info_command(const InfoArguments& a) {
  if (!thread_refusal(a.threads).empty()) {
    std::cerr << "memtube info: " << thread_refusal(a.threads) << "\n";
    return kExitBadInput;
  }
  if (a.file->count() > 0 && a.results_path.empty()) {
    std::cerr << "memtube info: an empty FILE name (give a results file, or no FILE for the self-check)\n";
    return kExitBadInput;
  }
  if (!a.results_path.empty()) {
    try {
      const RunRecord record = read_results_file(a.results_path);
      std::cout << describe_results_file(record, a.results_path) << describe_staged(record);
      return kExitSuccess;
    } catch (const std::exception& error) {
      std::cerr << "memtube info: " << printable(error.what()) << "\n";
      return kExitBadInput;
    }
  }
  if (a.ny % 2 != 0) {
    std::cerr << "memtube info: --ny must be even (got " << a.ny << ")\n";
    return kExitBadInput;
  }
  try {
    KokkosRuntime runtime(a.threads);
    std::cout << version_string() << "\ndefault backend: " << default_backend_name() << " (concurrency "
              << default_backend_concurrency() << ")\n";
    std::string report;
    const bool ok = run_self_check(a.nx, a.ny, a.link_length, report);
    std::cout << report << (ok ? "self-check passed\n" : "self-check FAILED\n");
    return ok ? kExitSuccess : kExitFailure;
  } catch (const std::exception& error) {
    std::cerr << "memtube info: " << printable(error.what()) << "\n";
    return kExitFailure;
  }
}

}  // namespace

int cli_main(int argc, char** argv, MpiSession& mpi) {
  const bool root = mpi.rank() == 0;
  const Validators validators = option_validators();
  CLI::App app{"memtube: Monte Carlo sampler for membranes remodelled by curvature-inducing proteins"};
  app.require_subcommand(0, 1);
  bool show_version = false;
  app.add_flag("--version", show_version, "Print the version and the Kokkos backends, then exit");
  RunArguments run_arguments;
  CLI::App* run = add_run_command(app, validators, run_arguments);
  std::string analyze_path;
  AnalyzeOptions analyze_options;
  CLI::App* analyze = add_analyze_command(app, validators, analyze_path, analyze_options);
  InfoArguments info_arguments;
  CLI::App* info = add_info_command(app, validators, info_arguments);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    serve_signals_for(2);
    // --help prints its page; an error is one line (CLI11 adds a second, "Run with --help").
    if (error.get_exit_code() == 0)
      return root ? app.exit(error) : app.exit(error, quiet_stream(), quiet_stream());
    if (root) std::cerr << "memtube: " << printable(error.what()) << " (memtube --help lists the options)\n";
    return kExitBadInput;
  }
  if (*run && run->count("--output") > 0 && run_arguments.output.empty()) {
    if (root)
      std::cerr << "memtube run: --output '': give a file name (or leave --output out for output.file)\n";
    return kExitBadInput;
  }
  if (show_version) {
    if (root) std::cout << version_string() << (mpi_enabled() ? " with MPI" : "") << "\n";
    return kExitSuccess;
  }
  serve_signals_for(*run ? 1 : 2);
  if (*run) {
    const RunArguments& a = run_arguments;
    return run_command(a.config_path, a.output, a.resume, a.force, a.extend, a.threads, mpi);
  }
  // Everything but `run` is one process's work: under an MPI launcher rank 0 does it.
  if (!root) return kExitSuccess;
  if (*analyze) return analyze_command(analyze_path, analyze_options);
  if (*info) return info_command(info_arguments);
  std::cout << app.help();
  return kExitSuccess;
}

}  // namespace memtube
