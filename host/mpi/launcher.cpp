#include <cstdlib>
#include <string>

#include "memtube/mpi_session.hpp"

namespace memtube {

namespace {

const char* first_set(std::initializer_list<const char*> names) {
  for (const char* name : names)
    if (const char* value = std::getenv(name)) return value;
  return nullptr;
}

}  // namespace

bool launched_by_mpi() {
  return first_set({"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMI_RANK", "PMIX_RANK", "MPI_LOCALNRANKS"}) !=
         nullptr;
}

int launcher_rank_count() {
  // SLURM_STEP_NUM_TASKS exists inside `srun` steps only (SLURM_NTASKS is set in the whole batch
  // script, where a plain memtube command is one process).
  const char* size = first_set({"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "SLURM_STEP_NUM_TASKS"});
  if (!size) return 1;
  const int n = std::atoi(size);
  return n > 0 ? n : 1;
}

}  // namespace memtube
