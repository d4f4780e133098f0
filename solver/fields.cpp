#include "fields.hpp"

#include "kernel_rows.hpp"

namespace hmps::solver {

using namespace detail;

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

Eigen::VectorXd deformation_determinant(const Model& model, const State& state) {
  Eigen::VectorXd det(model.n);
  for (int i = 0; i < model.n; ++i) {
    const Eigen::Map<const Eigen::Matrix3d> H(state.H.data() + 9 * i);
    det[i] = (Eigen::Matrix3d::Identity() + H).determinant();
  }
  return det;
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
  const bool bond = m.bond_penalty();
  const double* u = st.u.data();
  auto alpha = [&](int k) { return m.scale.empty() ? 1.0 : m.scale[k]; };
  // each particle's energy density ψ_j, penalty sum Σ_k w |u_k − u_j|² and moment M_j = H_j A_j
  // (ghosts: ψ and the sum of the source, M from their reflected H and A⁻¹)
  Eigen::VectorXd psi(n), sq = Eigen::VectorXd::Zero(n);
  TensorField M(9, n);
#pragma omp parallel for schedule(static)
  for (int j = 0; j < n; ++j) {
    const Eigen::Map<const Eigen::Matrix3d> H(st.H.data() + 9 * j);
    const Eigen::Matrix3d A = Eigen::Map<const Eigen::Matrix3d>(m.ainv(j)).inverse();
    Eigen::Map<Eigen::Matrix3d>(M.data() + 9 * j) = H * A;
    if (j >= real) continue;
    psi[j] = svk_energy(H, m.lambda, m.mu);
    if (bond) {
      double e;
      bond_row(m, u, st.H.data(), j, nullptr, -1, &e, nullptr);
      psi[j] += 0.5 * cs * e;
    } else if (cs > 0) {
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
      const Eigen::Vector4d tij = m.pair_table.col(m.pair_of(i, e));
      const Eigen::Vector3d t = -tij.head<3>();  // w r0_ji
      const double w = tij[3];
      const Eigen::Map<const Eigen::Matrix3d> Ainv(m.ainv(j));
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
        if (bond && j >= real) {
          // a ghost (no row): its source's row without the image of i, reflected
          const int g = j - real, src = m.mirror.source[g];
          const std::uint8_t flip = m.mirror.flip[g];
          Eigen::Vector3d xi = m.X.col(i);
          Eigen::Matrix3d Hs = H1;
          for (int a = 0; a < 3; ++a)
            if (flip >> a & 1) {
              xi[a] = m.X(a, j) + m.X(a, src) - xi[a];
              Hs.row(a) *= -1, Hs.col(a) *= -1;
            }
          int skip = -1;
          for (int f = m.offset[src]; f < m.offset[src + 1] && skip < 0; ++f)
            if ((m.X.col(m.neighbor[f]) - xi).norm() < 1e-6 * m.l0) skip = m.neighbor[f];
          double e;
          bond_row(m, u, st.H.data(), src, Hs.data(), skip, &e, nullptr);
          psi1 += 0.5 * cs * e;
        } else if (bond) {  // j's own residuals with its new fit (its neighbours' terms kept)
          double e;
          bond_row(m, u, st.H.data(), j, H1.data(), i, &e, nullptr);
          psi1 += 0.5 * cs * e;
        } else if (cs > 0) {
          psi1 += 0.5 * cs * (sq[j] - w * d.squaredNorm() - (H1.array() * M1.array()).sum());
        }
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
      const double w = m.weight(i, e);
      acc += w * (st.u.col(j) - st.u.col(i) - H * m.r0(i, e));
      sw += w;
    }
    hg[i] = sw > 0 ? acc.norm() / sw : 0.0;
  }
  return hg;
}

}  // namespace hmps::solver
