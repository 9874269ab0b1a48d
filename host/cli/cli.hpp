#pragma once
namespace memtube {
class MpiSession;
// Parses the command line and runs the chosen subcommand; returns the process exit code.
int cli_main(int argc, char** argv, MpiSession& mpi);
// Called first in main: SIGINT, SIGTERM and SIGUSR1 are caught from then on (one that arrives
// before `run` starts stops the run at its first step boundary, with a checkpoint and exit 3; for
// every other command they act as by default), and SIGXFSZ is ignored, so a file-size limit fails
// the write like a full disk (exit 1, one line) instead of killing the process.
void install_signal_handlers();
}  // namespace memtube
