#include "block_jacobi.hpp"

#include <Eigen/Dense>

#include "kernel_quads.hpp"
#include "kernels.hpp"
#include "quadratic.hpp"

namespace hmps::solver {

Eigen::Matrix<double, 9, Eigen::Dynamic> stiffness_diagonal_blocks(
    const Model& m, const std::vector<std::uint8_t>* rows) {
  if (m.quadratic()) return quadratic_diagonal_blocks(m);
  Eigen::Matrix<double, 9, Eigen::Dynamic> D =
      Eigen::Matrix<double, 9, Eigen::Dynamic>::Zero(9, m.n);
  auto alpha = [&](int k) { return m.scale.empty() ? 1.0 : m.scale[k]; };
  double ak = 1;
  auto add = [&](int i, const Eigen::Vector3d& c) {
    Eigen::Map<Eigen::Matrix3d> B(D.col(i).data());
    B += ak * m.volume *
         (m.mu * c.squaredNorm() * Eigen::Matrix3d::Identity() +
          (m.lambda + m.mu) * c * c.transpose());
  };
  auto wanted = [&](int i) { return !rows || (*rows)[i]; };
  for (int k = 0; k < m.n; ++k) {
    ak = alpha(k);
    const Eigen::Map<const Eigen::Matrix3d> Ak(m.ainv(k));
    for (int e = m.offset[k]; e < m.offset[k + 1]; ++e)
      if (wanted(m.neighbor[e]))
        add(m.neighbor[e], Ak * m.pair_table.col(m.pair_of(k, e)).head<3>());
    if (wanted(k)) add(k, -(Ak * Eigen::Map<const Eigen::Vector3d>(m.wr(k))));
  }
  // the penalty's diagonal: V c_s [Σ_j w (α_k + α_j) − α_k gᵀ A_k⁻¹ g − Σ_j α_j w² r0ᵀ A_j⁻¹ r0] I,
  // g = Σ_j w r0
  if (const double cs = m.stab_coef(); cs > 0)
    for (int k = 0; k < m.n; ++k) {
      if (!wanted(k)) continue;
      const Eigen::Map<const Eigen::Matrix3d> Ak(m.ainv(k));
      double sum = 0;
      for (int e = m.offset[k]; e < m.offset[k + 1]; ++e) {
        const Eigen::Vector4d t = m.pair_table.col(m.pair_of(k, e));
        const Eigen::Vector3d wr = t.head<3>();
        const int j = m.neighbor[e];
        const Eigen::Map<const Eigen::Matrix3d> Aj(m.ainv(j));
        sum += (alpha(k) + alpha(j)) * t[3] - alpha(j) * wr.dot(Aj * wr);
      }
      const Eigen::Vector3d g = Eigen::Map<const Eigen::Vector3d>(m.wr(k));
      Eigen::Map<Eigen::Matrix3d>(D.col(k).data()).diagonal().array() +=
          m.volume * cs * (sum - alpha(k) * g.dot(Ak * g));
    }
  // a mirrored model's rows are weighted (kernels: weight_rows); ghosts are fixed
  if (m.mirrored())
    for (int i = 0; i < m.real(); ++i) D.col(i) *= m.mirror.weight[i];
  return D;
}

std::vector<SymBlock> block_jacobi_inverse(const Model& m) {
  const Eigen::Matrix<double, 9, Eigen::Dynamic> D = stiffness_diagonal_blocks(m);
  std::vector<SymBlock> inv(m.n);
#pragma omp parallel for schedule(static) if (m.n >= detail::kParallelRows)
  for (int i = 0; i < m.n; ++i) {
    Eigen::Matrix3d B = Eigen::Map<const Eigen::Matrix3d>(D.col(i).data());
    for (int c = 0; c < 3; ++c)
      if (m.fixed[i] >> c & 1) {
        B.row(c).setZero();
        B.col(c).setZero();
        B(c, c) = 1;
      }
    inv[i] = SymBlock::of(B.inverse());
  }
  return inv;
}

}  // namespace hmps::solver
