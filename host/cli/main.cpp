#include <exception>
#include <iostream>
#include <memory>

#include "cli.hpp"
#include "memtube/mpi_session.hpp"

// Signals are caught before main, as soon as the loader has mapped the libraries and run their
// constructors; until then the `memtube` launcher (host/cli/launcher.c) keeps them blocked.
__attribute__((constructor)) static void catch_signals_early() { memtube::install_signal_handlers(); }

int main(int argc, char** argv) {
  std::unique_ptr<memtube::MpiSession> mpi;
  try {
    mpi = std::make_unique<memtube::MpiSession>(argc, argv);
  } catch (const std::exception& error) {
    std::cerr << "memtube: " << error.what() << "\n";
    return 2;
  }
  return memtube::cli_main(argc, argv, *mpi);
}
