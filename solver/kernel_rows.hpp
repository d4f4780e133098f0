#pragma once
// Internal to solver/: the inner loops shared by the kernel passes (stress.cpp, forces.cpp,
// tangent.cpp, fields.cpp), inline so that every pass compiles them into its own loop.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "kernels.hpp"

namespace hmps::solver::detail {

// doubles per particle in State::Q: three padded stress columns, then for a state in motion
// the velocity and a pad (a static state and the tangent's δQ stop after the stress columns)
constexpr int kQStride = 16;
constexpr int kQStrideRest = 12;

// State::Q's stride for a state made with `motion`
inline int q_stride(Motion motion) { return motion == Motion::dynamic ? kQStride : kQStrideRest; }

// C = A B for column-major 3×3
inline void mul33(const double* A, const double* B, double* C) {
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r)
      C[3 * c + r] = A[r] * B[3 * c] + A[3 + r] * B[3 * c + 1] + A[6 + r] * B[3 * c + 2];
}

// St. Venant–Kirchhoff from H = F − I: writes P = F S, returns ψ [J/m³], sets det F
inline double svk(const double* H, double lambda, double mu, double* P, double& det) {
  const Eigen::Map<const Eigen::Matrix3d> Hm(H);
  const Eigen::Matrix3d E = 0.5 * (Hm + Hm.transpose() + Hm.transpose() * Hm);
  const double tr = E.trace();
  Eigen::Matrix3d S = 2 * mu * E;
  S.diagonal().array() += lambda * tr;
  const Eigen::Matrix3d F = Eigen::Matrix3d::Identity() + Hm;
  Eigen::Map<Eigen::Matrix3d> Pm(P);
  Pm = F * S;
  det = F.determinant();
  return mu * E.squaredNorm() + 0.5 * lambda * tr * tr;
}

// penalty row sums of particle i: lap = Σ_j w (u_j − u_i), returns Σ_j w |u_j − u_i|²
inline double laplacian_row(const Model& m, const double* u, int i, double* lap) {
  const double* table = m.pair_table.data();
  lap[0] = lap[1] = lap[2] = 0;
  double sq = 0;
  const double* ui = u + 3 * i;
  const int b = m.offset[i];
  const int* pid = m.pair_ids(i);
  for (int e = b; e < m.offset[i + 1]; ++e) {
    const double w = table[4 * pid[e - b] + 3];
    const double* uj = u + 3 * m.neighbor[e];
    const double d0 = uj[0] - ui[0], d1 = uj[1] - ui[1], d2 = uj[2] - ui[2];
    lap[0] += w * d0, lap[1] += w * d1, lap[2] += w * d2;
    sq += w * (d0 * d0 + d1 * d1 + d2 * d2);
  }
  return sq;
}

// the bond-averaged penalty of row i (Penalty::bond): e = Σ_j w |d_ij|², d_ij = u_j − u_i −
// ½ (H_i + H_j) r0_ij, and T = ½ (H_i − Σ_j w H_j r0 r0ᵀ A_i⁻¹) (column-major 3×3); H is the 9×n
// gradient field (ghosts included); Hi overrides H_i and neighbour `skip` is left out when
// given (the removal energy's fits without one neighbour). e or T may be null.
inline void bond_row(const Model& m, const double* u, const double* H, int i, const double* Hi,
                     int skip, double* e, double* T) {
  const double* table = m.pair_table.data();
  const Eigen::Map<const Eigen::Matrix3d> Hs(Hi ? Hi : H + 9 * i);
  const Eigen::Vector3d ui(u + 3 * i);
  Eigen::Matrix3d X = Eigen::Matrix3d::Zero();
  double sum = 0;
  const int b = m.offset[i];
  const int* pid = m.pair_ids(i);
  for (int ee = b; ee < m.offset[i + 1]; ++ee) {
    const int j = m.neighbor[ee];
    if (j == skip) continue;
    const double* t = table + 4 * pid[ee - b];
    const double w = t[3];
    const Eigen::Vector3d r(t[0] / w, t[1] / w, t[2] / w);
    const Eigen::Map<const Eigen::Matrix3d> Hj(H + 9 * j);
    const Eigen::Vector3d hjr = Hj * r;
    if (T) X += w * hjr * r.transpose();
    if (e) sum += w * (Eigen::Vector3d(u + 3 * j) - ui - 0.5 * (Hs * r + hjr)).squaredNorm();
  }
  if (e) *e = sum;
  if (T) {
    const Eigen::Map<const Eigen::Matrix3d> Ai(m.ainv(i));
    Eigen::Map<Eigen::Matrix3d> Tm(T);
    Tm = 0.5 * (Hs - X * Ai);
  }
}

