#include "host/run/run_state.hpp"

#include "memtube/geometry.hpp"

namespace memtube {

const HostGeometry& StepContext::geometry() {
  if (!geometry_)
    geometry_ = std::make_unique<HostGeometry>(download_geometry(run.exec, run.sampler->batch()));
  return *geometry_;
}

const HostConfigurations& StepContext::configurations() {
  if (!configurations_)
    configurations_ =
        std::make_unique<HostConfigurations>(download_configurations(run.exec, run.sampler->batch()));
  return *configurations_;
}

void StepContext::sum_energies() {
  sum_replica_energies(run.exec, run.sampler->batch());
  geometry_.reset();
}

void StepContext::geometry_recomputed() { geometry_.reset(); }

void StepContext::batch_changed() {
  geometry_.reset();
  configurations_.reset();
}

}  // namespace memtube
