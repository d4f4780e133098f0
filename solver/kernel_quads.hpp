#pragma once
// Internal to solver/: the kernel passes' inner loops for a quad, four consecutive particles
// with complete stencils whose neighbour rows are the first one's shifted by 0, 1, 2, 3
// (Model::quads). One pass over the stencil serves the four rows: a neighbour index and its table
// entry are read once, the four displacements (12 consecutive doubles) or stress blocks are
// contiguous, and the stress of the four is computed across SIMD lanes.
#include <cstring>

#include "kernel_rows.hpp"

namespace hmps::solver::detail {

/// Models with fewer particles run their passes on one thread: a pass over them is shorter than
/// waking the other threads (a multigrid's coarse levels).
constexpr int kParallelRows = 2048;

/// The rows of a model, block by block (Model::quads marks where a quad starts; quads never cross
/// a block of kBlockSize particles): row(i, s) for single rows and quad(i, s) for the quad
/// i .. i + 3, s the block's sums (reduced in block order, so that results do not depend on the
/// number of threads).
template <class Row, class Quad>
void for_block_rows(const Model& m, std::vector<BlockSums>& blocks, Row row, Quad quad) {
  const std::uint8_t* q = m.quads.empty() ? nullptr : m.quads.data();
  const int nb = static_cast<int>(blocks.size());
#pragma omp parallel if (m.n >= kParallelRows)
  {
    // each thread's own copies: their captured references then stay in registers instead of
    // being reloaded through the shared closures after every store
    Row r = row;
    Quad qd = quad;
#pragma omp for schedule(static)
    for (int b = 0; b < nb; ++b) {
      BlockSums s;
      s.lo = std::numeric_limits<double>::infinity();
      const int end = std::min(m.n, (b + 1) * kBlockSize);
      for (int i = b * kBlockSize; i < end;) {
        if (q && q[i]) {
          qd(i, s);
          i += 4;
        } else {
          r(i, s);
          ++i;
        }
      }
      blocks[b] = s;
    }
  }
}

/// The same without sums.
template <class Row, class Quad>
void for_rows(const Model& m, Row row, Quad quad) {
  const std::uint8_t* q = m.quads.empty() ? nullptr : m.quads.data();
  const int nb = (m.n + kBlockSize - 1) / kBlockSize;
#pragma omp parallel if (m.n >= kParallelRows)
  {
    Row r = row;  // each thread's own copies, as above
    Quad qd = quad;
#pragma omp for schedule(static)
    for (int b = 0; b < nb; ++b) {
      const int end = std::min(m.n, (b + 1) * kBlockSize);
      for (int i = b * kBlockSize; i < end;) {
        if (q && q[i]) {
          qd(i);
          i += 4;
        } else {
          r(i);
          ++i;
        }
      }
    }
  }
}

/// The moments of quad i .. i + 3 from u (3×n data): T[r][3q + c] = Σ_k (u_j − u_i)_c t_k,r of
/// particle i + q (t_k = w0 r0 of stencil entry k). With Lap also L[3q + c] = Σ_k w0 (u_j −
/// u_i)_c and W[3q + c] = Σ_k w0 (u_j − u_i)_c², the penalty's row sums.
template <bool Lap>
inline void moment_quad(const int* __restrict nb, const double* __restrict table,
                        const double* __restrict u, int i, double (*T)[12], double* L = nullptr,
                        double* W = nullptr) {
  const double* ui = u + 3 * i;
  const v4 U0 = load4(ui), U1 = load4(ui + 4), U2 = load4(ui + 8);
  const v4 z = {0, 0, 0, 0};
  v4 a00 = z, a01 = z, a02 = z, a10 = z, a11 = z, a12 = z, a20 = z, a21 = z, a22 = z;
  v4 l0 = z, l1 = z, l2 = z, w0 = z, w1 = z, w2 = z;
  for (int k = 0; k < 32; ++k) {
    const double* uj = u + 3 * nb[k];
    const double* t = table + 4 * k;
    const v4 D0 = load4(uj) - U0, D1 = load4(uj + 4) - U1, D2 = load4(uj + 8) - U2;
    a00 += D0 * t[0], a01 += D0 * t[1], a02 += D0 * t[2];
    a10 += D1 * t[0], a11 += D1 * t[1], a12 += D1 * t[2];
    a20 += D2 * t[0], a21 += D2 * t[1], a22 += D2 * t[2];
    if constexpr (Lap) {
      const v4 e0 = D0 * t[3], e1 = D1 * t[3], e2 = D2 * t[3];
      l0 += e0, l1 += e1, l2 += e2;
      w0 += e0 * D0, w1 += e1 * D1, w2 += e2 * D2;
    }
  }
  const v4 acc[3][3] = {{a00, a10, a20}, {a01, a11, a21}, {a02, a12, a22}};
  for (int r = 0; r < 3; ++r)
    for (int b = 0; b < 3; ++b) std::memcpy(T[r] + 4 * b, &acc[r][b], sizeof(v4));
  if constexpr (Lap) {
    const v4 ls[3] = {l0, l1, l2}, ws[3] = {w0, w1, w2};
    for (int b = 0; b < 3; ++b)
      std::memcpy(L + 4 * b, &ls[b], sizeof(v4)), std::memcpy(W + 4 * b, &ws[b], sizeof(v4));
  }
}

/// Particle q's moment (column-major 3×3) from moment_quad's lanes.
inline void quad_moment(const double (*T)[12], int q, double* M) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) M[3 * r + c] = T[r][3 * q + c];
}

