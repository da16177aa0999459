// SPDX-License-Identifier: GPL-3.0-or-later
// Joining the processes an MPI launcher started, or running alone (process_group_launch.h).
#include <sml/internal/process_group_launch.h>

#include <cstdlib>
#include <stdexcept>

namespace sml::internal {

#ifdef SML_WITH_MPI
// mpi_process_group.cpp
std::shared_ptr<Process_group> start_mpi_world_group(int& argc, char**& argv);
void end_mpi_world_group(bool finalize);
#endif

bool started_by_mpi_launcher()
{
  return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr || std::getenv("PMIX_RANK") != nullptr;
}

bool mpi_engine_built()
{
#ifdef SML_WITH_MPI
  return true;
#else
  return false;
#endif
}

std::shared_ptr<Process_group> join_launched_processes(int& argc, char**& argv)
{
  if (!started_by_mpi_launcher()) return nullptr;
#ifdef SML_WITH_MPI
  std::shared_ptr<Process_group> group = start_mpi_world_group(argc, argv);
  set_current_process_group(group);
  return group;
#else
  (void)argc;
  (void)argv;
  throw std::runtime_error("started by an MPI launcher (OMPI_COMM_WORLD_SIZE or PMIX_RANK is set) but this sml was "
                           "built without MPI (CMake option SML_MPI); every process would run the whole job and "
                           "write the same files: rebuild with libopenmpi-dev installed, or run sml without mpirun");
#endif
}

void leave_launched_processes(bool success)
{
#ifdef SML_WITH_MPI
  set_current_process_group(nullptr);
  end_mpi_world_group(success);
#else
  (void)success;
#endif
}

} // namespace sml::internal
