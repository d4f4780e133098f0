#include "tangent.hpp"

#include "kernel_quads.hpp"
#include "quadratic.hpp"

namespace hmps::solver {

using namespace detail;

void tangent_product(const Model& m, const State& st, const Eigen::Matrix3Xd& du,
                     TangentScratch& sc, Eigen::Matrix3Xd& df) {
  if (m.quadratic()) return quadratic_tangent(m, st, du, sc, df);
  const double* d = with_ghosts(m, du, sc);  // the ghosts follow their sources
  sc.dQ.resize(kQStrideRest, m.n);           // every slot the force pass reads is written below
  const double cs = m.stab_coef();
  const bool bond = m.bond_penalty();
  if (cs > 0) sc.dg.resize(3, m.n);
  if (bond) sc.dH.resize(9, m.n);
  const bool fused = cs > 0 && m.scale.empty();  // the penalty's row sums in the moment pass
  // pass 1: δQ_i from δH_i (and the penalty's row sum lap when fused)
  auto finish = [&](int i, const double* dH, double* lap) {
    const double* Ai = m.ainv(i);
    const Eigen::Map<const Eigen::Matrix3d> dHm(dH);
    double dQ[9];
    const double* Hi = st.H.cols() == m.n ? st.H.data() + 9 * i : nullptr;  // null: reference
    if (!Hi || std::all_of(Hi, Hi + 9, [](double h) { return h == 0; })) {
      // at the reference state (the linear analysis): F = I, S = 0, δP = δS = C : sym δH
      Eigen::Matrix3d dS = m.mu * (dHm + dHm.transpose());
      dS.diagonal().array() += m.lambda * dHm.trace();
      mul33(dS.data(), Ai, dQ);
    } else {
      Eigen::Matrix3d F, S;
      stress_at(m, st, i, F, S);
      const Eigen::Matrix3d dE = 0.5 * (dHm.transpose() * F + F.transpose() * dHm);
      Eigen::Matrix3d dS = 2 * m.mu * dE;
      dS.diagonal().array() += m.lambda * dE.trace();
      const Eigen::Matrix3d dP = dHm * S + F * dS;
      mul33(dP.data(), Ai, dQ);
    }
    if (cs > 0) {  // the penalty is quadratic: its derivative is itself on δu
      if (!fused) laplacian_row_scaled(m, d, i, lap);
      for (int k = 0; k < 9; ++k) dQ[k] -= cs * dH[k];
      for (int c = 0; c < 3; ++c) sc.dg(c, i) = 2 * cs * lap[c];
    }
    if (!m.scale.empty())
      for (int k = 0; k < 9; ++k) dQ[k] *= m.scale[i];
    store_padded(dQ, sc.dQ.data() + kQStrideRest * i);
    if (bond) std::copy(dH, dH + 9, sc.dH.data() + 9 * i);
  };
  auto row = [&](int i) {
    double dH[9], lap[3] = {0, 0, 0};
    if (fused)
      delta_h<true>(m, d, i, dH, lap);
    else
      delta_h(m, d, i, dH);
    finish(i, dH, lap);
  };
  auto quad = [&](int i) {
    double T[3][12], L[12], W[12];
    if (fused)
      moment_quad<true>(m.neighbor.data() + m.offset[i], m.pair_table.data(), d, i, T, L, W);
    else
      moment_quad<false>(m.neighbor.data() + m.offset[i], m.pair_table.data(), d, i, T);
    for (int q = 0; q < 4; ++q) {
      double dM[9], dH[9], lap[3] = {0, 0, 0};
      quad_moment(T, q, dM);
      mul33(dM, m.ainv_full.data(), dH);
      if (fused) std::copy(L + 3 * q, L + 3 * q + 3, lap);
      finish(i + q, dH, lap);
    }
  };
  for_rows(m, row, quad);
  if (bond) {
    // the bond-averaged penalty's −c δT_i A_i⁻¹ (every δH known, the ghosts' too)
    if (m.mirrored()) expand_mirror_tensors(m, sc.dH.data());
    const int real = m.real();
#pragma omp parallel for schedule(static)
    for (int i = 0; i < real; ++i) {
      double T[9];
      bond_row(m, d, sc.dH.data(), i, nullptr, -1, nullptr, T);
      double* q = sc.dQ.data() + kQStrideRest * i;
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) q[4 * c + r] -= cs * T[3 * c + r];
    }
  }
  if (m.mirrored()) mirror_blocks(m, sc.dQ.data(), kQStrideRest, false);
  // pass 2: the force formula on δQ
  force_pass(m, sc, cs > 0, df);
  weight_rows(m, df);
}

void geometric_product(const Model& m, const TensorField& S, const Eigen::Matrix3Xd& du,
                       TangentScratch& sc, Eigen::Matrix3Xd& df) {
  if (m.quadratic()) return quadratic_geometric(m, S, du, sc, df);
  sc.dQ.resize(kQStrideRest, m.n);  // every slot the force pass reads is written below
  const double* d = with_ghosts(m, du, sc);
  auto finish = [&](int i, const double* dH) {
    double dP[9], dQ[9];
    mul33(dH, S.data() + 9 * i, dP);
    mul33(dP, m.ainv(i), dQ);
    store_padded(dQ, sc.dQ.data() + kQStrideRest * i);
  };
  auto row = [&](int i) {
    double dH[9];
    delta_h(m, d, i, dH);
    finish(i, dH);
  };
  auto quad = [&](int i) {
    double T[3][12];
    moment_quad<false>(m.neighbor.data() + m.offset[i], m.pair_table.data(), d, i, T);
    for (int q = 0; q < 4; ++q) {
      double dM[9], dH[9];
      quad_moment(T, q, dM);
      mul33(dM, m.ainv_full.data(), dH);
      finish(i + q, dH);
    }
  };
  for_rows(m, row, quad);
  if (m.mirrored()) mirror_blocks(m, sc.dQ.data(), kQStrideRest, false);
  force_pass(m, sc, false, df);
  weight_rows(m, df);
}

}  // namespace hmps::solver
