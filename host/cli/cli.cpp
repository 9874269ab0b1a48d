#include "cli.hpp"

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "memtube/runtime.hpp"

namespace memtube {

// Exit codes (docs/cli.md): 0 success, 1 runtime failure, 2 bad command line or input.
int cli_main(int argc, char** argv) {
  CLI::App app{"memtube: Monte Carlo sampler for membranes remodelled by curvature-inducing proteins"};
  app.require_subcommand(0, 1);
  bool show_version = false;
  app.add_flag("--version", show_version, "Print the version and the Kokkos backends, then exit");

  auto* info = app.add_subcommand("info", "Build configuration and a self-check of lattice and geometry");
  int threads = 0;
  int nx = 30, ny = 30;
  double link_length = 1.3;
  info->add_option("--threads", threads, "Host threads for the OpenMP backend (default: Kokkos' choice)")
      ->check(CLI::NonNegativeNumber);
  info->add_option("--nx", nx, "Lattice vertices per row")->check(CLI::Range(3, 10000));
  info->add_option("--ny", ny, "Lattice rows (even)")->check(CLI::Range(4, 10000));
  info->add_option("--link-length", link_length, "Lattice link length l in a0, in (1, sqrt 3)")
      ->check(CLI::Range(1.0000001, 1.7320508));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return app.exit(error) == 0 ? 0 : 2;
  }
  if (show_version) {
    std::cout << version_string() << "\n";
    return 0;
  }
  if (*info) {
    if (ny % 2 != 0) {
      std::cerr << "memtube info: --ny must be even (got " << ny << ")\n";
      return 2;
    }
    try {
      KokkosRuntime runtime(threads);
      std::cout << version_string() << "\ndefault backend: " << default_backend_name() << " (concurrency "
                << default_backend_concurrency() << ")\n";
      std::string report;
      const bool ok = run_self_check(nx, ny, link_length, report);
      std::cout << report << (ok ? "self-check passed\n" : "self-check FAILED\n");
      return ok ? 0 : 1;
    } catch (const std::exception& error) {
      std::cerr << "memtube info: " << error.what() << "\n";
      return 1;
    }
  }
  std::cout << app.help();
  return 0;
}

}  // namespace memtube