// the same with pair weights (α_i + α_j) / 2: lap = Σ_j w ᾱ_ij (u_j − u_i)
inline void laplacian_row_scaled(const Model& m, const double* u, int i, double* lap) {
  const double* table = m.pair_table.data();
  const double ai = m.scale[i];
  lap[0] = lap[1] = lap[2] = 0;
  const double* ui = u + 3 * i;
  const int b = m.offset[i];
  const int* pid = m.pair_ids(i);
  for (int e = b; e < m.offset[i + 1]; ++e) {
    const int j = m.neighbor[e];
    const double w = table[4 * pid[e - b] + 3] * 0.5 * (ai + m.scale[j]);
    const double* uj = u + 3 * j;
    lap[0] += w * (uj[0] - ui[0]), lap[1] += w * (uj[1] - ui[1]), lap[2] += w * (uj[2] - ui[2]);
  }
}

// the stress pass's sums: the blocks' energy densities (ω-weighted) plus `extra` [J/m³], times
// the particle volume, their smallest det F and whether every block was finite
inline StressSums sum_stress(const std::vector<BlockSums>& blocks, double extra, double volume) {
  StressSums out;
  out.elastic_energy = extra;
  out.min_det = std::numeric_limits<double>::infinity();
  for (const BlockSums& b : blocks) {
    out.elastic_energy += b.a;
    out.min_det = std::min(out.min_det, b.lo);
    out.finite = out.finite && b.finite;
  }
  out.elastic_energy *= volume;
  return out;
}

template <class Fn>
void for_blocks(int n, std::vector<BlockSums>& blocks, Fn fn) {
  const int nb = static_cast<int>(blocks.size());
#pragma omp parallel for schedule(static)
  for (int b = 0; b < nb; ++b) {
    BlockSums s;
    s.lo = std::numeric_limits<double>::infinity();
    const int end = std::min(n, (b + 1) * kBlockSize);
    for (int i = b * kBlockSize; i < end; ++i) fn(i, s);
    blocks[b] = s;
  }
}

// four doubles in one register (SSE pairs or AVX), for the padded columns of Q
typedef double v4 __attribute__((vector_size(32)));

inline v4 load4(const double* p) {
  v4 r;
  std::memcpy(&r, p, sizeof r);
  return r;
}

// M = Σ_k (u_j − u_i) ⊗ t_k over a row, as three column vectors. Full rows (KK > 0) read the
// table in order; other rows through their pair ids. Lap: also the penalty's row sum lap =
// Σ_k w_k (u_j − u_i); Sq: and sq = Σ_k w_k |u_j − u_i|² (the stress pass's energy).
template <int KK, bool Lap = false, bool Sq = false>
inline void moment_row(const int* __restrict nb, const int* __restrict pid,
                       const double* __restrict table, int count, const double* __restrict u,
                       const double* __restrict ui, double* M, double* lap = nullptr,
                       double* sq = nullptr) {
  static_assert(Lap || !Sq, "the squared sum comes with the Laplacian");
  v4 a0 = {0, 0, 0, 0}, a1 = a0, a2 = a0, a3 = a0, a4 = a0, b0 = a0, b1 = a0, b2 = a0, b3 = a0,
     b4 = a0;
  const v4 uiv = {ui[0], ui[1], ui[2], 0};
  const int K = KK > 0 ? KK : count;
  auto entry = [&](int k, v4& c0, v4& c1, v4& c2, v4& c3, v4& c4) {
    const double* uj = u + 3 * nb[k];
    const double* t = table + 4 * (KK > 0 ? k : pid[k]);
    const v4 d = v4{uj[0], uj[1], uj[2], 0} - uiv;
    c0 += d * t[0], c1 += d * t[1], c2 += d * t[2];
    if constexpr (Lap) {  // the penalty's sums in the same pass
      const v4 e = d * t[3];
      c3 += e;
      if constexpr (Sq) c4 += e * d;
    }
  };
  // two interleaved accumulator sets halve the floating-point dependency chains
  int k = 0;
  for (; k + 1 < K; k += 2) {
    entry(k, a0, a1, a2, a3, a4);
    entry(k + 1, b0, b1, b2, b3, b4);
  }
  if (k < K) entry(k, a0, a1, a2, a3, a4);
  a0 += b0, a1 += b1, a2 += b2;
  for (int r = 0; r < 3; ++r) M[r] = a0[r], M[3 + r] = a1[r], M[6 + r] = a2[r];
  if constexpr (Lap) {
    a3 += b3;
    for (int r = 0; r < 3; ++r) lap[r] = a3[r];
  }
  if constexpr (Sq) {
    a4 += b4;
    *sq = a4[0] + a4[1] + a4[2];
  }
}

