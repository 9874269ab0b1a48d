#include <exception>
#include <iostream>
#include <memory>

#include "cli.hpp"
#include "memtube/mpi_session.hpp"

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
