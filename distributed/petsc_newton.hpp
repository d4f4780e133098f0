#pragma once
/// \file The static Newton solve on MPI ranks with PETSc (the HMPS_MPI build): the particles
/// split into slabs (partition.hpp), each rank's force and tangent passes on its local model,
/// halo displacements by a PETSc scatter, conjugate gradients by PETSc's KSP with the tangent as
/// a shell matrix. PETSc's headers stay in petsc_newton.cpp.

#include "solver/model.hpp"
#include "solver/newton.hpp"
#include "solver/state.hpp"
#include "world.hpp"

namespace hmps::distributed {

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
