#include "cg.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "block_jacobi.hpp"

namespace hmps::solver {

namespace {

double dot(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b) {
  return (a.array() * b.array()).sum();
}

}  // namespace

TangentCG::~TangentCG() = default;

TangentCG::TangentCG(const Model& m, Preconditioner pc, const MultigridOptions& mo)
    : m_(m), z_(3, m.n), p_(3, m.n), q_(3, m.n) {
  if (pc == Preconditioner::none) return;
  minv_ = block_jacobi_inverse(m);
  // the hierarchy's fine level takes the blocks over (its smoother's)
  if (pc == Preconditioner::multigrid && m.n >= mo.min_particles &&
      m.stabilisation >= mo.min_stabilisation)
    mg_ = std::make_unique<Multigrid>(m, std::move(minv_), mo), minv_.clear();
}

TangentScratch& TangentCG::scratch() { return mg_ ? mg_->fine_scratch() : scratch_; }

Preconditioner TangentCG::kind() const {
  return mg_             ? Preconditioner::multigrid
         : minv_.empty() ? Preconditioner::none
                         : Preconditioner::block_jacobi;
}

void TangentCG::precondition(const Eigen::Matrix3Xd& r, Eigen::Matrix3Xd& z) {
  if (mg_) {
    mg_->apply(r, z, q_);  // q_ is free until the next product
    return;
  }
  if (minv_.empty()) {
    z = r;
    return;
  }
#pragma omp parallel for schedule(static)
  for (int i = 0; i < m_.n; ++i) z.col(i) = minv_[i] * r.col(i);
  zero_fixed(m_, z);
}

void TangentCG::apply(const State& st, const Eigen::Matrix3Xd& v, Eigen::Matrix3Xd& out) {
  tangent_product(m_, st, v, scratch(), out);
  out *= -m_.volume;
  zero_fixed(m_, out);
}

long TangentCG::solve(const State& st, Eigen::Matrix3Xd& r, Eigen::Matrix3Xd& x, double tol,
                      long max_it) {
  x.setZero(3, m_.n);
  if (mg_) mg_->update(st);
  zero_fixed(m_, r);
  precondition(r, z_);
  p_ = z_;
  double rz = dot(r, z_);
  const double r0 = r.norm();
  long k = 0;
  for (; k < max_it && r.norm() > tol * r0; ++k) {
    apply(st, p_, q_);
    const double pq = dot(p_, q_);
    if (!(pq > 0)) {
      curvature = pq;
      return -1;
    }
    const double a = rz / pq;
    x += a * p_;
    r -= a * q_;
    precondition(r, z_);
    const double rz1 = dot(r, z_);
    p_ = z_ + (rz1 / rz) * p_;
    rz = rz1;
  }
  return k;
}

}  // namespace hmps::solver
