#include "stress.hpp"

#include <stdexcept>

#include "kernel_quads.hpp"
#include "quadratic.hpp"

namespace hmps::solver {

using namespace detail;

State make_state(const Model& model, Motion motion) {
  State s;
  s.u.setZero(3, model.n);
  if (motion == Motion::dynamic) s.v.setZero(3, model.n), s.v_next.setZero(3, model.n);
  s.H.setZero(9, model.n);
  s.Q.setZero(q_stride(motion), model.n);
  if (motion == Motion::dynamic) s.f.setZero(3, model.n);
  if (model.stabilisation > 0) s.g.setZero(3, model.n);
  if (model.quadratic()) s.PR.setZero(27, model.n), s.Hc.setZero(18, model.n);
  s.blocks.resize((model.n + kBlockSize - 1) / kBlockSize);
  return s;
}

StressSums compute_stress(const Model& m, State& st) {
  if (m.quadratic()) return quadratic_stress(m, st);
  if (m.mirrored()) expand_mirror(m, st.u);
  const int K = m.stencil_size;
  const double* table = m.pair_table.data();
  const double* u = st.u.data();
  const double* v = st.v.cols() == m.n ? st.v.data() : nullptr;  // null: at rest
  const int* nbr = m.neighbor.data();
  const int* off = m.offset.data();
  const StencilKind* kind = m.kind.data();
  const double cs = m.stab_coef();
  const bool scaled = !m.scale.empty();
  const bool bond = m.bond_penalty();
  if (cs > 0 && st.g.cols() != m.n) st.g.setZero(3, m.n);
  // a state in motion carries its velocity in Q; a static one only the stress columns
  if (st.Q.cols() != m.n) st.Q.setZero(q_stride(v ? Motion::dynamic : Motion::statics), m.n);
  if (v && st.Q.rows() != kQStride)
    throw std::logic_error(
        "compute_stress: a state with velocities needs Q made by Motion::dynamic");
  const int stride = static_cast<int>(st.Q.rows());
  // the rest of row i from its moment M, gradient H, P A⁻¹ (in Q), ψ and det F; the penalty's
  // row sums lap and sq where the moment pass has them (null: summed here)
  auto finish = [&](int i, const double* M, const double* H, double* Q, double psi, double det,
                    const double* lap_in, double sq, BlockSums& s) {
    if (cs > 0) {
      // penalty: Σ_j w |d_ij|² = Σ_j w |Δu|² − H : M (H = M A⁻¹ is the least-squares fit)
      double lap[3];
      if (lap_in)
        std::copy(lap_in, lap_in + 3, lap);
      else
        sq = laplacian_row(m, u, i, lap);
      double hm = 0;
      for (int k = 0; k < 9; ++k) hm += H[k] * M[k], Q[k] -= cs * H[k];
      if (!bond) psi += 0.5 * cs * (sq - hm);  // bond: the energy and −c T A⁻¹ in pass 2
      if (scaled) laplacian_row_scaled(m, u, i, lap);
      for (int c = 0; c < 3; ++c) st.g(c, i) = 2 * cs * lap[c];
    }
    if (scaled) {  // α_i on the particle's energy: its Q and ψ (the Laplacian has ᾱ_ij)
      for (int k = 0; k < 9; ++k) Q[k] *= m.scale[i];
      psi *= m.scale[i];
    }
    double* Qi = st.Q.data() + stride * i;  // padded columns, then the velocity
    for (int c = 0; c < 3; ++c)
      Qi[4 * c] = Q[3 * c], Qi[4 * c + 1] = Q[3 * c + 1], Qi[4 * c + 2] = Q[3 * c + 2];
    if (stride == kQStride)
      for (int c = 0; c < 3; ++c) Qi[12 + c] = v ? v[3 * i + c] : 0.0;
    s.a += m.mirror.weight.empty() ? psi : m.mirror.weight[i] * psi;
    s.lo = std::min(s.lo, det);
    if (!std::isfinite(psi)) s.finite = false;
  };
  auto row = [&](int i, BlockSums& s) {
    double M[9], lap[3], sq = 0;
    const double* ui = u + 3 * i;
    const int b = off[i];
    const bool full = kind[i] == StencilKind::full && K == 32;
    if (cs > 0 && full)  // the penalty's row sums in the same pass
      moment_row<32, true, true>(nbr + b, nullptr, table, K, u, ui, M, lap, &sq);
    else if (cs > 0)
      moment_row<0, true, true>(nbr + b, m.pair_ids(i), table, off[i + 1] - b, u, ui, M, lap, &sq);
    else if (full)
      moment_row<32>(nbr + b, nullptr, table, K, u, ui, M);
    else
      moment_row<0>(nbr + b, m.pair_ids(i), table, off[i + 1] - b, u, ui, M);
    const double* Ai = m.ainv(i);
    double* H = st.H.data() + 9 * i;
    mul33(M, Ai, H);
    double P[9], det = 1;
    const double psi = svk(H, m.lambda, m.mu, P, det);
    double Q[9];
    mul33(P, Ai, Q);
    finish(i, M, H, Q, psi, det, cs > 0 ? lap : nullptr, sq, s);
  };
  // a quad: one pass over the stencil (the penalty's sums fused), the stress across lanes
  auto quad = [&](int i, BlockSums& s) {
    double T[3][12], L[12], W[12], H[4][9], Q[4][9], psi[4], det[4];
    if (cs > 0)
      moment_quad<true>(nbr + off[i], table, u, i, T, L, W);
    else
      moment_quad<false>(nbr + off[i], table, u, i, T);
    svk_quad(T, m.ainv_full.data(), m.lambda, m.mu, H, Q, psi, det);
    for (int q = 0; q < 4; ++q) {
      double M[9];
      quad_moment(T, q, M);
      std::copy(H[q], H[q] + 9, st.H.data() + 9 * (i + q));
      const double sq = cs > 0 ? W[3 * q] + W[3 * q + 1] + W[3 * q + 2] : 0.0;
      finish(i + q, M, H[q], Q[q], psi[q], det[q], cs > 0 ? L + 3 * q : nullptr, sq, s);
    }
  };
  for_block_rows(m, st.blocks, row, quad);
  double bond_energy = 0;  // Σ_i ω_i ½ c Σ_j w |d_ij|² [J/m³]
  if (bond) {
    // pass 2 (every H known, the ghosts' too): the energy of the bond-averaged residuals and
    // its term −c T_i A_i⁻¹ in Q_i, T_i A_i⁻¹ = ½ (H_i − Σ_j w H_j r0 r0ᵀ A_i⁻¹)
    if (m.mirrored()) expand_mirror_tensors(m, st.H.data());
    const int real = m.real();
#pragma omp parallel for schedule(static) reduction(+ : bond_energy)
    for (int i = 0; i < real; ++i) {
      double e = 0, T[9];
      bond_row(m, st.u.data(), st.H.data(), i, nullptr, -1, &e, T);
      double* Qi = st.Q.data() + stride * i;
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) Qi[4 * c + r] -= cs * T[3 * c + r];
      bond_energy += 0.5 * cs * e * (m.mirror.weight.empty() ? 1.0 : m.mirror.weight[i]);
    }
  }
  if (m.mirrored()) {
    mirror_blocks(m, st.Q.data(), stride, true);
    expand_mirror_tensors(m, st.H.data());
  }
  return sum_stress(st.blocks, bond_energy, m.volume);
}

void stress_at(const Model& m, const State& st, int i, Eigen::Matrix3d& F, Eigen::Matrix3d& S) {
  const Eigen::Map<const Eigen::Matrix3d> H(st.H.data() + 9 * i);
  const Eigen::Matrix3d E = 0.5 * (H + H.transpose() + H.transpose() * H);
  S = 2 * m.mu * E;
  S.diagonal().array() += m.lambda * E.trace();
  F = Eigen::Matrix3d::Identity() + H;
}

}  // namespace hmps::solver
