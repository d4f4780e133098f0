#include "inner.hpp"

#include <Eigen/Dense>
#include <chrono>

#include "solver/buckling.hpp"
#include "solver/kernels.hpp"
#include "solver/model.hpp"
#include "solver/newton.hpp"

namespace hmps::formfinding {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

InnerResult analyse(const Sites& s, const std::vector<std::uint8_t>& solid,
                    const solver::Material& material, const InnerOptions& o,
                    std::vector<Eigen::Matrix3Xd>& warm,
                    const std::vector<std::uint8_t>* warm_valid) {
  InnerResult r;
  const auto t0 = std::chrono::steady_clock::now();
  // particles = solid sites in site order
  std::vector<int> site;
  for (int i = 0; i < s.n; ++i)
    if (solid[i]) site.push_back(i);
  const int n = static_cast<int>(site.size());
  r.particles = n;
  Eigen::Matrix3Xd X(3, n);
  std::vector<std::uint8_t> fixed(n);
  for (int p = 0; p < n; ++p) X.col(p) = s.x.col(site[p]), fixed[p] = s.fixed[site[p]];
  solver::Material mat = material;
  mat.youngs_modulus *= o.stiffness_scale;
  solver::Model model;
  try {
    model = solver::build_model(X, s.l0, s.re / s.l0, mat, fixed, Eigen::Matrix3Xd::Zero(3, n));
    model.stabilisation = o.stabilisation;
  } catch (const solver::ModelError& e) {
    r.message = e.message;
    return r;
  }
  r.build_s = seconds_since(t0);

  const auto t1 = std::chrono::steady_clock::now();
  const int cases = static_cast<int>(s.loads.size());
  r.compliance.assign(cases, 0);
  r.sensitivity = Eigen::VectorXd::Zero(s.n);
  r.von_mises = Eigen::VectorXd::Zero(s.n);
  r.displacement = Eigen::Matrix3Xd::Zero(3, s.n);
  solver::State st = solver::make_state(model);
  solver::NewtonOptions no;
  no.tolerance = o.tolerance;
  no.linear = o.linear;
  for (int c = 0; c < cases; ++c) {
    for (int p = 0; p < n; ++p) model.load.col(p) = s.loads[c].col(site[p]);
    // warm start; sites new to the form take their solid face neighbours' mean
    for (int p = 0; p < n; ++p) {
      const int i = site[p];
      if (!warm_valid || (*warm_valid)[i]) {
        st.u.col(p) = warm[c].col(i);
        continue;
      }
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int cnt = 0;
      for (int j : s.face[i])
        if (j >= 0 && (*warm_valid)[j]) sum += warm[c].col(j), ++cnt;
      st.u.col(p) = cnt ? Eigen::Vector3d(sum / cnt) : Eigen::Vector3d::Zero();
    }
    for (int p = 0; p < n; ++p)
      for (int a = 0; a < 3; ++a)
        if (fixed[p] >> a & 1) st.u(a, p) = 0;
    st.v.setZero();
    solver::NewtonStats ns;
    const solver::StaticResult res = solver::solve_newton(model, st, no, &ns);
    r.newton += ns.newton_iterations;
    r.cg += ns.cg_iterations;
    if (res.stop != solver::Stop::converged) {
      r.message = "load case " + std::to_string(c) + ": " + res.message;
      return r;
    }
    solver::compute_stress(model, st);  // H at the solution
    r.compliance[c] = (model.load.array() * st.u.array()).sum();
    r.objective += s.case_weight[c] * r.compliance[c];
    const Eigen::VectorXd psi = solver::strain_energy_density(model, st);
    const Eigen::VectorXd vm = solver::von_mises(model, st);
    for (int p = 0; p < n; ++p) {
      const int i = site[p];
      r.sensitivity[i] += s.case_weight[c] * model.volume * psi[p];
      r.von_mises[i] = std::max(r.von_mises[i], vm[p]);
      warm[c].col(i) = st.u.col(p);
      if (c == 0) r.displacement.col(i) = st.u.col(p);
    }
  }
  r.solve_s = seconds_since(t1);
  r.ok = true;
  return r;
}

BucklingPass buckling_pass(const Sites& s, const std::vector<std::uint8_t>& solid,
                           const solver::Material& material, double stabilisation) {
  BucklingPass bp;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<int> site;
  for (int i = 0; i < s.n; ++i)
    if (solid[i]) site.push_back(i);
  const int n = static_cast<int>(site.size());
  Eigen::Matrix3Xd X(3, n), load(3, n);
  std::vector<std::uint8_t> fixed(n);
  for (int p = 0; p < n; ++p)
    X.col(p) = s.x.col(site[p]), fixed[p] = s.fixed[site[p]], load.col(p) = s.loads[0].col(site[p]);
  solver::Model model = solver::build_model(X, s.l0, s.re / s.l0, material, fixed, load);
  model.stabilisation = stabilisation;
  bp.indicator = Eigen::VectorXd::Zero(s.n);
  // compression first (a negative principal strain of the small-strain solution): no buckling
  // pass for a structure in tension only
  {
    solver::State st = solver::make_state(model);
    solver::NewtonOptions lin;
    lin.linear = true;
    lin.tolerance = 1e-6;
    if (solver::solve_newton(model, st, lin).stop != solver::Stop::converged) return bp;
    for (int p = 0; p < n && !bp.compressed; ++p) {
      const Eigen::Map<const Eigen::Matrix3d> H(st.H.data() + 9 * p);
      const Eigen::Matrix3d eps = 0.5 * (H + H.transpose());
      bp.compressed = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(eps).eigenvalues()[0] < 0;
    }
  }
  if (!bp.compressed) return bp;
  solver::BucklingOptions bo;
  bo.modes = 1;
  bo.lanczos_steps = 24;
  bo.cg_tolerance = 1e-6;
  const solver::BucklingResult br = solver::linear_buckling(model, bo);
  if (br.ok) {
    bp.ok = true;
    bp.load_factor = br.load_factors[0];
    for (int p = 0; p < n; ++p) bp.indicator[site[p]] = br.indicator[p];
  }
  bp.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return bp;
}

}  // namespace hmps::formfinding
