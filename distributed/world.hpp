#pragma once
/// \file The MPI run a process belongs to, in every build: with HMPS_MPI the PETSc session
/// (petsc_newton.cpp), without it a world of one rank (world_serial.cpp), so that the
/// command line needs no build switches.

#include "solver/newton.hpp"

namespace hmps::distributed {

/// This process's place in the MPI run.
struct World {
  bool active = false;  ///< started by an MPI launcher and PETSc initialised
  int rank = 0;         ///< rank in PETSC_COMM_WORLD
  int size = 1;         ///< number of ranks
};

/// PETSc (and MPI) for the process's lifetime, when the build has HMPS_MPI and the process was
/// started by an MPI launcher (mpirun, mpiexec, srun: their environment variables); otherwise
/// nothing, and the run is serial.
class Session {
 public:
  Session();
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
};

/// The world of the running Session (inactive without one).
World world();

/// OpenMP threads a rank takes by default: the cores over the ranks, at least 1.
int threads_per_rank();

/// Ends every rank of the run with `code` (MPI_Abort; without MPI, std::exit): for a failure on
/// one rank, which the others would otherwise wait for in the next collective call.
[[noreturn]] void abort_world(int code);

/// The static solve of this world: the distributed Newton solve (solve_newton_distributed in
/// petsc_newton.hpp) in an active MPI session, else empty (the serial solve_newton).
solver::StaticSolve static_solve();

}  // namespace hmps::distributed
