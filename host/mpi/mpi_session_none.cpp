// MpiSession of a build without MPI: always one process.
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "memtube/mpi_session.hpp"

namespace memtube {

MpiSession::MpiSession(int&, char**&) : communicator_(single_process_communicator()) {
  if (launcher_rank_count() > 1)
    throw std::runtime_error(
        "started as one of " + std::to_string(launcher_rank_count()) +
        " MPI ranks, but this memtube was built without MPI (every rank would run the "
        "whole sweep into the same file); rebuild with MPI (scripts/setup.sh installs it)");
}

MpiSession::~MpiSession() = default;

void MpiSession::abort(int code) { std::exit(code); }

bool mpi_enabled() { return false; }

}  // namespace memtube
