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

// Threads per replica team on a host backend: `requested`, or (0) the threads the replicas leave
// over, concurrency / replicas, at least 1 and at most the concurrency.
inline int host_team_size(int concurrency, int replicas, int requested) {
  const int size = requested > 0 ? requested : concurrency / (replicas > 0 ? replicas : 1);
  return size < 1 ? 1 : (size > concurrency ? concurrency : size);
}

// Threads of the team of one replica: on host backends host_team_size (one per replica when the
// replicas fill the threads), a warp on CUDA. The team size never changes the trajectory.
template <class ExecutionSpace>
int replica_team_threads(const ExecutionSpace& exec, int replicas, int team_size = 0) {
#if defined(KOKKOS_ENABLE_CUDA)
  if constexpr (std::is_same_v<ExecutionSpace, Kokkos::Cuda>) return 32;
#endif
  return host_team_size(exec.concurrency(), replicas, team_size);
}

// One team per replica, whose threads share the same-colour cells.
template <class ExecutionSpace>
Kokkos::TeamPolicy<ExecutionSpace> replica_team_policy(const ExecutionSpace& exec, int replicas,
                                                       int team_size = 0) {
  return Kokkos::TeamPolicy<ExecutionSpace>(exec, replicas, replica_team_threads(exec, replicas, team_size));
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