/// The St. Venant–Kirchhoff stress of a quad across SIMD lanes, from moment_quad's T and the
/// shared A⁻¹ (column-major): H_q = M_q A⁻¹, Q_q = (I + H_q) S_q A⁻¹ (column-major 3×3 each),
/// ψ_q [J/m³] and det F_q.
inline void svk_quad(const double (*T)[12], const double* A, double lambda, double mu,
                     double (*Hout)[9], double (*Qout)[9], double* psi, double* det) {
  v4 M[9];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) M[3 * r + c] = v4{T[r][c], T[r][3 + c], T[r][6 + c], T[r][9 + c]};
  v4 H[9];  // M A⁻¹
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r)
      H[3 * c + r] = M[r] * A[3 * c] + M[3 + r] * A[3 * c + 1] + M[6 + r] * A[3 * c + 2];
  auto h = [&](int r, int c) { return H[3 * c + r]; };
  v4 E[9];  // ½ (H + Hᵀ + Hᵀ H)
  for (int a = 0; a < 3; ++a)
    for (int b = a; b < 3; ++b) {
      const v4 e =
          0.5 * (h(a, b) + h(b, a) + h(0, a) * h(0, b) + h(1, a) * h(1, b) + h(2, a) * h(2, b));
      E[3 * b + a] = e, E[3 * a + b] = e;
    }
  const v4 tr = E[0] + E[4] + E[8];
  v4 S[9];
  for (int k = 0; k < 9; ++k) S[k] = (2 * mu) * E[k];
  for (int a = 0; a < 3; ++a) S[4 * a] += lambda * tr;
  v4 P[9];  // (I + H) S
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r)
      P[3 * c + r] =
          S[3 * c + r] + h(r, 0) * S[3 * c] + h(r, 1) * S[3 * c + 1] + h(r, 2) * S[3 * c + 2];
  const v4 f00 = 1 + h(0, 0), f11 = 1 + h(1, 1), f22 = 1 + h(2, 2);
  const v4 d = f00 * (f11 * f22 - h(1, 2) * h(2, 1)) -
               h(0, 1) * (h(1, 0) * f22 - h(1, 2) * h(2, 0)) +
               h(0, 2) * (h(1, 0) * h(2, 1) - f11 * h(2, 0));
  v4 ee = E[0] * E[0];
  for (int k = 1; k < 9; ++k) ee += E[k] * E[k];
  const v4 p = mu * ee + (0.5 * lambda) * tr * tr;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) {
      const v4 qv = P[r] * A[3 * c] + P[3 + r] * A[3 * c + 1] + P[6 + r] * A[3 * c + 2];
      for (int q = 0; q < 4; ++q) Qout[q][3 * c + r] = qv[q], Hout[q][3 * c + r] = h(r, c)[q];
    }
  for (int q = 0; q < 4; ++q) psi[q] = p[q], det[q] = d[q];
}

