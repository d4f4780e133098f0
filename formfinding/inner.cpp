#include "inner.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <memory>

#include "solver/block_jacobi.hpp"
#include "solver/buckling.hpp"
#include "solver/cg.hpp"
#include "solver/kernels.hpp"
#include "solver/model.hpp"
#include "solver/newton.hpp"
#include "solver/quadratic.hpp"

namespace hmps::formfinding {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// the model of the solid sites (particles in site order, no load) and each particle's site;
// with `mirror` only the symmetric part's sites are particles, followed by ghosts (the sites
// across the planes that they neighbour); throws solver::ModelError
struct SolidModel {
  solver::Model model;
  std::vector<int> site;  ///< per particle (ghosts too), its site
};
SolidModel solid_model(const Sites& s, const std::vector<std::uint8_t>& solid,
                       const solver::Material& material, double stabilisation, solver::Fit fit,
                       bool mirror = false, const InnerCache* prev = nullptr,
                       int* reused = nullptr) {
  SolidModel sm;
  for (int i = 0; i < s.n; ++i)
    if (solid[i] && (!mirror || s.mirror_rep[i] == i)) sm.site.push_back(i);
  const int n = static_cast<int>(sm.site.size());
  std::vector<int> particle(s.n, -1);
  for (int p = 0; p < n; ++p) particle[sm.site[p]] = p;
  // mirror: the solid sites across the planes that real particles neighbour become ghosts of
  // their images on the low side, numbered after the real particles in site order
  solver::Mirror mi;
  if (mirror) {
    std::vector<std::uint8_t> need(s.n, 0);
    for (int p = 0; p < n; ++p)
      for (int e = s.near_offset[sm.site[p]]; e < s.near_offset[sm.site[p] + 1]; ++e)
        if (solid[s.near_index[e]] && particle[s.near_index[e]] < 0) need[s.near_index[e]] = 1;
    for (int j = 0; j < s.n; ++j)
      if (need[j]) {
        particle[j] = static_cast<int>(sm.site.size());
        sm.site.push_back(j);
        mi.source.push_back(particle[s.mirror_rep[j]]);
        mi.flip.push_back(s.mirror_flip[j]);
      }
  }
  const int all = static_cast<int>(sm.site.size());
  // neighbour lists: the lattice's lists filtered by the solid set (no search), rows ascending
  solver::NeighborLists nl;
  nl.offset.reserve(all + 1);
  nl.offset.push_back(0);
  nl.index.reserve(s.near_index.size());
  for (int p = 0; p < n; ++p) {
    const int i = sm.site[p];
    const size_t row = nl.index.size();
    for (int e = s.near_offset[i]; e < s.near_offset[i + 1]; ++e)
      if (solid[s.near_index[e]]) nl.index.push_back(particle[s.near_index[e]]);
    if (mirror) std::sort(nl.index.begin() + static_cast<long>(row), nl.index.end());
    nl.offset.push_back(static_cast<int>(nl.index.size()));
  }
  nl.offset.resize(all + 1, nl.offset.back());  // ghosts have no rows
  Eigen::Matrix3Xd X(3, all);
  std::vector<std::uint8_t> fixed(all);
  for (int p = 0; p < all; ++p) X.col(p) = s.x.col(sm.site[p]), fixed[p] = s.fixed[sm.site[p]];
  solver::BuildOptions bo;
  bo.neighbors = &nl;
  if (mirror) {
    mi.planes = s.planes;
    mi.ghosts = all - n;
    bo.mirror = &mi;
  }
  // incremental: a real particle whose neighbourhood within re kept its solid set keeps the
  // earlier model's row and moment matrix
  std::vector<int> reuse_from, renumber;
  if (prev && prev->valid && prev->mirrored == mirror) {
    std::vector<std::uint8_t> changed(s.n);
    for (int i = 0; i < s.n; ++i) changed[i] = solid[i] != prev->solid[i];
    std::vector<int> before(s.n, -1);
    for (int q = 0; q < prev->model.real(); ++q) before[prev->site[q]] = q;
    reuse_from.assign(all, -1);
    for (int p = 0; p < n; ++p) {
      const int i = sm.site[p];
      if (before[i] < 0) continue;
      bool same = true;
      for (int e = s.near_offset[i]; e < s.near_offset[i + 1] && same; ++e)
        same = !changed[s.near_index[e]];
      if (same) reuse_from[p] = before[i];
    }
    renumber.resize(prev->site.size());
    for (size_t q = 0; q < prev->site.size(); ++q) renumber[q] = particle[prev->site[q]];
    bo.previous = &prev->model;
    bo.reuse_from = &reuse_from;
    bo.renumber = &renumber;
    bo.reused = reused;
  }
  sm.model = solver::build_model(X, s.l0, s.re / s.l0, material, fixed,
                                 Eigen::Matrix3Xd::Zero(3, all), bo);
  sm.model.stabilisation = stabilisation;
  if (fit == solver::Fit::quadratic) solver::make_quadratic(sm.model);
  return sm;
}

// adds to each supported particle's sensitivity ½ Rᵀ K_ii⁻¹ R over its fixed components: R the
// reaction −(V f_i + load_i), K_ii the diagonal stiffness block (both ω-weighted in a mirrored
// model, like the particle's energy)
void add_support_release(const solver::Model& m, const solver::State& st, Eigen::VectorXd& sens) {
  Eigen::Matrix3Xd f;
  solver::compute_force(m, st, f);
  const Eigen::Matrix<double, 9, Eigen::Dynamic> D = solver::stiffness_diagonal_blocks(m, &m.fixed);
  for (int p = 0; p < m.real(); ++p) {
    const std::uint8_t fx = m.fixed[p];
    if (!fx) continue;
    const Eigen::Vector3d R = -(m.volume * f.col(p) + m.load.col(p));
    // restricted to the fixed components: the free rows and columns become the identity
    Eigen::Matrix3d K = Eigen::Map<const Eigen::Matrix3d>(D.col(p).data());
    Eigen::Vector3d Rf = R;
    for (int c = 0; c < 3; ++c)
      if (!(fx >> c & 1)) K.row(c).setZero(), K.col(c).setZero(), K(c, c) = 1, Rf[c] = 0;
    sens[p] += 0.5 * Rf.dot(K.ldlt().solve(Rf));
  }
}

// whether the solid set is mirror symmetric
bool symmetric_form(const Sites& s, const std::vector<std::uint8_t>& solid) {
  for (int i = 0; i < s.n; ++i)
    if (solid[i] != solid[s.mirror_rep[i]]) return false;
  return true;
}
// the warm start of a site without a valid one: the mean of its face neighbours' values that
// are `usable` (0 when none is)
Eigen::Vector3d face_mean(const Sites& s, int i, const Eigen::Matrix3Xd& u,
                          const std::vector<std::uint8_t>& usable) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int cnt = 0;
  for (int j : s.face[i])
    if (j >= 0 && usable[j]) sum += u.col(j), ++cnt;
  return cnt ? Eigen::Vector3d(sum / cnt) : Eigen::Vector3d::Zero();
}

