#include "petsc_newton.hpp"

#include <omp.h>
#include <petscksp.h>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

#include "partition.hpp"
#include "solver/block_jacobi.hpp"
#include "solver/kernels.hpp"
#include "solver/multigrid.hpp"

namespace hmps::distributed {

using solver::Model;
using solver::State;

namespace {

World g_world;

void check(PetscErrorCode e, const char* what) {
  if (e != 0)
    throw std::runtime_error(std::string("PETSc: ") + what + " failed (error " +
                             std::to_string(static_cast<int>(e)) + ")");
}

// a PETSc callback's body: an exception must not unwind through PETSc's C frames, so it becomes
// an error code (KSPSolve then fails, and check() reports it)
template <class F>
PetscErrorCode guarded(F&& body) {
  try {
    body();
    return 0;
  } catch (...) {
    return PETSC_ERR_LIB;
  }
}

bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

// one rank's share: its local model, the scatter of the halo, the work arrays
struct Rank {
  Part part;
  int owned = 0;                // particles owned here
  State st;                     // the local state (statics)
  State ref;                    // the reference state (the linear tangent)
  const State* tangent = &ref;  // the state whose tangent the shell matrix applies
  solver::TangentScratch sc;
  Eigen::Matrix3Xd v, out, work;       // local fields [m], [N/m³], scratch, 3×local
  std::vector<solver::SymBlock> minv;  // block-Jacobi inverse blocks of the owned particles
  // the local problem of the Schwarz method: the local model with its halo beyond the rows
  // that equal the whole model's held fixed (a Dirichlet problem, positive definite also where
  // the slab has no support of its own), and its V-cycle
  Model pc_model;
  std::unique_ptr<solver::Multigrid> mg;
  // the coarse space of the two-level Schwarz method: per rank the six rigid motions of its
  // owned particles (zero elsewhere and at fixed components), their Galerkin matrix over all
  // ranks, E = Φᵀ K Φ (6P × 6P, the same on every rank), and its factorisation
  Eigen::Matrix<double, Eigen::Dynamic, 6> phi;  // 3·owned × 6, this rank's columns
  solver::CoarseFactor coarse;
  int ranks = 1, me = 0;
  Eigen::VectorXd cr, cx;        // coarse right-hand side and solution, 6P
  Vec global = nullptr;          // a template of the global layout
  Vec halo = nullptr;            // the local particles' values, sequential
  VecScatter scatter = nullptr;  // global → local

  ~Rank() {
    if (scatter) VecScatterDestroy(&scatter);
    if (halo) VecDestroy(&halo);
    if (global) VecDestroy(&global);
  }

  // the local particles' values of the global vector x into v (3×local)
  void to_local(Vec x, Eigen::Matrix3Xd& into) {
    check(VecScatterBegin(scatter, x, halo, INSERT_VALUES, SCATTER_FORWARD), "VecScatterBegin");
    check(VecScatterEnd(scatter, x, halo, INSERT_VALUES, SCATTER_FORWARD), "VecScatterEnd");
    const PetscScalar* a = nullptr;
    check(VecGetArrayRead(halo, &a), "VecGetArrayRead");
    into = Eigen::Map<const Eigen::Matrix3Xd>(a, 3, part.model.n);
    check(VecRestoreArrayRead(halo, &a), "VecRestoreArrayRead");
  }

  // y (global) ← factor · field's owned columns + load_scale · load, fixed components zero
  void owned_to(const Eigen::Matrix3Xd& field, double factor, double load_scale, Vec y) {
    PetscScalar* a = nullptr;
    check(VecGetArray(y, &a), "VecGetArray");
    const Model& m = part.model;
    for (int t = 0; t < owned; ++t) {
      const int k = part.owned[t];
      for (int c = 0; c < 3; ++c)
        a[3 * t + c] =
            (m.fixed[k] >> c) & 1 ? 0.0 : factor * field(c, k) + load_scale * m.load(c, k);
    }
    check(VecRestoreArray(y, &a), "VecRestoreArray");
  }

