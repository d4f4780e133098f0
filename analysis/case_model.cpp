#include "case_model.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <unordered_map>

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

// lattice index k of a centre (k + 1/2) l0
Eigen::Vector3i lattice_index(const Eigen::Vector3d& x, double l0) {
  return (x / l0).array().floor().cast<int>();
}

// a face load's share on particle i: it acts on the displacement extrapolated to the outer face
// of i's voxel by i's own gradient fit, u_face = u_i + H_i d (d = ±l0/2 along the axis), with
// H_i = Σ_j w_ij (u_j − u_i) ⊗ A_i⁻¹ r0_ij: neighbour j carries c_j = w_ij r0_ijᵀ A_i⁻¹ d of it and
// i the rest, the same resultant, and the first moment of the share placed on the face
// (Σ_j c_j r0_ij = d); its work is share · u_face. Checks that i lies on such a face.
// (With the quadratic fit, its quadratic: see add_face_loads.)
struct FaceShare {
  int particle;
  Eigen::Vector3d share;  // [N]
  Eigen::Vector3d d;      // particle centre to face centre [m]
};

void check_on_face(const Eigen::Matrix3Xd& X, double l0,
                   const std::unordered_map<std::int64_t, int>& index, int axis, int side,
                   const std::string& path, int i) {
  Eigen::Vector3i out = lattice_index(X.col(i), l0);
  out[axis] += side;
  if (!index.count(lattice_key(out))) return;
  char msg[300];
  std::snprintf(msg, sizeof msg,
                "the particle at (%g, %g, %g) m has a neighbour on its %c%c side: the region's "
                "particles must lie on a %c%c face of the lattice",
                X(0, i), X(1, i), X(2, i), side > 0 ? '+' : '-', 'x' + axis, side > 0 ? '+' : '-',
                'x' + axis);
  throw InputError(path + "/face", msg);
}