// refined sites per site, r³
int children(const Sites& s) { return s.refinement * s.refinement * s.refinement; }

// the solid set of the refined lattice: every child as its site
std::vector<std::uint8_t> fine_solid(const Sites& s, const std::vector<std::uint8_t>& solid) {
  const int r3 = children(s);
  std::vector<std::uint8_t> f(s.fine->n);
  for (int k = 0; k < s.fine->n; ++k) f[k] = solid[k / r3];
  return f;
}

}  // namespace

Eigen::Matrix3Xd refine_displacement(const Sites& s, const std::vector<std::uint8_t>& solid,
                                     const Eigen::Matrix3Xd& warm,
                                     const std::vector<std::uint8_t>* valid) {
  const int r = s.refinement, r3 = children(s);
  Eigen::Matrix3Xd u = warm;
  std::vector<std::uint8_t> ok(s.n);
  for (int i = 0; i < s.n; ++i) ok[i] = solid[i] && (!valid || (*valid)[i]);
  for (int i = 0; i < s.n; ++i)
    if (solid[i] && !ok[i]) u.col(i) = face_mean(s, i, warm, ok);
  Eigen::Matrix3Xd f = Eigen::Matrix3Xd::Zero(3, s.fine->n);
  for (int i = 0; i < s.n; ++i) {
    if (!solid[i]) continue;
    Eigen::Matrix3d g = Eigen::Matrix3d::Zero();  // column a: ∂u/∂x_a [-]
    for (int a = 0; a < 3; ++a) {
      const int lo = s.face[i][2 * a], hi = s.face[i][2 * a + 1];
      const bool l = lo >= 0 && ok[lo], h = hi >= 0 && ok[hi];
      if (l && h)
        g.col(a) = (u.col(hi) - u.col(lo)) / (2 * s.l0);
      else if (h)
        g.col(a) = (u.col(hi) - u.col(i)) / s.l0;
      else if (l)
        g.col(a) = (u.col(i) - u.col(lo)) / s.l0;
    }
    for (int c = 0; c < r3; ++c) {
      const Eigen::Vector3d off((c / (r * r) + 0.5) / r - 0.5, (c / r % r + 0.5) / r - 0.5,
                                (c % r + 0.5) / r - 0.5);
      f.col(static_cast<long>(r3) * i + c) = u.col(i) + g * (off * s.l0);
    }
  }
  return f;
}

