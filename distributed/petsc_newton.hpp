#pragma once
/// \file The static Newton solve on MPI ranks with PETSc (the HMPS_MPI build): the particles
/// split into slabs (partition.hpp), each rank's force and tangent passes on its local model,
/// halo displacements by a PETSc scatter, conjugate gradients by PETSc's KSP with the tangent as
/// a shell matrix. PETSc's headers stay in petsc_newton.cpp.

#include "solver/model.hpp"
#include "solver/newton.hpp"
#include "solver/state.hpp"

namespace hmps::distributed {

/// This process's place in the MPI run.
struct World {
  bool active = false;  ///< started by an MPI launcher and PETSc initialised
  int rank = 0;         ///< rank in PETSC_COMM_WORLD
  int size = 1;         ///< number of ranks
};

/// PETSc (and MPI) for the process's lifetime, when it was started by an MPI launcher (mpirun,
/// mpiexec, srun: their environment variables); otherwise nothing, and the run is serial.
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

/// Ends every rank of the run with `code` (MPI_Abort): for a failure on one rank, which the
/// others would otherwise wait for in the next collective call.
[[noreturn]] void abort_world(int code);

/// solver::solve_newton over the ranks of the Session: the same equilibrium V f(u) + f_ext = 0
/// (or the linear one), the same forcing terms, line search and stopping rule, with the global
/// residual norm. Collective: every rank calls it with the same whole `model` (built on every
/// rank). The CG preconditioner: with options.preconditioner multigrid, additive Schwarz over
/// the local models (each rank's solver::Multigrid V-cycle on its owned particles and halo, the
/// corrections summed), where every local model is large and stabilised enough for multigrid
/// as a serial model would be (MultigridOptions::min_particles, min_stabilisation); else
/// block Jacobi. On return every rank's state.u is the whole solution and state's stresses are
/// those of it.
solver::StaticResult solve_newton_distributed(const solver::Model& model, solver::State& state,
                                              const solver::NewtonOptions& options,
                                              solver::NewtonStats* stats = nullptr);

}  // namespace hmps::distributed
