#include "cli.hpp"

int main(int argc, char** argv) { return memtube::cli_main(argc, argv); }