namespace {
// analyse() on the refined lattice (Sites::fine), its results gathered to the sites: the
// children's sensitivities summed (the energy lost when the whole voxel goes, to first order),
// stresses the largest, displacements and warm starts the mean
InnerResult analyse_refined(const Sites& s, const std::vector<std::uint8_t>& solid,
                            const solver::Material& material, const InnerOptions& o,
                            std::vector<Eigen::Matrix3Xd>& warm,
                            const std::vector<std::uint8_t>* warm_valid, InnerCache* cache) {
  const Sites& f = *s.fine;
  const int r3 = children(s);
  InnerOptions fo = o;
  if (!o.site_scale.empty()) {
    fo.site_scale.resize(f.n);
    for (int k = 0; k < f.n; ++k) fo.site_scale[k] = o.site_scale[k / r3];
  }
  const std::vector<std::uint8_t> fsolid = fine_solid(s, solid);
  // the same form from the starts the last analysis returned: its fine solutions, else the
  // site values moved to the children
  const bool resume =
      cache && o.site_scale.empty() && cache->valid && cache->solid == fsolid &&
      cache->site_solution.size() == warm.size() &&
      std::equal(warm.begin(), warm.end(), cache->site_solution.begin(),
                 [](const auto& a, const auto& b) { return a.cols() == b.cols() && a == b; });
  std::vector<Eigen::Matrix3Xd> fw;
  if (resume)
    fw = cache->fine_solution;
  else
    for (const auto& w : warm) fw.push_back(refine_displacement(s, solid, w, warm_valid));
  InnerResult r = analyse(f, fsolid, material, fo, fw, nullptr, cache);
  if (!r.ok) {
    if (cache) cache->site_solution.clear();
    return r;
  }
  r.particles = static_cast<int>(std::count(solid.begin(), solid.end(), 1));
  const Eigen::VectorXd sens = std::move(r.sensitivity), vm = std::move(r.von_mises);
  const Eigen::Matrix3Xd disp = std::move(r.displacement);
  r.sensitivity = Eigen::VectorXd::Zero(s.n);
  r.von_mises = Eigen::VectorXd::Zero(s.n);
  r.displacement = Eigen::Matrix3Xd::Zero(3, s.n);
  for (int k = 0; k < f.n; ++k) {
    const int i = k / r3;
    if (!solid[i]) continue;
    r.sensitivity[i] += sens[k];
    r.von_mises[i] = std::max(r.von_mises[i], vm[k]);
    r.displacement.col(i) += disp.col(k) / r3;
  }
  for (size_t c = 0; c < warm.size(); ++c)
    for (int i = 0; i < s.n; ++i)
      if (solid[i])
        warm[c].col(i) = fw[c].middleCols(static_cast<long>(r3) * i, r3).rowwise().mean();
  if (cache && o.site_scale.empty())
    cache->fine_solution = std::move(fw), cache->site_solution = warm;
  return r;
}
}  // namespace