// with the quadratic fit the extrapolation is the fitted quadratic's, u_face = u_i + H_i d +
// c_i · (d_x², d_y², d_z², d_x d_y, d_x d_z, d_y d_z): c_j = g_e · d + y_e · monomials(d)
void add_face_loads(const std::vector<FaceShare>& shares, Model& m) {
  for (const FaceShare& f : shares) {
    const int i = f.particle;
    const Eigen::Vector3d g = Eigen::Map<const Eigen::Matrix3d>(m.ainv(i)) * f.d;
    Eigen::Matrix<double, 9, 1> dq;
    dq << f.d, f.d[0] * f.d[0], f.d[1] * f.d[1], f.d[2] * f.d[2], f.d[0] * f.d[1], f.d[0] * f.d[2],
        f.d[1] * f.d[2];
    double rest = 1;
    for (int e = m.offset[i]; e < m.offset[i + 1]; ++e) {
      const double c = m.quadratic() ? m.quad.w.col(e).dot(dq)
                                     : m.pair_table.col(m.pair_of(i, e)).head<3>().dot(g);
      m.load.col(m.neighbor[e]) += c * f.share;
      rest -= c;
    }
    m.load.col(i) += rest * f.share;
  }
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
  const WeightedFill lattice = fill_boxes_weighted(c.boxes, c.l0);
  const Eigen::Matrix3Xd& X = lattice.X;
  const int n = static_cast<int>(X.cols());
  // where particle i's material ends on side s (±1) of axis a, and its cross-section normal to a
  auto reach = [&](int i, int a, int s) { return lattice.reach(2 * a + (s > 0), i); };
  auto face_area = [&](int i, int a) {  // [-], 1 for a whole voxel face
    double f = 1;
    for (int t = 0; t < 3; ++t)
      if (t != a) f *= (reach(i, t, -1) + reach(i, t, 1)) / c.l0;
    return f;
  };
  if (n == 0) throw InputError("/lattice/boxes", "the boxes contain no particle centre");
  std::unordered_map<std::int64_t, int> index;  // lattice key -> particle (faces only)
  auto index_lattice = [&] {
    if (index.empty())
      for (int i = 0; i < n; ++i) index[lattice_key(lattice_index(X.col(i), c.l0))] = i;
  };
  std::vector<std::uint8_t> fixed(n, 0);
  // face constraints: a fixed point at the centre of each held voxel face (after the lattice)
  std::vector<Eigen::Vector3d> points;
  std::vector<std::uint8_t> point_fix;
  std::unordered_map<std::int64_t, int> point_of;  // the face (2 × lattice key + side) -> point
  for (const ConstraintSpec& s : c.constraints) {
    const std::vector<int> sel = select(X, s.region, c.l0);
    if (sel.empty()) throw InputError(s.path + "/region", "selects no particle");
    if (s.face_axis < 0) {
      for (int i : sel) fixed[i] |= s.fix;
      continue;
    }
    index_lattice();
    for (int i : sel) {
      check_on_face(X, c.l0, index, s.face_axis, s.face_side, s.path, i);
      // the face where the particle's material ends (its voxel's for voxel-aligned boxes); a
      // face closer than l0/4 to the centre holds the particle itself
      const double to_face = reach(i, s.face_axis, s.face_side);
      if (to_face < 0.25 * c.l0) {
        fixed[i] |= s.fix;
        continue;
      }
      Eigen::Vector3d p = X.col(i);
      p[s.face_axis] += to_face * s.face_side;
      const Eigen::Vector3i k2 = (2.0 * p / c.l0).array().round().cast<int>();
      const auto [it, fresh] = point_of.emplace(lattice_key(k2), static_cast<int>(points.size()));
      if (fresh) points.push_back(p), point_fix.push_back(0);
      point_fix[it->second] |= s.fix;
    }
  }
  const int np = static_cast<int>(points.size());
  Eigen::Matrix3Xd Xall(3, n + np);
  Xall.leftCols(n) = X;
  for (int q = 0; q < np; ++q) Xall.col(n + q) = points[q];
  fixed.insert(fixed.end(), point_fix.begin(), point_fix.end());
  check_rigid_motion(Xall, fixed);
  Eigen::Matrix3Xd load = Eigen::Matrix3Xd::Zero(3, n + np);
  std::vector<FaceShare> face;  // face loads, placed once the fits exist
  for (const LoadSpec& s : c.loads) {
    const std::vector<int> sel = select(X, s.region, c.l0);
    if (sel.empty()) throw InputError(s.path + "/region", "selects no particle");
    if (s.face_axis < 0) {  // a resultant over the region's volume
      double volume = 0;
      for (int i : sel) volume += lattice.weight[i];
      const Eigen::Vector3d share = s.force / volume;
      for (int i : sel) load.col(i) += lattice.weight[i] * share;
      continue;
    }
    // a uniform traction on the region's face, each particle's share its part of the face
    index_lattice();
    double area = 0;
    for (int i : sel) {
      check_on_face(X, c.l0, index, s.face_axis, s.face_side, s.path, i);
      area += face_area(i, s.face_axis);
    }
    for (int i : sel) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d[s.face_axis] = reach(i, s.face_axis, s.face_side) * s.face_side;
      face.push_back({i, face_area(i, s.face_axis) * (s.force / area), d});
    }
  }
  if (c.loads.empty()) throw InputError("/loads", "no load given: the static solution is zero");
  CaseModel cm;
  for (const ProbeSpec& p : c.output.probes) {
    std::vector<int> sel = select(X, p.region, c.l0);
    if (sel.empty()) throw InputError(p.path + "/region", "selects no particle");
    cm.probe_particles.push_back(std::move(sel));
  }
  try {
    cm.model = build_model(Xall, c.l0, c.re_factor, c.material, std::move(fixed), std::move(load));
    cm.model.stabilisation = c.stabilisation;
    cm.clamp_points = np;
    cm.weighted_particles = lattice.weighted;
    if (np > 0 || lattice.weighted > 0) {
      // the particles' volume weights; the points: in the fits, without energy (their
      // neighbours' fits hold them)
      cm.model.scale = lattice.weight;
      cm.model.scale.resize(n + np, 0.0);
    }
    if (c.fit == solver::Fit::quadratic) solver::make_quadratic(cm.model);
    add_face_loads(face, cm.model);
  } catch (const ModelError& e) {
    throw InputError("/lattice", e.message);
  }
  if (cm.model.load.isZero(0))
    throw InputError("/loads", "every force is zero: the static solution is zero");
  if (const std::string why =
          solver::excessive_particle_force(cm.model.load, c.material.youngs_modulus, c.l0);
      !why.empty())
    throw InputError("/loads", why);
  return cm;
}

}  // namespace hmps::analysis
