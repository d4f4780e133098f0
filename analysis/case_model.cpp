#include "case_model.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>

#include "solver/quadratic.hpp"

namespace hmps::analysis {

using namespace hmps::io;
using namespace hmps::solver;

std::vector<int> select(const Eigen::Matrix3Xd& X, const Region& r, double l0) {
  std::vector<int> out;
  if (r.kind == Region::Kind::box) {
    const double tol = 1e-9 * l0;
    for (int i = 0; i < X.cols(); ++i)
      if (r.box.contains(X.col(i), tol)) out.push_back(i);
  } else if (X.cols() > 0) {
    int best = 0;
    double bd = std::numeric_limits<double>::infinity();
    for (int i = 0; i < X.cols(); ++i) {
      const double d = (X.col(i) - r.point).squaredNorm();
      if (d < bd) bd = d, best = i;
    }
    if (std::sqrt(bd) <= l0) out.push_back(best);
  }
  return out;
}

namespace {

// the constraints must hold every rigid-body motion
void check_rigid_motion(const Eigen::Matrix3Xd& X, const std::vector<std::uint8_t>& fixed) {
  const std::string motion = solver::free_rigid_motion(X, fixed);
  if (motion.empty()) return;
  throw InputError("/constraints", motion == "all"
                                       ? "no particle is constrained: the body can move rigidly"
                                       : "the constraints leave a rigid-body motion free (" +
                                             motion + "); add supports");
}

}  // namespace

CaseModel build_case_model(const AnalysisCase& c, double max_particles) {
  // an upper bound of the particle count before anything is allocated
  if (const double est = estimate_box_sites(c.boxes, c.l0); !(est <= max_particles)) {
    char msg[400];
    std::snprintf(msg, sizeof msg,
                  "the lattice would have up to %.3g particles at l0 = %g m (the sum over its "
                  "boxes), more than the limit %.3g: raise l0, shrink the boxes, or raise the "
                  "limit with --max-particles",
                  est, c.l0, max_particles);
    throw InputError("/lattice/l0", msg);
  }
  const Eigen::Matrix3Xd X = fill_boxes(c.boxes, c.l0);
  const int n = static_cast<int>(X.cols());
  if (n == 0) throw InputError("/lattice/boxes", "the boxes contain no particle centre");
  std::vector<std::uint8_t> fixed(n, 0);
  for (const ConstraintSpec& s : c.constraints) {
    const std::vector<int> sel = select(X, s.region, c.l0);
    if (sel.empty()) throw InputError(s.path + "/region", "selects no particle");
    for (int i : sel) fixed[i] |= s.fix;
  }
  check_rigid_motion(X, fixed);
  Eigen::Matrix3Xd load = Eigen::Matrix3Xd::Zero(3, n);
  for (const LoadSpec& s : c.loads) {
    const std::vector<int> sel = select(X, s.region, c.l0);
    if (sel.empty()) throw InputError(s.path + "/region", "selects no particle");
    for (int i : sel) load.col(i) += s.force / static_cast<double>(sel.size());
  }
  if (c.loads.empty()) throw InputError("/loads", "no load given: the static solution is zero");
  if (load.isZero(0))
    throw InputError("/loads", "every force is zero: the static solution is zero");
  if (const std::string why =
          solver::excessive_particle_force(load, c.material.youngs_modulus, c.l0);
      !why.empty())
    throw InputError("/loads", why);
  CaseModel cm;
  for (const ProbeSpec& p : c.output.probes) {
    std::vector<int> sel = select(X, p.region, c.l0);
    if (sel.empty()) throw InputError(p.path + "/region", "selects no particle");
    cm.probe_particles.push_back(std::move(sel));
  }
  try {
    cm.model = build_model(X, c.l0, c.re_factor, c.material, std::move(fixed), std::move(load));
    cm.model.stabilisation = c.stabilisation;
    if (c.fit == solver::Fit::quadratic) solver::make_quadratic(cm.model);
  } catch (const ModelError& e) {
    throw InputError("/lattice", e.message);
  }
  return cm;
}

}  // namespace hmps::analysis
