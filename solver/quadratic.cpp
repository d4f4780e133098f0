#include "quadratic.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "kernel_rows.hpp"

namespace hmps::solver {

using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;
using Coef = Eigen::Matrix<double, 3, 6>;  // Hessian coefficients c, column m = monomial m

namespace {

// the monomial of ∂²/∂x_b∂x_d among x², y², z², xy, xz, yz, and its factor (u_a,bb = 2 c_bb)
constexpr int kMono[3][3] = {{0, 3, 4}, {3, 1, 5}, {4, 5, 2}};
constexpr double kFac[3][3] = {{2, 1, 1}, {1, 2, 1}, {1, 1, 2}};

// relative eigenvalue below which a quadratic direction of a stencil counts as unresolved
constexpr double kUnresolved = 1e-6;

// the axes along which particle i's member is at most two layers thick (QuadraticFit::thin)
inline std::uint8_t thin_axes(const Model& m, int i) {
  return m.quad.thin.empty() ? 0 : m.quad.thin[i];
}

// the sign a reflection of the axes `flip` gives component a, and monomial m
inline double axis_sign(std::uint8_t flip, int a) { return (flip >> a & 1) ? -1.0 : 1.0; }
constexpr int kMonoAxes[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
inline double mono_sign(std::uint8_t flip, int m) {
  return axis_sign(flip, kMonoAxes[m][0]) * axis_sign(flip, kMonoAxes[m][1]);
}

// a mirrored model's ghosts: reflected copies of their sources' columns of a field of (3×3
// tensor at `t`, 3×6 coefficients at `c`; either may be −1) with `stride` doubles per particle
void mirror_field(const Model& m, double* x, int stride, int t, int c) {
  const int real = m.real();
  for (int g = 0; g < m.mirror.ghosts; ++g) {
    const std::uint8_t fl = m.mirror.flip[g];
    const double* src = x + static_cast<long>(stride) * m.mirror.source[g];
    double* dst = x + static_cast<long>(stride) * (real + g);
    if (t >= 0)
      for (int col = 0; col < 3; ++col)
        for (int r = 0; r < 3; ++r)
          dst[t + 3 * col + r] = axis_sign(fl, r) * axis_sign(fl, col) * src[t + 3 * col + r];
    if (c >= 0)
      for (int mo = 0; mo < 6; ++mo)
        for (int a = 0; a < 3; ++a)
          dst[c + 3 * mo + a] = axis_sign(fl, a) * mono_sign(fl, mo) * src[c + 3 * mo + a];
  }
}

// the six monomials of r
Eigen::Matrix<double, 6, 1> monomials(const Vec3& r) {
  Eigen::Matrix<double, 6, 1> q;
  q << r[0] * r[0], r[1] * r[1], r[2] * r[2], r[0] * r[1], r[0] * r[2], r[1] * r[2];
  return q;
}

// K_d (K_d(a, b) = u_a,bd) from the coefficients
void slices(const Coef& c, Mat3 K[3]) {
  for (int d = 0; d < 3; ++d)
    for (int b = 0; b < 3; ++b) K[d].col(b) = kFac[b][d] * c.col(kMono[b][d]);
}

// ∂/∂c from ∂/∂K_d
Coef gather_slices(const Mat3 Z[3]) {
  Coef R = Coef::Zero();
  for (int d = 0; d < 3; ++d)
    for (int b = 0; b < 3; ++b) R.col(kMono[b][d]) += kFac[b][d] * Z[d].col(b);
  return R;
}

// C : X for a symmetric X
Mat3 elastic(const Mat3& X, double lambda, double mu) {
  Mat3 S = 2 * mu * X;
  S.diagonal().array() += lambda * X.trace();
  return S;
}

// C* : X, C condensed to plane stress along the axes in `thin` (bit a): the normal strains
// along them are free, set so that S_aa = 0 (one axis: β = −S_aa / (2μ + λ); two: a 2×2 system)
Mat3 elastic(const Mat3& X, double lambda, double mu, std::uint8_t thin) {
  if (thin == 0) return elastic(X, lambda, mu);
  Mat3 S = elastic(X, lambda, mu);
  int ax[3], n = 0;
  for (int a = 0; a < 3; ++a)
    if (thin >> a & 1) ax[n++] = a;
  if (n == 1) {
    const double beta = -S(ax[0], ax[0]) / (2 * mu + lambda);
    S.diagonal().array() += lambda * beta;
    S(ax[0], ax[0]) += 2 * mu * beta;
  } else {  // two (three would leave no stiffness: treated as two)
    const double a = 2 * mu + lambda, b = lambda, det = a * a - b * b;
    const double s0 = S(ax[0], ax[0]), s1 = S(ax[1], ax[1]);
    const double b0 = -(a * s0 - b * s1) / det, b1 = -(a * s1 - b * s0) / det;
    S.diagonal().array() += lambda * (b0 + b1);
    S(ax[0], ax[0]) += 2 * mu * b0;
    S(ax[1], ax[1]) += 2 * mu * b1;
  }
  return S;
}

Mat3 sym(const Mat3& X) { return 0.5 * (X + X.transpose()); }

// energy density of (H, c) [J/m³]; P = ∂ψ/∂H, R = ∂ψ/∂c
double energy(const Mat3& H, const Coef& c, double lambda, double mu, double k, std::uint8_t thin,
              Mat3& P, Coef& R, double& det) {
  const Mat3 F = Mat3::Identity() + H;
  const Mat3 E = 0.5 * (H + H.transpose() + H.transpose() * H);
  const Mat3 S = elastic(E, lambda, mu, thin);
  P = F * S;
  det = F.determinant();
  double psi = 0.5 * (E.cwiseProduct(S)).sum();
  Mat3 K[3], Z[3];
  slices(c, K);
  for (int d = 0; d < 3; ++d) {
    const Mat3 D = sym(F.transpose() * K[d]);
    const Mat3 Sd = elastic(D, lambda, mu, thin);
    psi += 0.5 * k * (D.cwiseProduct(Sd)).sum();
    P += k * K[d] * Sd;
    Z[d] = k * F * Sd;
  }
  R = gather_slices(Z);
  return psi;
}

// the linearisation at the reference state (H = 0, c = 0: the small-strain analysis)
void energy_tangent_reference(const Mat3& dH, const Coef& dc, double lambda, double mu, double k,
                              std::uint8_t thin, Mat3& dP, Coef& dR) {
  dP = elastic(sym(dH), lambda, mu, thin);
  Mat3 dK[3], dZ[3];
  slices(dc, dK);
  for (int d = 0; d < 3; ++d) dZ[d] = k * elastic(sym(dK[d]), lambda, mu, thin);
  dR = gather_slices(dZ);
}

// the linearisation of energy()'s P and R at (H, c) in the direction (dH, dc)
void energy_tangent(const Mat3& H, const Coef& c, const Mat3& dH, const Coef& dc, double lambda,
                    double mu, double k, std::uint8_t thin, Mat3& dP, Coef& dR) {
  const Mat3 F = Mat3::Identity() + H;
  const Mat3 E = 0.5 * (H + H.transpose() + H.transpose() * H);
  const Mat3 S = elastic(E, lambda, mu, thin);
  const Mat3 dS = elastic(sym(dH.transpose() * F), lambda, mu, thin);
  dP = dH * S + F * dS;
  Mat3 K[3], dK[3], dZ[3];
  slices(c, K);
  slices(dc, dK);
  for (int d = 0; d < 3; ++d) {
    const Mat3 Sd = elastic(sym(F.transpose() * K[d]), lambda, mu, thin);
    const Mat3 dSd = elastic(sym(dH.transpose() * K[d] + F.transpose() * dK[d]), lambda, mu, thin);
    dP += k * (dK[d] * Sd + K[d] * dSd);
    dZ[d] = k * (dH * Sd + F * dSd);
  }
  dR = gather_slices(dZ);
}

// H = Σ_e (u_j − u_i) g_eᵀ and c = Σ_e (u_j − u_i) y_eᵀ over row i
void fit_row(const Model& m, const double* u, int i, Mat3& H, Coef& c) {
  Eigen::Matrix<double, 3, 9> acc = Eigen::Matrix<double, 3, 9>::Zero();
  const Vec3 ui(u + 3 * i);
  const int b = m.offset[i];
  // a complete stencil's weights are shared (and stay in cache)
  const double* W = m.kind[i] == StencilKind::full && m.quad.full.cols() > 0
                        ? m.quad.full.data() - 9L * b
                        : m.quad.w.data();
  for (int e = b; e < m.offset[i + 1]; ++e)
    acc.noalias() += (Vec3(u + 3 * m.neighbor[e]) - ui) *
                     Eigen::Map<const Eigen::Matrix<double, 1, 9>>(W + 9L * e);
  H = acc.leftCols<3>();
  c = acc.rightCols<6>();
}

// the bond-averaged penalty of row i on the field u with gradients Hf (9×n): T = −c_s Σ w d r0ᵀ
// (∂/∂H_i of the penalty), g = 2 c_s Σ w d (its direct force); returns ½ c_s Σ w |d|²
double penalty_row(const Model& m, const double* u, const double* Hf, int i, double cs, Mat3& T,
                   Vec3& g) {
  const double* Hi = Hf + 9 * i;
  const double* ui = u + 3 * i;
  const double* table = m.pair_table.data();
  const double* r0 = m.quad.r0.data();
  const bool scaled = !m.scale.empty();
  double t[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0}, gs[3] = {0, 0, 0}, e2 = 0;
  for (int e = m.offset[i]; e < m.offset[i + 1]; ++e) {
    const int j = m.neighbor[e], p = m.pair_of(i, e);
    // stiffness factors: the pair's (α_i + α_j) / 2 (the two rows' terms of one bond)
    const double w = table[4 * p + 3] * (scaled ? 0.5 * (m.scale[i] + m.scale[j]) : 1.0);
    const double* r = r0 + 3 * p;
    const double* Hj = Hf + 9 * j;
    const double* uj = u + 3 * j;
    double wd[3];
    for (int a = 0; a < 3; ++a) {
      // column-major: (H r)_a = Σ_b H[3 b + a] r_b
      const double hr =
          (Hi[a] + Hj[a]) * r[0] + (Hi[3 + a] + Hj[3 + a]) * r[1] + (Hi[6 + a] + Hj[6 + a]) * r[2];
      const double d = uj[a] - ui[a] - 0.5 * hr;
      wd[a] = w * d;
      e2 += wd[a] * d;
      gs[a] += wd[a];
    }
    for (int b = 0; b < 3; ++b)
      for (int a = 0; a < 3; ++a) t[3 * b + a] += wd[a] * r[b];
  }
  T = -cs * Eigen::Map<const Mat3>(t);
  g = 2 * cs * Eigen::Map<const Vec3>(gs);
  return 0.5 * cs * e2;
}

// f_i from a PR field (27×n, see State::PR) and a direct force g (3×n or null)
void force_from(const Model& m, const double* PR, const double* g, int i, double* f) {
  Vec3 acc = Vec3::Zero();
  const int b = m.offset[i];
  const double* W = m.quad.shared_rev.size() == static_cast<size_t>(m.n) && m.quad.shared_rev[i]
                        ? m.quad.full_rev.data() - 9L * b
                        : m.quad.wrev.data();
  for (int e = b; e < m.offset[i + 1]; ++e) {
    const double* pj = PR + 27 * m.neighbor[e];
    const double* ws = W + 9L * e;
    // Σ_k PR_j[:, k] w_k over the 9 columns of (∂ψ/∂H, ∂ψ/∂c), column-major
    for (int k = 0; k < 9; ++k) acc += ws[k] * Eigen::Map<const Vec3>(pj + 3 * k);
  }
  const double* pi = PR + 27 * i;
  const auto s = m.quad.sum.col(i);
  acc = -acc + Eigen::Map<const Mat3>(pi) * s.head<3>() +
        Eigen::Map<const Coef>(pi + 9) * s.tail<6>();
  for (int c = 0; c < 3; ++c) f[c] = acc[c] + (g ? g[3 * i + c] : 0.0);
}

}  // namespace

void make_quadratic(Model& m) {
  const int E = m.entries();
  QuadraticFit& q = m.quad;
  q.w.setZero(9, E);
  q.sum.setZero(9, m.n);
  q.reverse.assign(E, -1);
  q.rflip.assign(E, 0);
  q.thin.assign(m.n, 0);
  long unresolved = 0;
  const double l0 = m.l0;
  const int real = m.real();
#pragma omp parallel for schedule(dynamic, 64) reduction(+ : unresolved)
  for (int i = 0; i < real; ++i) {
    const int b = m.offset[i], cnt = m.offset[i + 1] - b;
    // the fit in units of l0: linear block A, coupling S, quadratic block orthogonalised
    Mat3 A = Mat3::Zero();
    Eigen::Matrix<double, 3, 6> S = Eigen::Matrix<double, 3, 6>::Zero();
    for (int e = b; e < b + cnt; ++e) {
      const Vec3 r = m.r0(i, e) / l0;
      const double w = m.weight(i, e);
      A += w * r * r.transpose();
      S += w * r * monomials(r).transpose();
    }
    const Mat3 Ai = A.inverse();
    Eigen::Matrix<double, 6, 6> G = Eigen::Matrix<double, 6, 6>::Zero();
    for (int e = b; e < b + cnt; ++e) {
      const Vec3 r = m.r0(i, e) / l0;
      const Eigen::Matrix<double, 6, 1> qp = monomials(r) - S.transpose() * (Ai * r);
      G += m.weight(i, e) * qp * qp.transpose();
    }
    // pseudo-inverse: directions the stencil does not resolve stay out of the fit
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(G);
    const double top = std::max(es.eigenvalues().maxCoeff(), 1e-300);
    Eigen::Matrix<double, 6, 1> inv = Eigen::Matrix<double, 6, 1>::Zero();
    for (int k = 0; k < 6; ++k) {
      if (es.eigenvalues()[k] > kUnresolved * top)
        inv[k] = 1 / es.eigenvalues()[k];
      else
        ++unresolved;
    }
    // the axes along which the stencil (the particle included) has at most two layers: a² is
    // then a multiple of a and 1 there, and the normal strain cannot vary across the member
    std::uint8_t thin = 0;
    for (int a = 0; a < 3; ++a) {
      long lo = 0, hi = 0;
      for (int e = b; e < b + cnt; ++e) {
        const long o = std::lround(m.r0(i, e)[a] / l0);
        lo = std::min(lo, o), hi = std::max(hi, o);
      }
      if (hi - lo <= 1) thin |= std::uint8_t(1u << a);
    }
    // three thin axes would leave a particle without stiffness: keep the fit's own energy
    q.thin[i] = thin == 7 ? 0 : thin;
    const Eigen::Matrix<double, 6, 6> Gp =
        es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
    for (int e = b; e < b + cnt; ++e) {
      const Vec3 r = m.r0(i, e) / l0;
      const double w = m.weight(i, e);
      const Eigen::Matrix<double, 6, 1> qp = monomials(r) - S.transpose() * (Ai * r);
      const Eigen::Matrix<double, 6, 1> y = w * (Gp * qp);
      q.w.col(e).head<3>() = Ai * (w * r - S * y) / l0;
      q.w.col(e).tail<6>() = y / (l0 * l0);
      q.sum.col(i) += q.w.col(e);
      // the entry (j, i); for a ghost j, the entry (its source, the image of i)
      int j = m.neighbor[e];
      Vec3 xi = m.X.col(i);
      if (j >= real) {
        const int g = j - real;
        q.rflip[e] = m.mirror.flip[g];
        for (const MirrorPlane& p : m.mirror.planes)
          if (q.rflip[e] >> p.axis & 1) xi[p.axis] = 2 * p.at - xi[p.axis];
        j = m.mirror.source[g];
      }
      for (int f = m.offset[j]; f < m.offset[j + 1]; ++f)
        if (q.rflip[e] ? (m.X.col(m.neighbor[f]) - xi).squaredNorm() < 1e-12 * l0 * l0
                       : m.neighbor[f] == i)
          q.reverse[e] = f;
    }
  }
  // the reverse weights in row order (a ghost's: its source's entry, reflected)
  q.wrev.resize(9, E);
  for (int e = 0; e < m.offset[real]; ++e) {
    if (q.reverse[e] < 0) continue;  // reported below
    q.wrev.col(e) = q.w.col(q.reverse[e]);
    if (const std::uint8_t fl = q.rflip[e]; fl != 0) {
      for (int b = 0; b < 3; ++b) q.wrev(b, e) *= axis_sign(fl, b);
      for (int mo = 0; mo < 6; ++mo) q.wrev(3 + mo, e) *= mono_sign(fl, mo);
    }
  }
  // the complete stencil's shared weights (every full row computes the same, in stencil order)
  q.full.resize(9, 0);
  q.full_rev.resize(9, 0);
  q.shared_rev.assign(m.n, 0);
  const int K = m.stencil_size;
  for (int i = 0; i < real && q.full.cols() == 0; ++i)
    if (m.kind[i] == StencilKind::full && m.offset[i + 1] - m.offset[i] == K) {
      q.full = q.w.middleCols(m.offset[i], K);
      q.full_rev = q.full;
      q.full_rev.topRows<3>() *= -1;  // g(−r) = −g(r), y(−r) = y(r)
    }
  if (q.full.cols() > 0)
    for (int i = 0; i < real; ++i) {
      bool all = m.kind[i] == StencilKind::full;
      for (int e = m.offset[i]; e < m.offset[i + 1] && all; ++e)
        all = m.neighbor[e] < real && m.kind[m.neighbor[e]] == StencilKind::full;
      q.shared_rev[i] = all;
    }
  q.r0.resize(3, m.pair_table.cols());
  for (Eigen::Index p = 0; p < m.pair_table.cols(); ++p)
    q.r0.col(p) = m.pair_table.col(p).head<3>() / m.pair_table(3, p);
  if (std::find(q.reverse.begin(), q.reverse.begin() + m.offset[real], -1) !=
      q.reverse.begin() + m.offset[real])
    throw ModelError{"the quadratic fit needs symmetric neighbour lists"};
  q.unresolved = unresolved;
  m.fit = Fit::quadratic;
  m.quads.clear();  // the quads' passes are the linear fit's
}

StressSums quadratic_stress(const Model& m, State& st) {
  if (st.PR.cols() != m.n) st.PR.setZero(27, m.n);
  if (st.Hc.cols() != m.n) st.Hc.setZero(18, m.n);
  const double cs = m.stab_coef();
  if (cs > 0 && st.g.cols() != m.n) st.g.setZero(3, m.n);
  const double k = m.l0 * m.l0 / 12;
  if (m.mirrored()) expand_mirror(m, st.u);
  const double* u = st.u.data();
  const int real = m.real();
  auto omega = [&](int i) { return m.mirror.weight.empty() ? 1.0 : m.mirror.weight[i]; };
  detail::for_blocks(m.n, st.blocks, [&](int i, BlockSums& s) {
    if (i >= real) return;  // ghosts: their sources' values, reflected, below
    Mat3 H, P;
    Coef c, R;
    fit_row(m, u, i, H, c);
    double det = 1;
    double psi = energy(H, c, m.lambda, m.mu, k, thin_axes(m, i), P, R, det);
    if (!m.scale.empty()) psi *= m.scale[i], P *= m.scale[i], R *= m.scale[i];
    Eigen::Map<Mat3>(st.H.data() + 9 * i) = H;
    Eigen::Map<Coef>(st.Hc.data() + 18 * i) = c;
    double* pr = st.PR.data() + 27 * i;
    Eigen::Map<Mat3>{pr} = P;
    Eigen::Map<Coef>{pr + 9} = R;
    s.a += omega(i) * psi;
    s.lo = std::min(s.lo, det);
    if (!std::isfinite(psi)) s.finite = false;
  });
  if (m.mirrored()) {
    mirror_field(m, st.H.data(), 9, 0, -1);
    mirror_field(m, st.Hc.data(), 18, -1, 0);
  }
  double pen = 0;
  if (cs > 0) {
#pragma omp parallel for schedule(static) reduction(+ : pen)
    for (int i = 0; i < real; ++i) {
      Mat3 T;
      Vec3 g;
      pen += omega(i) * penalty_row(m, u, st.H.data(), i, cs, T, g);
      Eigen::Map<Mat3>(st.PR.data() + 27 * i) += T;
      st.g.col(i) = g;
    }
  }
  if (m.mirrored()) mirror_field(m, st.PR.data(), 27, 0, 9);
  StressSums out = detail::sum_stress(st.blocks, pen, m.volume);
  out.finite = out.finite && std::isfinite(pen);
  return out;
}

void quadratic_force_at(const Model& m, const State& st, int i, double* f) {
  force_from(m, st.PR.data(), st.g.cols() == m.n ? st.g.data() : nullptr, i, f);
}

Eigen::VectorXd quadratic_energy_density(const Model& m, const State& st) {
  const double cs = m.stab_coef();
  const double k = m.l0 * m.l0 / 12;
  const int real = m.real();
  Eigen::VectorXd psi(m.n);
#pragma omp parallel for schedule(static)
  for (int i = 0; i < real; ++i) {
    Mat3 P;
    Coef R;
    double det;
    psi[i] = energy(Eigen::Map<const Mat3>(st.H.data() + 9 * i),
                    Eigen::Map<const Coef>(st.Hc.data() + 18 * i), m.lambda, m.mu, k,
                    thin_axes(m, i), P, R, det);
    if (!m.scale.empty()) psi[i] *= m.scale[i];
    if (cs > 0) {
      Mat3 T;
      Vec3 g;
      psi[i] += penalty_row(m, st.u.data(), st.H.data(), i, cs, T, g);
    }
  }
  for (int g = 0; g < m.mirror.ghosts; ++g) psi[real + g] = psi[m.mirror.source[g]];
  return psi;
}

void quadratic_tangent(const Model& m, const State& st, const Eigen::Matrix3Xd& du,
                       TangentScratch& sc, Eigen::Matrix3Xd& df) {
  const double cs = m.stab_coef();
  const double k = m.l0 * m.l0 / 12;
  sc.dPR.resize(27, m.n);
  sc.dH.resize(9, m.n);
  if (cs > 0) sc.dg.setZero(3, m.n);
  const double* d = detail::with_ghosts(m, du, sc);  // the ghosts follow their sources
  const int real = m.real();
#pragma omp parallel for schedule(static)
  for (int i = 0; i < real; ++i) {
    Mat3 dH, dP;
    Coef dc, dR;
    fit_row(m, d, i, dH, dc);
    const Mat3 H =
        st.H.cols() == m.n ? Mat3(Eigen::Map<const Mat3>(st.H.data() + 9 * i)) : Mat3::Zero();
    const Coef c =
        st.Hc.cols() == m.n ? Coef(Eigen::Map<const Coef>(st.Hc.data() + 18 * i)) : Coef::Zero();
    if (H.isZero(0) && c.isZero(0))
      energy_tangent_reference(dH, dc, m.lambda, m.mu, k, thin_axes(m, i), dP, dR);
    else
      energy_tangent(H, c, dH, dc, m.lambda, m.mu, k, thin_axes(m, i), dP, dR);
    if (!m.scale.empty()) dP *= m.scale[i], dR *= m.scale[i];
    Eigen::Map<Mat3>(sc.dH.data() + 9 * i) = dH;
    double* pr = sc.dPR.data() + 27 * i;
    Eigen::Map<Mat3>{pr} = dP;
    Eigen::Map<Coef>{pr + 9} = dR;
  }
  if (m.mirrored()) mirror_field(m, sc.dH.data(), 9, 0, -1);
  if (cs > 0) {
    // the penalty is quadratic in u: its derivative is itself on δu and δH
#pragma omp parallel for schedule(static)
    for (int i = 0; i < real; ++i) {
      Mat3 T;
      Vec3 g;
      penalty_row(m, d, sc.dH.data(), i, cs, T, g);
      Eigen::Map<Mat3>(sc.dPR.data() + 27 * i) += T;
      sc.dg.col(i) = g;
    }
  }
  if (m.mirrored()) mirror_field(m, sc.dPR.data(), 27, 0, 9);
  df.resize(3, m.n);
  const double* g = cs > 0 ? sc.dg.data() : nullptr;
#pragma omp parallel for schedule(static)
  for (int i = 0; i < m.n; ++i) force_from(m, sc.dPR.data(), g, i, df.data() + 3 * i);
  detail::weight_rows(m, df);
}

void quadratic_geometric(const Model& m, const TensorField& S, const Eigen::Matrix3Xd& du,
                         TangentScratch& sc, Eigen::Matrix3Xd& df) {
  sc.dPR.setZero(27, m.n);
  const double* d = detail::with_ghosts(m, du, sc);
#pragma omp parallel for schedule(static)
  for (int i = 0; i < m.real(); ++i) {
    Mat3 dH;
    Coef dc;
    fit_row(m, d, i, dH, dc);
    Eigen::Map<Mat3>(sc.dPR.data() + 27 * i) =
        (m.scale.empty() ? 1.0 : m.scale[i]) * dH * Eigen::Map<const Mat3>(S.data() + 9 * i);
  }
  if (m.mirrored()) mirror_field(m, sc.dPR.data(), 27, 0, 9);
  df.resize(3, m.n);
#pragma omp parallel for schedule(static)
  for (int i = 0; i < m.n; ++i) force_from(m, sc.dPR.data(), nullptr, i, df.data() + 3 * i);
  detail::weight_rows(m, df);
}

Eigen::Matrix<double, 9, Eigen::Dynamic> quadratic_diagonal_blocks(const Model& m) {
  Eigen::Matrix<double, 9, Eigen::Dynamic> D =
      Eigen::Matrix<double, 9, Eigen::Dynamic>::Zero(9, m.n);
  const double k = m.l0 * m.l0 / 12;
  double alpha = 1;  // the stiffness factor of the particle whose energy is added
  // one particle's energy on the node with weights (g, y): the 3×3 block of V ψ's Hessian
  auto add = [&](int j, const Eigen::Matrix<double, 9, 1>& wv) {
    Eigen::Map<Mat3> B(D.col(j).data());
    auto term = [&](const Vec3& v, double s) {
      B += alpha * s * m.volume *
           (m.mu * v.squaredNorm() * Mat3::Identity() + (m.lambda + m.mu) * v * v.transpose());
    };
    term(wv.head<3>(), 1);
    for (int dd = 0; dd < 3; ++dd) {
      Vec3 v;
      for (int b = 0; b < 3; ++b) v[b] = kFac[b][dd] * wv[3 + kMono[b][dd]];
      term(v, k);
    }
  };
  for (int i = 0; i < m.real(); ++i) {
    alpha = m.scale.empty() ? 1.0 : m.scale[i];
    for (int e = m.offset[i]; e < m.offset[i + 1]; ++e) add(m.neighbor[e], m.quad.w.col(e));
    add(i, -m.quad.sum.col(i));
  }
  if (const double cs = m.stab_coef(); cs > 0)
    for (int i = 0; i < m.real(); ++i) {
      double sw = 0;
      for (int e = m.offset[i]; e < m.offset[i + 1]; ++e)
        sw +=
            m.weight(i, e) * (m.scale.empty() ? 1.0 : 0.5 * (m.scale[i] + m.scale[m.neighbor[e]]));
      Eigen::Map<Mat3>(D.col(i).data()).diagonal().array() += m.volume * 2 * cs * sw;
    }
  if (m.mirrored())
    for (int i = 0; i < m.real(); ++i) D.col(i) *= m.mirror.weight[i];
  return D;
}

}  // namespace hmps::solver