  // the fixed components of the owned particles in y set to zero
  void zero_fixed(Vec y) {
    PetscScalar* a = nullptr;
    check(VecGetArray(y, &a), "VecGetArray");
    for (int t = 0; t < owned; ++t)
      for (int c = 0; c < 3; ++c)
        if ((part.model.fixed[part.owned[t]] >> c) & 1) a[3 * t + c] = 0;
    check(VecRestoreArray(y, &a), "VecRestoreArray");
  }
};

PetscErrorCode shell_mult(Mat A, Vec x, Vec y) {
  return guarded([&] {
    Rank* r = nullptr;
    check(MatShellGetContext(A, &r), "MatShellGetContext");
    r->to_local(x, r->v);
    solver::tangent_product(r->part.model, *r->tangent, r->v, r->sc, r->out);
    r->owned_to(r->out, -r->part.model.volume, 0.0, y);
  });
}

// Φ: the rigid motions (three translations, three rotations about the owned particles' centre,
// scaled by their extent) of this rank's owned particles, fixed components zero
void rigid_modes(Rank& r) {
  const Model& m = r.part.model;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int k : r.part.owned) c += m.X.col(k);
  c /= std::max(1, r.owned);
  double ext = m.l0;
  for (int k : r.part.owned) ext = std::max(ext, (m.X.col(k) - c).norm());
  r.phi.setZero(3 * r.owned, 6);
  for (int t = 0; t < r.owned; ++t) {
    const int k = r.part.owned[t];
    const Eigen::Vector3d d = (m.X.col(k) - c) / ext;
    Eigen::Matrix<double, 3, 6> b;
    b << 1, 0, 0, 0, d[2], -d[1],  //
        0, 1, 0, -d[2], 0, d[0],   //
        0, 0, 1, d[1], -d[0], 0;
    for (int q = 0; q < 3; ++q)
      if (!((m.fixed[k] >> q) & 1)) r.phi.row(3 * t + q) = b.row(q);
  }
}

// E = Φᵀ K Φ at the shell matrix's tangent: 6P products K φ, each column's entries gathered
void coarse_matrix(Rank& r, Mat K, Vec work, Vec kphi) {
  const int nc = 6 * r.ranks;
  Eigen::MatrixXd E(nc, nc);
  Eigen::VectorXd column(nc);
  for (int q = 0; q < r.ranks; ++q)
    for (int a = 0; a < 6; ++a) {
      PetscScalar* w = nullptr;
      check(VecGetArray(work, &w), "VecGetArray");
      Eigen::Map<Eigen::VectorXd> wv(w, r.phi.rows());
      if (q == r.me)
        wv = r.phi.col(a);
      else
        wv.setZero();
      check(VecRestoreArray(work, &w), "VecRestoreArray");
      check(MatMult(K, work, kphi), "MatMult");
      const PetscScalar* kp = nullptr;
      check(VecGetArrayRead(kphi, &kp), "VecGetArrayRead");
      const Eigen::Matrix<double, 6, 1> mine =
          r.phi.transpose() * Eigen::Map<const Eigen::VectorXd>(kp, r.phi.rows());
      check(VecRestoreArrayRead(kphi, &kp), "VecRestoreArrayRead");
      MPI_Allgather(mine.data(), 6, MPI_DOUBLE, column.data(), 6, MPI_DOUBLE, PETSC_COMM_WORLD);
      E.col(6 * q + a) = column;
    }
  r.coarse.compute(0.5 * (E + E.transpose()));
  r.cr.resize(nc);
}

// additive Schwarz: every rank's V-cycle on its local model (owned particles and halo) applied to
// the residual's local values, the local corrections summed into their owners' entries,
// y = Σ_r R_rᵀ M_r R_r x (symmetric, as conjugate gradients need)
PetscErrorCode schwarz_apply(PC pc, Vec x, Vec y) {
  return guarded([&] {
    Rank* r = nullptr;
    check(PCShellGetContext(pc, &r), "PCShellGetContext");
    r->to_local(x, r->v);
    solver::zero_fixed(r->pc_model, r->v);
    r->mg->apply(r->v, r->out, r->work);
    solver::zero_fixed(r->pc_model, r->out);
    PetscScalar* a = nullptr;
    check(VecGetArray(r->halo, &a), "VecGetArray");
    Eigen::Map<Eigen::Matrix3Xd>(a, 3, r->part.model.n) = r->out;
    check(VecRestoreArray(r->halo, &a), "VecRestoreArray");
    check(VecSet(y, 0.0), "VecSet");
    check(VecScatterBegin(r->scatter, r->halo, y, ADD_VALUES, SCATTER_REVERSE), "VecScatterBegin");
    check(VecScatterEnd(r->scatter, r->halo, y, ADD_VALUES, SCATTER_REVERSE), "VecScatterEnd");
    r->zero_fixed(y);
    if (r->ranks == 1) return;  // one rank: the V-cycle on the whole model, as TangentCG
    // the coarse correction y += Φ E⁻¹ Φᵀ x
    const PetscScalar* xa = nullptr;
    check(VecGetArrayRead(x, &xa), "VecGetArrayRead");
    const Eigen::Matrix<double, 6, 1> mine =
        r->phi.transpose() * Eigen::Map<const Eigen::VectorXd>(xa, r->phi.rows());
    check(VecRestoreArrayRead(x, &xa), "VecRestoreArrayRead");
    MPI_Allgather(mine.data(), 6, MPI_DOUBLE, r->cr.data(), 6, MPI_DOUBLE, PETSC_COMM_WORLD);
    r->cx = r->coarse.solve(r->cr);
    check(VecGetArray(y, &a), "VecGetArray");
    Eigen::Map<Eigen::VectorXd>(a, r->phi.rows()) += r->phi * r->cx.segment<6>(6 * r->me);
    check(VecRestoreArray(y, &a), "VecRestoreArray");
  });
}

PetscErrorCode block_jacobi_apply(PC pc, Vec x, Vec y) {
  return guarded([&] {
    Rank* r = nullptr;
    check(PCShellGetContext(pc, &r), "PCShellGetContext");
    const PetscScalar* a = nullptr;
    PetscScalar* b = nullptr;
    check(VecGetArrayRead(x, &a), "VecGetArrayRead");
    check(VecGetArray(y, &b), "VecGetArray");
    for (int t = 0; t < r->owned; ++t)
      Eigen::Map<Eigen::Vector3d>(b + 3 * t) =
          r->minv[t] * Eigen::Map<const Eigen::Vector3d>(a + 3 * t);
    check(VecRestoreArrayRead(x, &a), "VecRestoreArrayRead");
    check(VecRestoreArray(y, &b), "VecRestoreArray");
    r->zero_fixed(y);
  });
}

}  // namespace

