#pragma once
namespace memtube {
// Parses the command line and runs the chosen subcommand; returns the process exit code.
int cli_main(int argc, char** argv);
}  // namespace memtube
