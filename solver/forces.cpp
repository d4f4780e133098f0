#include "forces.hpp"

#include <stdexcept>

#include "kernel_quads.hpp"
#include "quadratic.hpp"

namespace hmps::solver {

using namespace detail;

void compute_force(const Model& m, const State& st, Eigen::Matrix3Xd& f) {
  f.resize(3, m.n);
  if (m.quadratic()) {
#pragma omp parallel for schedule(static)
    for (int i = 0; i < m.n; ++i) quadratic_force_at(m, st, i, f.data() + 3 * i);
    weight_rows(m, f);
    return;
  }
  const double* Q = st.Q.data();
  const bool rest = st.Q.rows() == kQStrideRest;
  const bool with_g = st.g.cols() == m.n;
  auto add_g = [&](int i) {
    if (with_g)
      for (int c = 0; c < 3; ++c) f(c, i) += st.g(c, i);
  };
  auto row = [&](int i) {
    double lv[3];
    if (rest)
      force_at<false, kQStrideRest>(m, Q, i, f.data() + 3 * i, lv);
    else
      force_at<false, kQStride>(m, Q, i, f.data() + 3 * i, lv);
    add_g(i);
  };
  auto quad = [&](int i) {
    double fq[4][3];
    const int* nb = m.neighbor.data() + m.offset[i];
    if (rest)
      force_quad<false, kQStrideRest>(nb, m.pair_table.data(), Q, i, m.n0, fq, nullptr);
    else
      force_quad<false, kQStride>(nb, m.pair_table.data(), Q, i, m.n0, fq, nullptr);
    for (int q = 0; q < 4; ++q) {
      std::copy(fq[q], fq[q] + 3, f.data() + 3 * (i + q));
      add_g(i + q);
    }
  };
  for_rows(m, row, quad);
  weight_rows(m, f);
}

StepSums force_and_update(const Model& m, State& st, const StepParams& p) {
  if (st.v.cols() != m.n || st.v_next.cols() != m.n || st.f.cols() != m.n)
    throw std::logic_error("force_and_update needs a state made with Motion::dynamic");
  if (st.Q.rows() != kQStride)
    throw std::logic_error("force_and_update needs the velocity blocks of Motion::dynamic's Q");
  const double* Q = st.Q.data();
  const double* v = st.v.data();
  double* vn = st.v_next.data();
  double* u = st.u.data();
  double* fo = st.f.data();
  const double* load = m.load.data();
  const double inv_rho = 1.0 / m.material.density;
  const double inv_mass = 1.0 / (m.material.density * m.volume);
  const double half_mass = 0.5 * m.material.density * m.volume;
  const bool quad = m.quadratic();
  // the quadratic fit's force includes the penalty's direct part
  const double* g = st.g.cols() == m.n && !quad ? st.g.data() : nullptr;
  // the update of particle i from its elastic force f [N/m³] and viscous sum lv
  auto update = [&](int i, double* f, const double* lv, BlockSums& s) {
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
  };
  auto row = [&](int i, BlockSums& s) {
    double f[3], lv[3] = {0, 0, 0};
    if (quad) {
      quadratic_force_at(m, st, i, f);  // the penalty's direct force included
      if (p.visc != 0) laplacian_row(m, v, i, lv);
    } else if (p.visc != 0) {
      force_at<true, kQStride>(m, Q, i, f, lv);
    } else {
      force_at<false, kQStride>(m, Q, i, f, lv);
    }
    update(i, f, lv, s);
  };
  // a quad's four rows in one pass over the stencil (never a quadratic-fit model's)
  auto quad4 = [&](int i, BlockSums& s) {
    double f[4][3], lv[4][3] = {};
    const int* nb = m.neighbor.data() + m.offset[i];
    if (p.visc != 0)
      force_quad<true, kQStride>(nb, m.pair_table.data(), Q, i, m.n0, f, lv);
    else
      force_quad<false, kQStride>(nb, m.pair_table.data(), Q, i, m.n0, f, nullptr);
    for (int q = 0; q < 4; ++q) update(i + q, f[q], lv[q], s);
  };
  for_block_rows(m, st.blocks, row, quad4);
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

}  // namespace hmps::solver