Session::Session() {
  if (!launched_by_mpi()) return;
  check(PetscInitializeNoArguments(), "PetscInitialize");
  g_world.active = true;
  MPI_Comm_rank(PETSC_COMM_WORLD, &g_world.rank);
  MPI_Comm_size(PETSC_COMM_WORLD, &g_world.size);
}

Session::~Session() {
  if (g_world.active) PetscFinalize();
  g_world = World{};
}

World world() { return g_world; }

int threads_per_rank() { return std::max(1, omp_get_num_procs() / g_world.size); }

void abort_world(int code) {
  MPI_Abort(PETSC_COMM_WORLD, code);
  std::exit(code);
}

solver::StaticSolve static_solve() {
  if (!g_world.active) return {};
  return solve_newton_distributed;
}

solver::StaticResult solve_newton_distributed(const Model& m, State& st,
                                              const solver::NewtonOptions& o,
                                              solver::NewtonStats* stats) {
  if (!g_world.active) throw std::runtime_error("solve_newton_distributed: no MPI session");
  const MPI_Comm comm = PETSC_COMM_WORLD;
  const int P = g_world.size, me = g_world.rank;
  solver::NewtonStats local_stats;
  solver::NewtonStats& ns = stats ? *stats : local_stats;

  // the partition (the same on every rank) and the global numbering: rank-major, the whole
  // model's order within a rank
  const std::vector<int> owners = slab_owners(m, P);
  std::vector<int> count(P, 0), start(P + 1, 0), global_of(m.n);
  for (int i = 0; i < m.n; ++i) global_of[i] = count[owners[i]]++;
  for (int p = 0; p < P; ++p) start[p + 1] = start[p] + count[p];
  for (int i = 0; i < m.n; ++i) global_of[i] += start[owners[i]];

  Rank r;
  r.part = make_part(m, owners, me);
  const Model& lm = r.part.model;
  r.owned = static_cast<int>(r.part.owned.size());
  r.st = solver::make_state(lm, solver::Motion::statics);
  r.v.resize(3, lm.n);
  r.out.resize(3, lm.n);
  // the preconditioner: additive Schwarz with each local model's multigrid where every local
  // model qualifies for it as a serial model would (TangentCG's rule), else block Jacobi
  int multigrid = o.preconditioner == solver::Preconditioner::multigrid &&
                  lm.n >= o.multigrid.min_particles &&
                  lm.stabilisation >= o.multigrid.min_stabilisation;
  MPI_Allreduce(MPI_IN_PLACE, &multigrid, 1, MPI_INT, MPI_MIN, comm);
  r.ranks = P, r.me = me;
  if (multigrid) {
    r.pc_model = lm;
    double lo = INFINITY, hi = -INFINITY;
    for (int k : r.part.owned) lo = std::min(lo, lm.X(0, k)), hi = std::max(hi, lm.X(0, k));
    const double exact = (halo_radii(m) - 1) * m.re;
    for (int k = 0; k < lm.n; ++k)
      if (lm.X(0, k) < lo - exact || lm.X(0, k) > hi + exact)
        r.pc_model.fixed[k] = solver::kFixX | solver::kFixY | solver::kFixZ;
    r.mg = std::make_unique<solver::Multigrid>(r.pc_model, solver::block_jacobi_inverse(r.pc_model),
                                               o.multigrid);
    rigid_modes(r);
  } else {
    const std::vector<solver::SymBlock> blocks = solver::block_jacobi_inverse(lm);
    for (int k : r.part.owned) r.minv.push_back(blocks[k]);
  }
  // vectors, the halo scatter, the shell matrix, the CG solver
  const PetscInt nl = 3 * r.owned;
  check(VecCreateMPI(comm, nl, PETSC_DETERMINE, &r.global), "VecCreateMPI");
  check(VecCreateSeq(PETSC_COMM_SELF, 3 * lm.n, &r.halo), "VecCreateSeq");
  {
    std::vector<PetscInt> blocks(lm.n);
    for (int k = 0; k < lm.n; ++k) blocks[k] = global_of[r.part.local[k]];
    IS is = nullptr;
    check(ISCreateBlock(PETSC_COMM_SELF, 3, lm.n, blocks.data(), PETSC_COPY_VALUES, &is),
          "ISCreateBlock");
    check(VecScatterCreate(r.global, is, r.halo, nullptr, &r.scatter), "VecScatterCreate");
    ISDestroy(&is);
  }
  Vec U, R, X, Z, U0;
  for (Vec* v : {&U, &R, &X, &Z, &U0}) check(VecDuplicate(r.global, v), "VecDuplicate");
  // the starting point: the given state's displacement
  {
    PetscScalar* a = nullptr;
    check(VecGetArray(U, &a), "VecGetArray");
    for (int t = 0; t < r.owned; ++t)
      for (int c = 0; c < 3; ++c) a[3 * t + c] = st.u(c, r.part.local[r.part.owned[t]]);
    check(VecRestoreArray(U, &a), "VecRestoreArray");
  }
  Mat K = nullptr;
  check(MatCreateShell(comm, nl, nl, PETSC_DETERMINE, PETSC_DETERMINE, &r, &K), "MatCreateShell");
  check(MatShellSetOperation(K, MATOP_MULT, reinterpret_cast<void (*)(void)>(shell_mult)),
        "MatShellSetOperation");
  KSP ksp = nullptr;
  PC pc = nullptr;
  check(KSPCreate(comm, &ksp), "KSPCreate");
  check(KSPSetOperators(ksp, K, K), "KSPSetOperators");
  check(KSPSetType(ksp, KSPCG), "KSPSetType");
  check(KSPSetNormType(ksp, KSP_NORM_UNPRECONDITIONED), "KSPSetNormType");
  check(KSPGetPC(ksp, &pc), "KSPGetPC");
  check(PCSetType(pc, PCSHELL), "PCSetType");
  check(PCShellSetContext(pc, &r), "PCShellSetContext");
  check(PCShellSetApply(pc, r.mg ? schwarz_apply : block_jacobi_apply), "PCShellSetApply");

  // the residual V f(u) + s f_ext (linear: s f_ext − K0 u) at U into `out`; its global norm
  auto eval = [&](Vec out) {
    r.to_local(U, r.st.u);
    if (o.linear) {
      solver::tangent_product(lm, r.ref, r.st.u, r.sc, r.out);
    } else {
      solver::compute_stress(lm, r.st);
      solver::compute_force(lm, r.st, r.out);
    }
    r.owned_to(r.out, lm.volume, o.load_scale, out);
    PetscReal norm = 0;
    check(VecNorm(out, NORM_2, &norm), "VecNorm");
    return std::isfinite(norm) ? static_cast<double>(norm) : INFINITY;
  };
  r.tangent = o.linear ? &r.ref : &r.st;

  solver::StaticResult res;
  const double fnorm = o.load_scale * m.load_norm();
  double rn = eval(R);
  double rel = 0;
  bool done = false;
  for (int it = 0; it <= o.max_newton; ++it) {
    rel = fnorm > 0 ? rn / fnorm : 0;
    if (rel < o.tolerance) {
      res.stop = solver::Stop::converged;
      std::ostringstream os;
      os << "converged: residual " << rel << " below " << o.tolerance << " after "
         << ns.newton_iterations << " Newton iterations and " << ns.cg_iterations
         << " CG iterations (" << P << (P == 1 ? " rank, " : " ranks, ")
         << (r.mg ? "additive Schwarz multigrid)" : "block Jacobi)");
      res.message = os.str();
      done = true;
      break;
    }
    if (it == o.max_newton) break;
    check(KSPSetTolerances(ksp, solver::newton_forcing(o, rel), 0.0, PETSC_DEFAULT,
                           static_cast<PetscInt>(o.max_cg)),
          "KSPSetTolerances");
    if (r.mg) {
      r.mg->update(*r.tangent);
      if (P > 1) coarse_matrix(r, K, Z, U0);  // Z and U0 are free until the line search
    }
    check(KSPSolve(ksp, R, X), "KSPSolve");
    KSPConvergedReason why;
    PetscInt its = 0;
    check(KSPGetConvergedReason(ksp, &why), "KSPGetConvergedReason");
    check(KSPGetIterationNumber(ksp, &its), "KSPGetIterationNumber");
    ns.cg_iterations += its;
    // PETSc's CG also checks rᵀ M r > 0, which the serial CG does not: a V-cycle whose smoother
    // underestimates λmax(D⁻¹K) is not positive definite (MultigridOptions::lanczos_steps)
    const bool pc_indefinite = why == KSP_DIVERGED_INDEFINITE_PC;
    if (pc_indefinite || why == KSP_DIVERGED_INDEFINITE_MAT || why == KSP_DIVERGED_NANORINF ||
        why == KSP_DIVERGED_BREAKDOWN) {
      res.stop = solver::Stop::diverged;
      res.message = std::string("diverged: the ") +
                    (pc_indefinite ? "preconditioner" : "tangent stiffness") +
                    " is not positive definite (PETSc KSP " + KSPConvergedReasons[why] +
                    ") at Newton iteration " + std::to_string(it) +
                    (pc_indefinite ? "; try \"preconditioner\": \"block_jacobi\""
                                   : "; the structure may have lost stability");
      done = true;
      break;
    }
    ++ns.newton_iterations;
    // backtracking line search on the residual norm
    check(VecCopy(U, U0), "VecCopy");
    double step = 1;
    bool accepted = false;
    for (int ls = 0; ls <= o.line_search; ++ls, step *= 0.5) {
      check(VecWAXPY(U, step, X, U0), "VecWAXPY");
      const double rn1 = eval(Z);
      if (rn1 < rn) {
        rn = rn1;
        check(VecCopy(Z, R), "VecCopy");
        accepted = true;
        break;
      }
    }
    if (!accepted) {
      check(VecCopy(U0, U), "VecCopy");
      res.stop = solver::Stop::diverged;
      res.message = solver::newton_no_descent_message(it);
      done = true;
      break;
    }
  }
  if (!done) {
    res.stop = solver::Stop::step_limit;
    res.message = solver::newton_limit_message(o.max_newton, rel);
  }

  // the whole solution on every rank, in the whole model's order
  {
    VecScatter all = nullptr;
    Vec everything = nullptr;
    check(VecScatterCreateToAll(U, &all, &everything), "VecScatterCreateToAll");
    check(VecScatterBegin(all, U, everything, INSERT_VALUES, SCATTER_FORWARD), "VecScatterBegin");
    check(VecScatterEnd(all, U, everything, INSERT_VALUES, SCATTER_FORWARD), "VecScatterEnd");
    const PetscScalar* a = nullptr;
    check(VecGetArrayRead(everything, &a), "VecGetArrayRead");
    st.u.resize(3, m.n);
    for (int i = 0; i < m.n; ++i)
      st.u.col(i) = Eigen::Map<const Eigen::Vector3d>(a + 3 * global_of[i]);
    check(VecRestoreArrayRead(everything, &a), "VecRestoreArrayRead");
    VecScatterDestroy(&all);
    VecDestroy(&everything);
  }
  KSPDestroy(&ksp);
  MatDestroy(&K);
  for (Vec* v : {&U, &R, &X, &Z, &U0}) VecDestroy(v);

  // the outputs' measures from the whole model (built on every rank)
  const solver::StressSums ss = solver::compute_stress(m, st);
  res.last = solver::static_step_info(m, st, ss, ns.newton_iterations, rel, o.load_scale);
  return res;
}

}  // namespace hmps::distributed
