#pragma once
namespace memtube {
class MpiSession;
// Parses the command line and runs the chosen subcommand; returns the process exit code.
int cli_main(int argc, char** argv, MpiSession& mpi);
}  // namespace memtube
