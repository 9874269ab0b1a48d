#pragma once
// The one place that knows which Kokkos backends this build has. Host algorithms are templates
// over the execution space, instantiated here for every enabled backend.
#include <Kokkos_Core.hpp>
#include <tuple>
#include <type_traits>

namespace memtube {

using EnabledExecutionSpaces = std::tuple<Kokkos::Serial
#if defined(KOKKOS_ENABLE_OPENMP)
                                          ,
                                          Kokkos::OpenMP
#endif
#if defined(KOKKOS_ENABLE_CUDA)
                                          ,
                                          Kokkos::Cuda
#endif
                                          >;

// One team per replica: a single thread on host backends (replicas give the parallelism and the
// cell order inside a replica stays sequential), a warp-sized team over cells on CUDA.
template <class ExecutionSpace>
Kokkos::TeamPolicy<ExecutionSpace> replica_team_policy(const ExecutionSpace& exec, int replicas) {
#if defined(KOKKOS_ENABLE_CUDA)
  if constexpr (std::is_same_v<ExecutionSpace, Kokkos::Cuda>) {
    return Kokkos::TeamPolicy<ExecutionSpace>(exec, replicas, 32);
  }
#endif
  return Kokkos::TeamPolicy<ExecutionSpace>(exec, replicas, 1);
}

}  // namespace memtube

// MEMTUBE_INSTANTIATE(MACRO) expands MACRO(space) for every enabled execution space.
#if defined(KOKKOS_ENABLE_OPENMP)
#define MEMTUBE_INSTANTIATE_OPENMP(MACRO) MACRO(Kokkos::OpenMP)
#else
#define MEMTUBE_INSTANTIATE_OPENMP(MACRO)
#endif
#if defined(KOKKOS_ENABLE_CUDA)
#define MEMTUBE_INSTANTIATE_CUDA(MACRO) MACRO(Kokkos::Cuda)
#else
#define MEMTUBE_INSTANTIATE_CUDA(MACRO)
#endif
#define MEMTUBE_INSTANTIATE(MACRO) \
  MACRO(Kokkos::Serial)            \
  MEMTUBE_INSTANTIATE_OPENMP(MACRO) MEMTUBE_INSTANTIATE_CUDA(MACRO)