// f = Σ_k Q_j t_k over a row, and (when Visc) lv = Σ_k w_k (v_j − v_i). Q_j is stored as three
// padded columns, so a neighbour costs three vector loads and three multiply-adds.
template <int KK, bool Visc, int S>
inline void force_row(const int* __restrict nb, const int* __restrict pid,
                      const double* __restrict table, int count, const double* __restrict Q,
                      const double* __restrict vi, double* f, double* lv) {
  static_assert(!Visc || S == kQStride, "the viscous sum reads the velocity block");
  // two interleaved accumulator sets halve the floating-point dependency chains
  v4 fa = {0, 0, 0, 0}, fb = fa, la = fa, lb = fa;
  const v4 viv = Visc ? load4(vi) : fa;
  const int K = KK > 0 ? KK : count;
  auto entry = [&](int k, v4& acc, v4& lacc) {
    const double* Qj = Q + S * nb[k];
    const double* t = table + 4 * (KK > 0 ? k : pid[k]);
    acc += load4(Qj) * t[0] + load4(Qj + 4) * t[1] + load4(Qj + 8) * t[2];
    if (Visc) lacc += (load4(Qj + 12) - viv) * t[3];  // the velocity block, pad 0
  };
  int k = 0;
  for (; k + 1 < K; k += 2) {
    entry(k, fa, la);
    entry(k + 1, fb, lb);
  }
  if (k < K) entry(k, fa, la);
  const v4 fs = fa + fb;
  f[0] = fs[0], f[1] = fs[1], f[2] = fs[2];
  if (Visc) {
    const v4 ls = la + lb;
    lv[0] = ls[0], lv[1] = ls[1], lv[2] = ls[2];
  }
}

// elastic force per unit volume of particle i (and the viscous sum when Visc) from blocks of
// S doubles per particle (kQStride or kQStrideRest)
template <bool Visc, int S>
inline void force_at(const Model& m, const double* Q, int i, double* f, double* lv) {
  const int b = m.offset[i], cnt = m.offset[i + 1] - b;
  const int* nb = m.neighbor.data() + b;
  const double* table = m.pair_table.data();
  const double* vi = Visc ? Q + S * i + 12 : nullptr;  // own velocity block
  if (m.kind[i] == StencilKind::full && cnt == 32) {
    force_row<32, Visc, S>(nb, nullptr, table, cnt, Q, vi, f, lv);
  } else {
    force_row<0, Visc, S>(nb, m.pair_ids(i), table, cnt, Q, vi, f, lv);
    // own term Q_i Σ_j w r0 (zero for complete stencils)
    const double* Qi = Q + S * i;
    const double* s = m.wr(i);
    for (int r = 0; r < 3; ++r) f[r] += Qi[r] * s[0] + Qi[4 + r] * s[1] + Qi[8 + r] * s[2];
  }
}

// a mirrored model's ghosts: reflected copies of their sources' padded blocks (3×3 stress
// columns, then the velocity block when present) in State::Q's layout
inline void mirror_blocks(const Model& m, double* Q, int stride, bool velocity) {
  expand_mirror_tensors(m, Q, stride);
  if (!velocity || stride != kQStride) return;
  for (int g = 0; g < m.mirror.ghosts; ++g)
    for (int c = 0; c < 3; ++c)
      Q[kQStride * (m.real() + g) + 12 + c] =
          ((m.mirror.flip[g] >> c & 1) ? -1.0 : 1.0) * Q[kQStride * m.mirror.source[g] + 12 + c];
}

// δu with a mirrored model's ghost columns set (in the scratch), else δu itself
inline const double* with_ghosts(const Model& m, const Eigen::Matrix3Xd& du, TangentScratch& sc) {
  if (!m.mirrored()) return du.data();
  sc.du = du;
  expand_mirror(m, sc.du);
  return sc.du.data();
}

// a mirrored model's equations: real rows times ω_i, ghost rows zero
inline void weight_rows(const Model& m, Eigen::Matrix3Xd& f) {
  if (!m.mirrored()) return;
  const int real = m.real();
  for (int i = 0; i < real; ++i)
    if (m.mirror.weight[i] != 1) f.col(i) *= m.mirror.weight[i];
  f.rightCols(m.mirror.ghosts).setZero();
}

// δH_i = [Σ_j (δu_j − δu_i) ⊗ w0 r0_ij] A_i⁻¹ from δu (3×n data d); with Lap also the penalty
// row sum lap = Σ_j w0 (δu_j − δu_i)
template <bool Lap = false>
inline void delta_h(const Model& m, const double* d, int i, double* dH, double* lap = nullptr) {
  double dM[9];
  const int b = m.offset[i];
  if (m.kind[i] == StencilKind::full && m.stencil_size == 32)
    moment_row<32, Lap>(m.neighbor.data() + b, nullptr, m.pair_table.data(), 32, d, d + 3 * i, dM,
                        lap);
  else
    moment_row<0, Lap>(m.neighbor.data() + b, m.pair_ids(i), m.pair_table.data(),
                       m.offset[i + 1] - b, d, d + 3 * i, dM, lap);
  mul33(dM, m.ainv(i), dH);
}

// δQ (column-major 3×3) into its padded slot
inline void store_padded(const double* dQ, double* q) {
  for (int c = 0; c < 3; ++c)
    q[4 * c] = dQ[3 * c], q[4 * c + 1] = dQ[3 * c + 1], q[4 * c + 2] = dQ[3 * c + 2],
          q[4 * c + 3] = 0;
}

}  // namespace hmps::solver::detail