InnerResult analyse(const Sites& s, const std::vector<std::uint8_t>& solid,
                    const solver::Material& material, const InnerOptions& o,
                    std::vector<Eigen::Matrix3Xd>& warm,
                    const std::vector<std::uint8_t>* warm_valid, InnerCache* cache) {
  if (s.fine) return analyse_refined(s, solid, material, o, warm, warm_valid, cache);
  InnerResult r;
  const auto t0 = std::chrono::steady_clock::now();
  const bool scaled = !o.site_scale.empty();
  r.mirrored =
      o.mirror && !o.static_solve && !scaled && s.symmetric_loads && symmetric_form(s, solid);
  // the model (and its solver) of this form: the cached one when it is this form's, else a new
  // one, built incrementally from the cache's and left there
  const bool same_form = cache && !scaled && cache->valid && cache->mirrored == r.mirrored &&
                         cache->model.stabilisation == o.stabilisation &&
                         cache->model.fit == o.fit && cache->solid == solid;
  SolidModel sm;
  if (same_form) {
    r.reused_rows = cache->model.real();
    ++cache->reused_models;
  } else {
    try {
      sm = solid_model(s, solid, material, o.stabilisation, o.fit, r.mirrored,
                       scaled ? nullptr : cache, &r.reused_rows);
    } catch (const solver::ModelError& e) {
      r.message = e.message;
      return r;
    }
    if (cache && !scaled) {
      cache->cg.reset();  // it refers to the cached model
      cache->model = std::move(sm.model);
      cache->site = std::move(sm.site);
      cache->solid = solid;
      cache->mirrored = r.mirrored;
      cache->valid = true;  // the model is the form's whatever its solves give
    }
  }
  const bool cached = cache && !scaled;  // the model and its solver live in the cache
  solver::Model& model = cached ? cache->model : sm.model;
  const std::vector<int>& site = cached ? cache->site : sm.site;
  if (scaled) {
    model.scale.resize(model.n);
    for (int p = 0; p < model.n; ++p) model.scale[p] = o.site_scale[site[p]];
  }
  std::vector<int> of_site;  // mirror: the real particle of each low-side site
  if (r.mirrored) {
    of_site.assign(s.n, -1);
    for (int p = 0; p < model.real(); ++p) of_site[site[p]] = p;
  }
  const int n = model.real();  // ghosts (after the real particles) follow their sources
  r.particles = static_cast<int>(std::count(solid.begin(), solid.end(), 1));
  r.solved = n;
  const double factor = model.mirror_factor();
  r.build_s = seconds_since(t0);

  const auto t1 = std::chrono::steady_clock::now();
  const int cases = static_cast<int>(s.loads.size());
  r.compliance.assign(cases, 0);
  r.sensitivity = Eigen::VectorXd::Zero(s.n);
  r.von_mises = Eigen::VectorXd::Zero(s.n);
  r.displacement = Eigen::Matrix3Xd::Zero(3, s.n);
  solver::State st = solver::make_state(model, solver::Motion::statics);
  solver::NewtonOptions no;
  no.tolerance = o.tolerance;
  no.max_cg = o.max_cg;
  no.linear = o.linear;
  // one preconditioner (the multigrid hierarchy) for every solve on this form, the cached
  // model's kept with it
  // (a given static solve brings its own)
  std::unique_ptr<solver::TangentCG> own;
  solver::TangentCG* cg = nullptr;
  if (!o.static_solve) {
    if (cached && !cache->cg)
      cache->cg = std::make_unique<solver::TangentCG>(model, no.preconditioner, no.multigrid);
    if (!cached) own = std::make_unique<solver::TangentCG>(model, no.preconditioner, no.multigrid);
    cg = cached ? cache->cg.get() : own.get();
  }
  auto solve = [&](const solver::NewtonOptions& opt, solver::NewtonStats& ns) {
    return o.static_solve ? o.static_solve(model, st, opt, &ns)
                          : solver::solve_newton(model, st, opt, &ns, cg);
  };
  for (int c = 0; c < cases; ++c) {
    // the self-weight a particle carries in this case [N], in −z (thinned with site_scale)
    const double sw = c < static_cast<int>(s.self_weight.size()) ? s.self_weight[c] : 0.0;
    const Eigen::Vector3d weight(0, 0, -sw);
    for (int p = 0; p < n; ++p)
      model.load.col(p) = (r.mirrored ? model.mirror.weight[p] : 1.0) * s.loads[c].col(site[p]) +
                          (scaled ? o.site_scale[site[p]] - 1 : 0.0) * weight;
    // warm start; sites new to the form take their solid face neighbours' mean
    for (int p = 0; p < n; ++p) {
      const int i = site[p];
      st.u.col(p) = !warm_valid || (*warm_valid)[i] ? Eigen::Vector3d(warm[c].col(i))
                                                    : face_mean(s, i, warm[c], *warm_valid);
    }
    solver::zero_fixed(model, st.u);
    solver::NewtonStats ns;
    solver::StaticResult res = solve(no, ns);
    if (res.stop != solver::Stop::converged && !o.linear) {
      // the warm start can sit where the tangent is indefinite (particles whose neighbourhood
      // changed carry strains of the old form): restart from this form's linear solution, and
      // failing that follow the load path from the unloaded state; only if that fails too is
      // the loss of stability the structure's
      st.u.setZero();
      solver::NewtonOptions lin = no;
      lin.linear = true;
      res = solve(lin, ns);
      if (res.stop == solver::Stop::converged) res = solve(no, ns);
      if (res.stop != solver::Stop::converged && !o.static_solve) {
        st.u.setZero();
        solver::PathOptions po;
        po.newton = no;
        res = solver::solve_newton_path(model, st, 0, 1, po, &ns, {}, cg);
      }
    }
    r.newton += ns.newton_iterations;
    r.cg += ns.cg_iterations;
    if (res.stop != solver::Stop::converged) {
      r.message = "load case " + std::to_string(c) + ": " + res.message;
      return r;
    }
    // (the solve left H at the solution: solver::StaticResult's contract)
    r.compliance[c] = factor * (model.load.array() * st.u.array()).sum();
    r.objective += s.case_weight[c] * r.compliance[c];
    // sensitivity per particle [J]: the energy lost when it is taken out (its own and what its
    // neighbours' fits lose), or its own strain energy V ψ_i
    Eigen::VectorXd sens =
        model.quadratic()
            ? Eigen::VectorXd(model.volume * solver::quadratic_energy_density(model, st))
        : o.removal_energy
            ? solver::removal_energy(model, st)
            : Eigen::VectorXd(model.volume * solver::strain_energy_density(model, st));
    if (o.support_release) add_support_release(model, st, sens);
    // a design-dependent load: a removed particle takes its self-weight w_i with it, which
    // lowers the compliance by 2 w_i · u_i to first order; with it, 2 (R_i − w_i · u_i) stays a
    // lower bound of the compliance change, C' ≥ 2 f'·u − uᵀK'u = C + 2 R_i − 2 w_i · u_i
    if (sw > 0)
      for (int p = 0; p < n; ++p)
        sens[p] += sw * (scaled ? o.site_scale[site[p]] : 1.0) * st.u(2, p);
    const Eigen::VectorXd vm = solver::von_mises(model, st);
    for (int p = 0; p < n; ++p) {
      const int i = site[p];
      r.sensitivity[i] += s.case_weight[c] * sens[p];
      r.von_mises[i] = std::max(r.von_mises[i], vm[p]);
      warm[c].col(i) = st.u.col(p);
      if (c == 0) r.displacement.col(i) = st.u.col(p);
    }
    if (r.mirrored)  // the sites across the planes: their images' values, reflected
      for (int i = 0; i < s.n; ++i) {
        const int k = s.mirror_rep[i];
        if (!solid[i] || k == i) continue;
        r.sensitivity[i] += s.case_weight[c] * sens[of_site[k]];
        r.von_mises[i] = std::max(r.von_mises[i], vm[of_site[k]]);
        Eigen::Vector3d u = st.u.col(of_site[k]);
        for (int a = 0; a < 3; ++a)
          if (s.mirror_flip[i] >> a & 1) u[a] = -u[a];
        warm[c].col(i) = u;
        if (c == 0) r.displacement.col(i) = u;
      }
  }
  r.solve_s = seconds_since(t1);
  r.ok = true;
  return r;
}

