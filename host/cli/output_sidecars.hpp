#pragma once
// The files a run writes next to its results file (docs/output.md): the lock and the temporary
// image, the text log, the XDMF index, the snapshot folder. A run creates, replaces or removes
// only those it can tell are its own; anything else in their place is refused before any work
// (docs/cli.md, "files a run owns"). Pure C++.
#include <string>

namespace memtube {

// Throws PathError (output_guard.hpp) when a sidecar of `output` is a symbolic link, is the config
// itself, or exists and is not something memtube wrote: a lock holding anything but a pid, a
// temporary image that is neither empty nor an HDF5 image (a kill mid-write leaves a partial one), a
// non-empty log without memtube's header line, a non-empty XDMF file without memtube's header, a snapshot
// folder holding anything but step_<12 digits>.h5 files; a sidecar with another hard link; a
// snapshot file that the results file at `output` does not list (a run that continues or, with
// --force, replaces its own, `continuing`, may also meet the HDF5 snapshots a kill left after the
// last checkpoint); and an output whose
// sidecars are those of another results file in its folder (r.h5 and r.hdf5 share r.log).
void check_output_sidecars(const std::string& output, const std::string& config_path, bool continuing);

}  // namespace memtube
