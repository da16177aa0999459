// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_INTERNAL_PROCESS_GROUP_LAUNCH_H
#define SML_INTERNAL_PROCESS_GROUP_LAUNCH_H

/// \file process_group_launch.h
/// Internal: how a program joins the processes `mpirun` started, and leaves
/// them (doc/scale_out.md, "MPI"). Not part of the stable API.

#include <sml/internal/process_group.h>

#include <memory>

namespace sml::internal {

/// Whether this process was started by an MPI launcher: OpenMPI's `mpirun`
/// sets OMPI_COMM_WORLD_SIZE, Slurm's `srun --mpi=pmix` sets PMIX_RANK.
bool started_by_mpi_launcher();

/// Whether this build has the MPI engine (CMake option SML_MPI).
bool mpi_engine_built();

/// When started_by_mpi_launcher(): initialises MPI (MPI_THREAD_SERIALIZED),
/// installs the world's processes as current_process_group() and returns it;
/// else returns null and initialises nothing, so a plain run is unchanged.
/// \throws std::runtime_error when started by a launcher but this build has no
/// MPI engine (every process would run the whole job and write the same files),
/// or when MPI cannot give the thread level the data term needs
std::shared_ptr<Process_group> join_launched_processes(int& argc, char**& argv);

/// Ends the group that join_launched_processes() started. `success`: every
/// process got here, MPI is finalised (collective). Not `success` (this process
/// failed): MPI is left without finalising, since the other processes may be
/// waiting in a collective that this one will never join; the launcher then
/// ends them when this process exits non-zero. No effect without a group.
void leave_launched_processes(bool success);

} // namespace sml::internal

#endif // SML_INTERNAL_PROCESS_GROUP_LAUNCH_H