InnerCache::InnerCache() = default;
InnerCache::~InnerCache() = default;

BucklingPass buckling_pass(const Sites& s, const std::vector<std::uint8_t>& solid,
                           const solver::Material& material, double stabilisation,
                           solver::Fit fit) {
  if (s.fine) {  // on the refined lattice, each site's indicator its children's largest
    BucklingPass bp = buckling_pass(*s.fine, fine_solid(s, solid), material, stabilisation, fit);
    const int r3 = children(s);
    Eigen::VectorXd ind = Eigen::VectorXd::Zero(s.n);
    for (int k = 0; k < s.fine->n; ++k) ind[k / r3] = std::max(ind[k / r3], bp.indicator[k]);
    bp.indicator = std::move(ind);
    return bp;
  }
  BucklingPass bp;
  const auto t0 = std::chrono::steady_clock::now();
  bp.indicator = Eigen::VectorXd::Zero(s.n);
  SolidModel sm = solid_model(s, solid, material, stabilisation, fit);
  for (int p = 0; p < sm.model.n; ++p) sm.model.load.col(p) = s.loads[0].col(sm.site[p]);
  solver::BucklingOptions bo;
  bo.modes = 1;
  bo.lanczos_steps = 24;
  bo.cg_tolerance = 1e-6;
  // linear_buckling skips the eigen solve when no particle is in compression
  const solver::BucklingResult br = solver::linear_buckling(sm.model, bo);
  bp.compressed = br.compressed;
  if (br.ok) {
    bp.ok = true;
    bp.load_factor = br.load_factors[0];
    for (int p = 0; p < sm.model.n; ++p) bp.indicator[sm.site[p]] = br.indicator[p];
  }
  bp.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return bp;
}

}  // namespace hmps::formfinding
