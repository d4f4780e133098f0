#include "kernels.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace hmps::solver {

namespace {
// doubles per particle in State::Q: three padded stress columns, the velocity, a pad
constexpr int kQStride = 16;
}  // namespace

State make_state(const Model& model) {
  State s;
  s.u.setZero(3, model.n);
  s.v.setZero(3, model.n);
  s.v_next.setZero(3, model.n);
  s.H.setZero(9, model.n);
  s.Q.setZero(kQStride, model.n);
  s.f.setZero(3, model.n);
  if (model.stabilisation > 0) s.g.setZero(3, model.n);
  s.blocks.resize((model.n + kBlockSize - 1) / kBlockSize);
  return s;
}

namespace {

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
  for (int e = m.offset[i]; e < m.offset[i + 1]; ++e) {
    const double w = table[4 * m.pair[e] + 3];
    const double* uj = u + 3 * m.neighbor[e];
    const double d0 = uj[0] - ui[0], d1 = uj[1] - ui[1], d2 = uj[2] - ui[2];
    lap[0] += w * d0, lap[1] += w * d1, lap[2] += w * d2;
    sq += w * (d0 * d0 + d1 * d1 + d2 * d2);
  }
  return sq;
}

// the same with pair weights (α_i + α_j) / 2: lap = Σ_j w ᾱ_ij (u_j − u_i)
inline void laplacian_row_scaled(const Model& m, const double* u, int i, double* lap) {
  const double* table = m.pair_table.data();
  const double ai = m.scale[i];
  lap[0] = lap[1] = lap[2] = 0;
  const double* ui = u + 3 * i;
  for (int e = m.offset[i]; e < m.offset[i + 1]; ++e) {
    const int j = m.neighbor[e];
    const double w = table[4 * m.pair[e] + 3] * 0.5 * (ai + m.scale[j]);
    const double* uj = u + 3 * j;
    lap[0] += w * (uj[0] - ui[0]), lap[1] += w * (uj[1] - ui[1]), lap[2] += w * (uj[2] - ui[2]);
  }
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
// table in order; other rows through their pair ids.
template <int KK, bool Lap = false>
inline void moment_row(const int* __restrict nb, const int* __restrict pid,
                       const double* __restrict table, int count, const double* __restrict u,
                       const double* __restrict ui, double* M, double* lap = nullptr) {
  v4 a0 = {0, 0, 0, 0}, a1 = a0, a2 = a0, a3 = a0, b0 = a0, b1 = a0, b2 = a0, b3 = a0;
  const v4 uiv = {ui[0], ui[1], ui[2], 0};
  const int K = KK > 0 ? KK : count;
  auto entry = [&](int k, v4& c0, v4& c1, v4& c2, v4& c3) {
    const double* uj = u + 3 * nb[k];
    const double* t = table + 4 * (KK > 0 ? k : pid[k]);
    const v4 d = v4{uj[0], uj[1], uj[2], 0} - uiv;
    c0 += d * t[0], c1 += d * t[1], c2 += d * t[2];
    if constexpr (Lap) c3 += d * t[3];  // the penalty's Σ w (u_j − u_i) in the same pass
  };
  // two interleaved accumulator sets halve the floating-point dependency chains
  int k = 0;
  for (; k + 1 < K; k += 2) {
    entry(k, a0, a1, a2, a3);
    entry(k + 1, b0, b1, b2, b3);
  }
  if (k < K) entry(k, a0, a1, a2, a3);
  a0 += b0, a1 += b1, a2 += b2;
  for (int r = 0; r < 3; ++r) M[r] = a0[r], M[3 + r] = a1[r], M[6 + r] = a2[r];
  if constexpr (Lap) {
    a3 += b3;
    for (int r = 0; r < 3; ++r) lap[r] = a3[r];
  }
}

// f = Σ_k Q_j t_k over a row, and (when Visc) lv = Σ_k w_k (v_j − v_i). Q_j is stored as three
// padded columns, so a neighbour costs three vector loads and three multiply-adds.
template <int KK, bool Visc>
inline void force_row(const int* __restrict nb, const int* __restrict pid,
                      const double* __restrict table, int count, const double* __restrict Q,
                      const double* __restrict vi, double* f, double* lv) {
  // two interleaved accumulator sets halve the floating-point dependency chains
  v4 fa = {0, 0, 0, 0}, fb = fa, la = fa, lb = fa;
  const v4 viv = Visc ? load4(vi) : fa;
  const int K = KK > 0 ? KK : count;
  auto entry = [&](int k, v4& acc, v4& lacc) {
    const double* Qj = Q + kQStride * nb[k];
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

// elastic force per unit volume of particle i (and the viscous sum when Visc)
template <bool Visc>
inline void force_at(const Model& m, const double* Q, int i, double* f, double* lv) {
  const int b = m.offset[i], cnt = m.offset[i + 1] - b;
  const int* nb = m.neighbor.data() + b;
  const double* table = m.pair_table.data();
  const double* vi = Q + kQStride * i + 12;  // own velocity block
  if (m.kind[i] == StencilKind::full && cnt == 32) {
    force_row<32, Visc>(nb, nullptr, table, cnt, Q, vi, f, lv);
  } else {
    force_row<0, Visc>(nb, m.pair.data() + b, table, cnt, Q, vi, f, lv);
    // own term Q_i Σ_j w r0 (zero for complete stencils)
    const double* Qi = Q + kQStride * i;
    const double* s = m.wr_sum.data() + 3 * i;
    for (int r = 0; r < 3; ++r) f[r] += Qi[r] * s[0] + Qi[4 + r] * s[1] + Qi[8 + r] * s[2];
  }
}

// a mirrored model's ghosts: reflected copies of their sources' padded blocks (3×3 stress
// columns, then the velocity block when present) in State::Q's layout
void mirror_blocks(const Model& m, double* Q, bool velocity) {
  expand_mirror_tensors(m, Q, kQStride);
  if (!velocity) return;
  for (int g = 0; g < m.mirror.ghosts; ++g)
    for (int c = 0; c < 3; ++c)
      Q[kQStride * (m.real() + g) + 12 + c] =
          ((m.mirror.flip[g] >> c & 1) ? -1.0 : 1.0) * Q[kQStride * m.mirror.source[g] + 12 + c];
}

// δu with a mirrored model's ghost columns set (in the scratch), else δu itself
const double* with_ghosts(const Model& m, const Eigen::Matrix3Xd& du, TangentScratch& sc) {
  if (!m.mirrored()) return du.data();
  sc.du = du;
  expand_mirror(m, sc.du);
  return sc.du.data();
}

// a mirrored model's equations: real rows times ω_i, ghost rows zero
void weight_rows(const Model& m, Eigen::Matrix3Xd& f) {
  if (!m.mirrored()) return;
  const int real = m.real();
  for (int i = 0; i < real; ++i)
    if (m.mirror.weight[i] != 1) f.col(i) *= m.mirror.weight[i];
  f.rightCols(m.mirror.ghosts).setZero();
}

}  // namespace

StressSums compute_stress(const Model& m, State& st) {
  if (m.mirrored()) expand_mirror(m, st.u);
  const int K = m.stencil_size;
  const double* table = m.pair_table.data();
  const double* u = st.u.data();
  const double* v = st.v.data();
  const int* nbr = m.neighbor.data();
  const int* pid = m.pair.data();
  const int* off = m.offset.data();
  const StencilKind* kind = m.kind.data();
  const double cs = m.stab_coef();
  const bool scaled = !m.scale.empty();
  if (cs > 0 && st.g.cols() != m.n) st.g.setZero(3, m.n);
  for_blocks(m.n, st.blocks, [&](int i, BlockSums& s) {
    double M[9];
    const double* ui = u + 3 * i;
    const int b = off[i];
    if (kind[i] == StencilKind::full && K == 32)
      moment_row<32>(nbr + b, nullptr, table, K, u, ui, M);
    else
      moment_row<0>(nbr + b, pid + b, table, off[i + 1] - b, u, ui, M);
    const double* Ai = m.Ainv.data() + 9 * i;
    double* H = st.H.data() + 9 * i;
    mul33(M, Ai, H);
    double P[9], det = 1;
    double psi = svk(H, m.lambda, m.mu, P, det);
    double Q[9];
    mul33(P, Ai, Q);
    if (cs > 0) {
      // penalty: Σ_j w |d_ij|² = Σ_j w |Δu|² − H : M (H = M A⁻¹ is the least-squares fit)
      double lap[3];
      const double sq = laplacian_row(m, u, i, lap);
      double hm = 0;
      for (int k = 0; k < 9; ++k) hm += H[k] * M[k], Q[k] -= cs * H[k];
      psi += 0.5 * cs * (sq - hm);
      if (scaled) laplacian_row_scaled(m, u, i, lap);
      for (int c = 0; c < 3; ++c) st.g(c, i) = 2 * cs * lap[c];
    }
    if (scaled) {  // α_i on the particle's energy: its Q and ψ (the Laplacian has ᾱ_ij)
      for (int k = 0; k < 9; ++k) Q[k] *= m.scale[i];
      psi *= m.scale[i];
    }
    double* Qi = st.Q.data() + kQStride * i;  // padded columns, then the velocity
    for (int c = 0; c < 3; ++c)
      Qi[4 * c] = Q[3 * c], Qi[4 * c + 1] = Q[3 * c + 1], Qi[4 * c + 2] = Q[3 * c + 2];
    Qi[12] = v[3 * i], Qi[13] = v[3 * i + 1], Qi[14] = v[3 * i + 2];
    s.a += m.mirror.weight.empty() ? psi : m.mirror.weight[i] * psi;
    s.lo = std::min(s.lo, det);
    if (!std::isfinite(psi)) s.finite = false;
  });
  if (m.mirrored()) {
    mirror_blocks(m, st.Q.data(), true);
    expand_mirror_tensors(m, st.H.data());
  }
  StressSums out;
  out.min_det = std::numeric_limits<double>::infinity();
  for (const BlockSums& b : st.blocks) {
    out.elastic_energy += b.a;
    out.min_det = std::min(out.min_det, b.lo);
    out.finite = out.finite && b.finite;
  }
  out.elastic_energy *= m.volume;
  return out;
}

void compute_force(const Model& m, const State& st, Eigen::Matrix3Xd& f) {
  f.resize(3, m.n);
  const double* Q = st.Q.data();
#pragma omp parallel for schedule(static)
  for (int i = 0; i < m.n; ++i) {
    double lv[3];
    force_at<false>(m, Q, i, f.data() + 3 * i, lv);
    if (st.g.cols() == m.n)
      for (int c = 0; c < 3; ++c) f(c, i) += st.g(c, i);
  }
  weight_rows(m, f);
}

StepSums force_and_update(const Model& m, State& st, const StepParams& p) {
  const double* Q = st.Q.data();
  const double* v = st.v.data();
  double* vn = st.v_next.data();
  double* u = st.u.data();
  double* fo = st.f.data();
  const double* load = m.load.data();
  const double inv_rho = 1.0 / m.material.density;
  const double inv_mass = 1.0 / (m.material.density * m.volume);
  const double half_mass = 0.5 * m.material.density * m.volume;
  const double* g = st.g.cols() == m.n ? st.g.data() : nullptr;
  for_blocks(m.n, st.blocks, [&](int i, BlockSums& s) {
    double f[3], lv[3] = {0, 0, 0};
    if (p.visc != 0)
      force_at<true>(m, Q, i, f, lv);
    else
      force_at<false>(m, Q, i, f, lv);
    if (g)
      for (int c = 0; c < 3; ++c) f[c] += g[3 * i + c];
    const std::uint8_t fx = m.fixed[i];
    // a mirrored model's load is ω-weighted: the particle's own load is load / ω
    const double wi = m.mirror.weight.empty() ? 1.0 : m.mirror.weight[i];
    double ke = 0;
    for (int c = 0; c < 3; ++c) {
      const double pl = p.load_scale * load[3 * i + c];
      const double a = f[c] * inv_rho + (wi > 0 ? pl / wi : 0.0) * inv_mass + p.visc * lv[c];
      const bool fixed = fx >> c & 1;
      const double vc = fixed ? 0.0 : v[3 * i + c] + p.dt * a;
      vn[3 * i + c] = vc;
      const double du = p.dt * vc;
      u[3 * i + c] += du;
      fo[3 * i + c] = f[c];
      ke += vc * vc;
      s.c += pl * du;
      if (!fixed) {
        const double r = wi * m.volume * f[c] + pl;
        s.a += r * r;
      }
    }
    s.b += ke;
    if (!std::isfinite(ke)) s.finite = false;
  });
  StepSums out;
  for (const BlockSums& b : st.blocks) {
    out.residual2 += b.a;
    out.kinetic += b.b;
    out.work += b.c;
    out.finite = out.finite && b.finite;
  }
  out.kinetic *= half_mass;
  st.v.swap(st.v_next);
  st.time += p.dt;
  ++st.step;
  return out;
}

namespace {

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
    moment_row<0, Lap>(m.neighbor.data() + b, m.pair.data() + b, m.pair_table.data(),
                       m.offset[i + 1] - b, d, d + 3 * i, dM, lap);
  mul33(dM, m.Ainv.data() + 9 * i, dH);
}

// δQ (column-major 3×3) into its padded slot
inline void store_padded(const double* dQ, double* q) {
  for (int c = 0; c < 3; ++c)
    q[4 * c] = dQ[3 * c], q[4 * c + 1] = dQ[3 * c + 1], q[4 * c + 2] = dQ[3 * c + 2],
          q[4 * c + 3] = 0;
}

// the force formula on the padded δQ, plus the penalty's δg when given
void force_pass(const Model& m, const TangentScratch& sc, bool with_dg, Eigen::Matrix3Xd& df) {
  df.resize(3, m.n);
#pragma omp parallel for schedule(static)
  for (int i = 0; i < m.n; ++i) {
    double lv[3];
    force_at<false>(m, sc.dQ.data(), i, df.data() + 3 * i, lv);
    if (with_dg)
      for (int c = 0; c < 3; ++c) df(c, i) += sc.dg(c, i);
  }
}

}  // namespace

void tangent_product(const Model& m, const State& st, const Eigen::Matrix3Xd& du,
                     TangentScratch& sc, Eigen::Matrix3Xd& df) {
  const double* d = with_ghosts(m, du, sc);  // the ghosts follow their sources
  sc.dQ.resize(kQStride, m.n);               // every slot the force pass reads is written below
  const double cs = m.stab_coef();
  if (cs > 0) sc.dg.resize(3, m.n);
    // pass 1: δQ_i from δu
#pragma omp parallel for schedule(static)
  for (int i = 0; i < m.n; ++i) {
    double dH[9], lap[3];
    const bool fused = cs > 0 && m.scale.empty();
    if (fused)
      delta_h<true>(m, d, i, dH, lap);
    else
      delta_h(m, d, i, dH);
    const double* Ai = m.Ainv.data() + 9 * i;
    const Eigen::Map<const Eigen::Matrix3d> dHm(dH);
    double dQ[9];
    const double* Hi = st.H.data() + 9 * i;
    if (std::all_of(Hi, Hi + 9, [](double h) { return h == 0; })) {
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
    store_padded(dQ, sc.dQ.data() + kQStride * i);
  }
  if (m.mirrored()) mirror_blocks(m, sc.dQ.data(), false);
  // pass 2: the force formula on δQ
  force_pass(m, sc, cs > 0, df);
  weight_rows(m, df);
}

void geometric_product(const Model& m, const TensorField& S, const Eigen::Matrix3Xd& du,
                       TangentScratch& sc, Eigen::Matrix3Xd& df) {
  sc.dQ.resize(kQStride, m.n);  // every slot the force pass reads is written below
  const double* d = with_ghosts(m, du, sc);
#pragma omp parallel for schedule(static)
  for (int i = 0; i < m.n; ++i) {
    double dH[9], dP[9], dQ[9];
    delta_h(m, d, i, dH);
    mul33(dH, S.data() + 9 * i, dP);
    mul33(dP, m.Ainv.data() + 9 * i, dQ);
    store_padded(dQ, sc.dQ.data() + kQStride * i);
  }
  if (m.mirrored()) mirror_blocks(m, sc.dQ.data(), false);
  force_pass(m, sc, false, df);
  weight_rows(m, df);
}

void stress_at(const Model& m, const State& st, int i, Eigen::Matrix3d& F, Eigen::Matrix3d& S) {
  const Eigen::Map<const Eigen::Matrix3d> H(st.H.data() + 9 * i);
  const Eigen::Matrix3d E = 0.5 * (H + H.transpose() + H.transpose() * H);
  S = 2 * m.mu * E;
  S.diagonal().array() += m.lambda * E.trace();
  F = Eigen::Matrix3d::Identity() + H;
}

namespace {
// ψ of the St. Venant–Kirchhoff model from H (column-major) [J/m³]
inline double svk_energy(const Eigen::Matrix3d& H, double lambda, double mu) {
  const Eigen::Matrix3d E = 0.5 * (H + H.transpose() + H.transpose() * H);
  const double tr = E.trace();
  return mu * E.squaredNorm() + 0.5 * lambda * tr * tr;
}
}  // namespace

Eigen::VectorXd strain_energy_density(const Model& m, const State& st) {
  Eigen::VectorXd psi(m.n);
  for (int i = 0; i < m.n; ++i)
    psi[i] = svk_energy(Eigen::Map<const Eigen::Matrix3d>(st.H.data() + 9 * i), m.lambda, m.mu);
  return psi;
}

Eigen::Matrix3d cauchy_at(const Model& m, const State& st, int i) {
  Eigen::Matrix3d F, S;
  stress_at(m, st, i, F, S);
  return F * S * F.transpose() / F.determinant();
}

TensorField cauchy_stress(const Model& m, const State& st) {
  TensorField sig(9, m.n);
  for (int i = 0; i < m.n; ++i)
    Eigen::Map<Eigen::Matrix3d>(sig.col(i).data()) = cauchy_at(m, st, i);
  return sig;
}

Eigen::VectorXd von_mises(const Model& m, const State& st) {
  Eigen::VectorXd vm(m.n);
  for (int i = 0; i < m.n; ++i) {
    const Eigen::Matrix3d s = cauchy_at(m, st, i);
    const Eigen::Matrix3d dev = s - s.trace() / 3 * Eigen::Matrix3d::Identity();
    vm[i] = std::sqrt(1.5 * dev.squaredNorm());
  }
  return vm;
}

Eigen::VectorXd removal_energy(const Model& m, const State& st) {
  const int n = m.n, real = m.real();
  const double cs = m.stab_coef();
  const double* u = st.u.data();
  auto alpha = [&](int k) { return m.scale.empty() ? 1.0 : m.scale[k]; };
  // each particle's energy density ψ_j, penalty sum Σ_k w |u_k − u_j|² and moment M_j = H_j A_j
  // (ghosts: ψ and the sum of the source, M from their reflected H and A⁻¹)
  Eigen::VectorXd psi(n), sq = Eigen::VectorXd::Zero(n);
  TensorField M(9, n);
#pragma omp parallel for schedule(static)
  for (int j = 0; j < n; ++j) {
    const Eigen::Map<const Eigen::Matrix3d> H(st.H.data() + 9 * j);
    const Eigen::Matrix3d A = Eigen::Map<const Eigen::Matrix3d>(m.Ainv.data() + 9 * j).inverse();
    Eigen::Map<Eigen::Matrix3d>(M.data() + 9 * j) = H * A;
    if (j >= real) continue;
    psi[j] = svk_energy(H, m.lambda, m.mu);
    if (cs > 0) {
      double lap[3];
      sq[j] = laplacian_row(m, u, j, lap);
      psi[j] +=
          0.5 * cs *
          (sq[j] - (H.array() * Eigen::Map<const Eigen::Matrix3d>(M.data() + 9 * j).array()).sum());
    }
  }
  for (int g = 0; g < m.mirror.ghosts; ++g)
    psi[real + g] = psi[m.mirror.source[g]], sq[real + g] = sq[m.mirror.source[g]];
  // R_i: own energy, and what each neighbour's fit loses without i
  Eigen::VectorXd R(real);
#pragma omp parallel for schedule(static)
  for (int i = 0; i < real; ++i) {
    double r = alpha(i) * psi[i];
    const Eigen::Vector3d ui(u + 3 * i);
    for (int e = m.offset[i]; e < m.offset[i + 1]; ++e) {
      const int j = m.neighbor[e];
      const Eigen::Vector4d tij = m.pair_table.col(m.pair[e]);
      const Eigen::Vector3d t = -tij.head<3>();  // w r0_ji
      const double w = tij[3];
      const Eigen::Map<const Eigen::Matrix3d> Ainv(m.Ainv.data() + 9 * j);
      const Eigen::Vector3d sA = Ainv * t;
      const double den = w - t.dot(sA);  // (A − t tᵀ / w)⁻¹ by Sherman–Morrison
      double lost = psi[j];
      if (den > 1e-8 * w) {
        const Eigen::Matrix3d Ainv1 = Ainv + sA * sA.transpose() / den;
        const Eigen::Vector3d d = ui - Eigen::Vector3d(u + 3 * j);
        const Eigen::Matrix3d M1 =
            Eigen::Map<const Eigen::Matrix3d>(M.data() + 9 * j) - d * t.transpose();
        const Eigen::Matrix3d H1 = M1 * Ainv1;
        double psi1 = svk_energy(H1, m.lambda, m.mu);
        if (cs > 0)
          psi1 += 0.5 * cs * (sq[j] - w * d.squaredNorm() - (H1.array() * M1.array()).sum());
        lost = psi[j] - psi1;
      }
      r += alpha(j) * lost;
    }
    R[i] = m.volume * r;
  }
  return R;
}

Eigen::VectorXd hourglass_indicator(const Model& m, const State& st) {
  Eigen::VectorXd hg(m.n);
  for (int i = 0; i < m.n; ++i) {
    const Eigen::Map<const Eigen::Matrix3d> H(st.H.data() + 9 * i);
    Eigen::Vector3d acc = Eigen::Vector3d::Zero();
    double sw = 0;
    for (int e = m.offset[i]; e < m.offset[i + 1]; ++e) {
      const int j = m.neighbor[e];
      const double w = m.weight(e);
      acc += w * (st.u.col(j) - st.u.col(i) - H * m.r0(e));
      sw += w;
    }
    hg[i] = sw > 0 ? acc.norm() / sw : 0.0;
  }
  return hg;
}

}  // namespace hmps::solver