/// f_q = Σ_k Q_j t_k for the quad i .. i + 3 from blocks of S doubles per particle (padded
/// stress columns), and when Visc also lv_q = Σ_k w_k (v_j − v_i) (n0 = Σ_k w_k).
template <bool Visc, int S>
inline void force_quad(const int* __restrict nb, const double* __restrict table,
                       const double* __restrict Q, int i, double n0, double (*f)[3],
                       double (*lv)[3]) {
  static_assert(!Visc || S == kQStride, "the viscous sum reads the velocity block");
  const v4 z = {0, 0, 0, 0};
  v4 f0 = z, f1 = z, f2 = z, f3 = z, g0 = z, g1 = z, g2 = z, g3 = z;
  for (int k = 0; k < 32; ++k) {
    const double* Qj = Q + S * nb[k];
    const double* t = table + 4 * k;
    const double t0 = t[0], t1 = t[1], t2 = t[2];
    f0 += load4(Qj) * t0 + load4(Qj + 4) * t1 + load4(Qj + 8) * t2;
    f1 += load4(Qj + S) * t0 + load4(Qj + S + 4) * t1 + load4(Qj + S + 8) * t2;
    f2 += load4(Qj + 2 * S) * t0 + load4(Qj + 2 * S + 4) * t1 + load4(Qj + 2 * S + 8) * t2;
    f3 += load4(Qj + 3 * S) * t0 + load4(Qj + 3 * S + 4) * t1 + load4(Qj + 3 * S + 8) * t2;
    if constexpr (Visc) {
      const double t3 = t[3];
      g0 += load4(Qj + 12) * t3, g1 += load4(Qj + S + 12) * t3;
      g2 += load4(Qj + 2 * S + 12) * t3, g3 += load4(Qj + 3 * S + 12) * t3;
    }
  }
  const v4 F[4] = {f0, f1, f2, f3}, G[4] = {g0, g1, g2, g3};
  for (int q = 0; q < 4; ++q)
    for (int c = 0; c < 3; ++c) {
      f[q][c] = F[q][c];
      if constexpr (Visc) lv[q][c] = G[q][c] - n0 * Q[S * (i + q) + 12 + c];
    }
}

/// The force formula on the padded δQ (scratch), plus the penalty's δg when given.
inline void force_pass(const Model& m, const TangentScratch& sc, bool with_dg,
                       Eigen::Matrix3Xd& df) {
  df.resize(3, m.n);
  const double* dQ = sc.dQ.data();
  auto add_dg = [&](int i) {
    if (with_dg)
      for (int c = 0; c < 3; ++c) df(c, i) += sc.dg(c, i);
  };
  auto row = [&](int i) {
    double lv[3];
    force_at<false, kQStrideRest>(m, dQ, i, df.data() + 3 * i, lv);
    add_dg(i);
  };
  auto quad = [&](int i) {
    double f[4][3];
    force_quad<false, kQStrideRest>(m.neighbor.data() + m.offset[i], m.pair_table.data(), dQ, i,
                                    m.n0, f, nullptr);
    for (int q = 0; q < 4; ++q) {
      std::copy(f[q], f[q] + 3, df.data() + 3 * (i + q));
      add_dg(i + q);
    }
  };
  for_rows(m, row, quad);
}

}  // namespace hmps::solver::detail
