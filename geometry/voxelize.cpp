#include "voxelize.hpp"

#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <openvdb/tools/LevelSetUtil.h>
#include <openvdb/tools/MeshToVolume.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>

#include "io/json.hpp"
#include "solver/model.hpp"
#include "stl.hpp"
#include "surface.hpp"

namespace hmps::geometry {

using io::InputError;

namespace {

using Mask = openvdb::BoolGrid;

// no clipping: the lattice index range an int holds with room for the stencils
const openvdb::CoordBBox kNoClip(openvdb::Coord(-(1 << 30)), openvdb::Coord(1 << 30));

// index range of lattice centres (k + ½) l0 strictly inside [lo, hi], clipped to `clip` (in
// double before the cast to int, so that no bound overflows)
openvdb::CoordBBox index_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double l0,
                             const openvdb::CoordBBox& clip = kNoClip) {
  const double eps = 1e-9;
  openvdb::Coord a, b;
  for (int d = 0; d < 3; ++d) {
    const double from = std::max(std::ceil(lo[d] / l0 - 0.5 + eps), double(clip.min()[d]));
    const double to = std::min(std::floor(hi[d] / l0 - 0.5 - eps), double(clip.max()[d]));
    if (!(from <= to)) return openvdb::CoordBBox();  // empty (NaN too)
    a[d] = static_cast<int>(from);
    b[d] = static_cast<int>(to);
  }
  return openvdb::CoordBBox(a, b);
}

// level set → interior mask; the grids live in the shifted frame where voxel ijk sits at ijk l0
Mask::Ptr interior(const openvdb::FloatGrid& ls) {
  Mask::Ptr m = openvdb::tools::sdfInteriorMask(ls);
  m->tree().voxelizeActiveTiles();
  return m;
}

// the refusal of a domain beyond the particle limit
[[noreturn]] void too_many(const std::string& path, double estimate, double l0, double limit) {
  char msg[400];
  std::snprintf(msg, sizeof msg,
                "the domain would have up to %.3g particles at l0 = %g m (the bounding boxes of "
                "its bodies), more than the limit %.3g: raise l0, shrink the bodies, or raise the "
                "limit with --max-particles",
                estimate, l0, limit);
  throw InputError(path, msg);
}

// an STL body read and made a solid (welded, shells oriented), with what that took
struct StlSolid {
  std::vector<Shell> shells;
  Eigen::Vector3d lo, hi;  // bounding box [m]
};

StlSolid read_stl_body(const io::Body& b, double l0, double max_particles,
                       std::vector<std::string>& notes) {
  StlSolid s;
  TriangleMesh mesh;
  try {
    mesh = read_stl(b.stl.string());
  } catch (const std::exception& e) {
    throw InputError(b.path + "/stl", e.what());
  }
  // its bounding box, before a level set is allocated
  Eigen::Vector3d lo = mesh.vertices[0], hi = lo;
  for (const auto& v : mesh.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  s.lo = lo * b.stl_scale, s.hi = hi * b.stl_scale;
  const Eigen::Vector3d ext = (s.hi - s.lo) / l0 + Eigen::Vector3d::Constant(1);
  if (const double est = ext.prod(); !(est <= max_particles))
    too_many(b.path + "/stl", est, l0, max_particles);
  SolidRepair r;
  const std::string file = b.stl.string();
  try {
    s.shells = prepare_solid(std::move(mesh), &r);
  } catch (const std::exception& e) {
    throw InputError(b.path + "/stl", "the mesh in " + file + " " + e.what());
  }
  for (size_t k = 0; k < s.shells.size(); ++k)
    if (self_intersects(s.shells[k].mesh))
      throw InputError(b.path + "/stl",
                       "the mesh in " + file + " intersects itself (shell " +
                           std::to_string(k + 1) + " of " + std::to_string(s.shells.size()) +
                           "): its inside is not defined; repair it in the modeller");
  char msg[300];
  if (r.welded > 0) {
    std::snprintf(msg, sizeof msg, "%s: welded %ld vertices within %.3g (file units)", file.c_str(),
                  r.welded, r.weld_tolerance);
    notes.push_back(msg);
  }
  if (r.zero_area > 0)
    notes.push_back(file + ": dropped " + std::to_string(r.zero_area) + " zero-area facets");
  if (r.inverted) notes.push_back(file + ": the mesh is inside out; its facets were turned");
  if (r.cavities > 0)
    notes.push_back(file + ": " + std::to_string(r.cavities) + " of " + std::to_string(r.shells) +
                    " shells bound cavities (subtracted)");
  if (r.shells - r.cavities > 1)
    notes.push_back(file + ": " + std::to_string(r.shells - r.cavities) +
                    " shells, voxelised as their union");
  return s;
}

// the interior of one outward shell of an STL body
Mask::Ptr shell_mask(const TriangleMesh& mesh, double scale, double l0, double& bytes) {
  const Eigen::Vector3d shift = Eigen::Vector3d::Constant(0.5 * l0);
  std::vector<openvdb::Vec3s> pts;
  std::vector<openvdb::Vec3I> tris;
  for (const auto& v : mesh.vertices) {
    const Eigen::Vector3d q = (v * scale) - shift;
    pts.emplace_back(q[0] / l0, q[1] / l0, q[2] / l0);  // index space of the shifted frame
  }
  for (const auto& t : mesh.triangles) tris.emplace_back(t[0], t[1], t[2]);
  const openvdb::math::Transform::Ptr xf = openvdb::math::Transform::createLinearTransform(1.0);
  auto ls = openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(*xf, pts, tris, 3.0f);
  bytes = std::max(bytes, double(ls->memUsage()));
  return interior(*ls);
}

// the lattice sites of a body; `clip` bounds void and subtracted bodies to where solid can be
Mask::Ptr body_mask(const io::Body& b, const StlSolid* stl, double l0,
                    const openvdb::CoordBBox& clip, double& bytes) {
  Mask::Ptr m = Mask::create(false);
  const Eigen::Vector3d shift = Eigen::Vector3d::Constant(0.5 * l0);
  // an exact inside test sampled at the centres of a box of lattice sites
  auto sample = [&](const openvdb::CoordBBox& box, auto&& inside) {
    auto acc = m->getAccessor();
    for (int i = box.min().x(); i <= box.max().x(); ++i)
      for (int j = box.min().y(); j <= box.max().y(); ++j)
        for (int k = box.min().z(); k <= box.max().z(); ++k)
          if (inside((Eigen::Vector3d(i, j, k) + Eigen::Vector3d::Constant(0.5)) * l0))
            acc.setValueOn(openvdb::Coord(i, j, k), true);
  };
  switch (b.shape) {
    case io::Shape::box: {
      const openvdb::CoordBBox box = index_box(b.lo, b.hi, l0, clip);
      if (!box.empty()) m->tree().fill(box, true, true);
      m->tree().voxelizeActiveTiles();
      break;
    }
    case io::Shape::sphere: {
      const Eigen::Vector3d r = Eigen::Vector3d::Constant(b.radius);
      const openvdb::CoordBBox box = index_box(b.center - r, b.center + r, l0);
      if (clip.isInside(box)) {
        const Eigen::Vector3d c = b.center - shift;
        auto ls = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(
            static_cast<float>(b.radius), openvdb::Vec3f(c[0], c[1], c[2]), static_cast<float>(l0),
            3.0f);
        bytes = std::max(bytes, double(ls->memUsage()));
        m = interior(*ls);
      } else {  // a void or subtracted sphere reaching beyond the solid: only where it can cut
        sample(index_box(b.center - r, b.center + r, l0, clip),
               [&](const Eigen::Vector3d& p) { return (p - b.center).norm() < b.radius; });
      }
      break;
    }
    case io::Shape::cylinder: {
      // exact inside test of a capped cylinder, sampled at the centres of its bounding box
      const Eigen::Vector3d axis = (b.p1 - b.p0).normalized();
      const double len = (b.p1 - b.p0).norm();
      Eigen::Vector3d lo, hi;
      for (int d = 0; d < 3; ++d) {
        const double ext = b.radius * std::sqrt(std::max(0.0, 1 - axis[d] * axis[d]));
        lo[d] = std::min(b.p0[d], b.p1[d]) - ext;
        hi[d] = std::max(b.p0[d], b.p1[d]) + ext;
      }
      sample(index_box(lo, hi, l0, clip), [&](const Eigen::Vector3d& p) {
        const double t = (p - b.p0).dot(axis);
        const double radial = ((p - b.p0) - t * axis).norm();
        return radial < b.radius && t > 0 && t < len;
      });
      break;
    }
    case io::Shape::stl: {
      // added shells united, then the cavities taken out
      for (const Shell& s : stl->shells)
        if (!s.cavity) m->tree().topologyUnion(shell_mask(s.mesh, b.stl_scale, l0, bytes)->tree());
      for (const Shell& s : stl->shells)
        if (s.cavity)
          m->tree().topologyDifference(shell_mask(s.mesh, b.stl_scale, l0, bytes)->tree());
      break;
    }
  }
  return m;
}

// a body's bounding box [m]
void body_bounds(const io::Body& b, const StlSolid* stl, Eigen::Vector3d& lo, Eigen::Vector3d& hi) {
  switch (b.shape) {
    case io::Shape::box:
      lo = b.lo, hi = b.hi;
      break;
    case io::Shape::sphere:
      lo = b.center.array() - b.radius, hi = b.center.array() + b.radius;
      break;
    case io::Shape::cylinder:
      lo = b.p0.cwiseMin(b.p1).array() - b.radius, hi = b.p0.cwiseMax(b.p1).array() + b.radius;
      break;
    case io::Shape::stl:
      lo = stl->lo, hi = stl->hi;
      break;
  }
}

}  // namespace

double estimate_particles(const io::Domain& d) {
  double n = 0;
  for (const io::Body& b : d.bodies) {
    if (b.op != io::Op::add || b.role == io::Role::void_) continue;
    Eigen::Vector3d ext = Eigen::Vector3d::Zero();
    switch (b.shape) {
      case io::Shape::box:
        ext = (b.hi - b.lo).cwiseAbs();
        break;
      case io::Shape::sphere:
        ext.setConstant(2 * b.radius);
        break;
      case io::Shape::cylinder:
        ext = (b.p1 - b.p0).cwiseAbs() + Eigen::Vector3d::Constant(2 * b.radius);
        break;
      case io::Shape::stl:
        continue;  // checked once read (read_stl_body)
    }
    n += (ext / d.l0 + Eigen::Vector3d::Constant(1)).prod();
  }
  return n;
}

ParticleSet voxelize(const io::Domain& d, VoxelizeStats* stats, double max_particles) {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
  const auto t0 = std::chrono::steady_clock::now();
  if (stats) *stats = VoxelizeStats{};
  const double l0 = d.l0;
  double bytes = 0;
  if (const double est = estimate_particles(d); !(est <= max_particles))
    too_many("/l0", est, l0, max_particles);

  // STL bodies read first; the sites solid can take: the added design and non-design bodies'
  // boxes (a void or subtracted body is clipped to them, however far it reaches)
  std::vector<std::string> notes;
  std::vector<StlSolid> stl(d.bodies.size());
  openvdb::CoordBBox reach;
  for (size_t k = 0; k < d.bodies.size(); ++k) {
    const io::Body& b = d.bodies[k];
    if (b.shape == io::Shape::stl) stl[k] = read_stl_body(b, l0, max_particles, notes);
    if (b.op != io::Op::add || b.role == io::Role::void_) continue;
    Eigen::Vector3d lo, hi;
    body_bounds(b, &stl[k], lo, hi);
    reach.expand(index_box(lo, hi, l0));
  }
  reach.expand(1);

  // per role: union of the added bodies minus the subtracted ones, in order
  Mask::Ptr roles[3] = {Mask::create(false), Mask::create(false), Mask::create(false)};
  for (size_t k = 0; k < d.bodies.size(); ++k) {
    const io::Body& b = d.bodies[k];
    const bool clipped = b.op != io::Op::add || b.role == io::Role::void_;
    Mask::Ptr m = body_mask(b, &stl[k], l0, clipped ? reach : kNoClip, bytes);
    Mask& target = *roles[static_cast<int>(b.role)];
    if (b.op == io::Op::add)
      target.tree().topologyUnion(m->tree());
    else
      target.tree().topologyDifference(m->tree());
  }
  Mask::Ptr design = roles[0], nondesign = roles[1], voids = roles[2];
  design->tree().topologyDifference(voids->tree());
  design->tree().topologyDifference(nondesign->tree());
  for (auto& r : roles) bytes += double(r->memUsage());

  // collect voxels in lattice order
  struct Item {
    openvdb::Coord c;
    std::uint8_t role;
  };
  std::vector<Item> items;
  for (int r = 0; r < 2; ++r) {
    Mask& g = *roles[r];
    g.tree().voxelizeActiveTiles();
    for (auto it = g.cbeginValueOn(); it; ++it) items.push_back({it.getCoord(), std::uint8_t(r)});
  }
  std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) {
    if (a.c.x() != b.c.x()) return a.c.x() < b.c.x();
    if (a.c.y() != b.c.y()) return a.c.y() < b.c.y();
    return a.c.z() < b.c.z();
  });
  if (items.empty()) throw InputError("/bodies", "the domain contains no particle (empty domain)");

  ParticleSet ps;
  ps.l0 = l0;
  const int n = static_cast<int>(items.size());
  ps.x.resize(3, n);
  ps.ijk.resize(n);
  ps.role.resize(n);
  ps.fixed.assign(n, 0);
  for (int i = 0; i < n; ++i) {
    ps.ijk[i] = Eigen::Vector3i(items[i].c.x(), items[i].c.y(), items[i].c.z());
    ps.x.col(i) = (ps.ijk[i].cast<double>() + Eigen::Vector3d::Constant(0.5)) * l0;
    ps.role[i] = items[i].role;
  }

  // symmetry planes: every particle needs a mirror image of the same role
  for (const io::SymmetryPlane& sp : d.symmetry) {
    std::vector<std::pair<Eigen::Vector3i, std::uint8_t>> keys(n);
    for (int i = 0; i < n; ++i) keys[i] = {ps.ijk[i], ps.role[i]};
    auto less = [](const std::pair<Eigen::Vector3i, std::uint8_t>& a,
                   const std::pair<Eigen::Vector3i, std::uint8_t>& b) {
      return std::lexicographical_compare(a.first.data(), a.first.data() + 3, b.first.data(),
                                          b.first.data() + 3) ||
             (a.first == b.first && a.second < b.second);
    };
    std::sort(keys.begin(), keys.end(), less);
    const int m2 = static_cast<int>(std::lround(2 * sp.at / l0)) - 1;  // i' = m2 − i
    long missing = 0;
    for (int i = 0; i < n; ++i) {
      auto key = keys[i];
      key.first[sp.axis] = m2 - key.first[sp.axis];
      if (!std::binary_search(keys.begin(), keys.end(), key, less)) ++missing;
    }
    if (missing > 0)
      throw InputError(sp.path, "the particle set is not symmetric about this plane (" +
                                    std::to_string(missing) + " particles without a mirror image)");
  }

  // supports and loads by region
  auto select = [&](const io::SelectBox& s) {
    std::vector<int> sel;
    const double tol = 1e-9 * l0;
    switch (s.kind) {
      case io::SelectBox::Kind::box:
        for (int i = 0; i < n; ++i)
          if ((ps.x.col(i).array() > s.lo.array() - tol).all() &&
              (ps.x.col(i).array() < s.hi.array() + tol).all())
            sel.push_back(i);
        break;
      case io::SelectBox::Kind::point: {
        int best = -1;
        double bd = l0 * l0 * (1 + 1e-9);
        for (int i = 0; i < n; ++i) {
          const double d2 = (ps.x.col(i) - s.point).squaredNorm();
          if (d2 <= bd) bd = d2, best = i;
        }
        if (best >= 0) sel.push_back(best);
        break;
      }
      case io::SelectBox::Kind::plane:
        for (int i = 0; i < n; ++i)
          if (std::abs(ps.x(s.axis, i) - s.at) <= 0.5 * l0 + tol) sel.push_back(i);
        break;
      case io::SelectBox::Kind::face: {
        // the first layer of centres inside the face, within the face's rectangle
        const double plane = s.side < 0 ? s.lo[s.axis] + 0.5 * l0 : s.hi[s.axis] - 0.5 * l0;
        for (int i = 0; i < n; ++i) {
          bool in = std::abs(ps.x(s.axis, i) - plane) <= 0.5 * l0 + tol;
          for (int a = 0; a < 3 && in; ++a)
            if (a != s.axis) in = ps.x(a, i) > s.lo[a] - tol && ps.x(a, i) < s.hi[a] + tol;
          if (in) sel.push_back(i);
        }
        break;
      }
    }
    return sel;
  };
  for (const io::Support& s : d.supports) {
    const std::vector<int> sel = select(s.region);
    if (sel.empty()) throw InputError(s.path + "/region", "selects no particle");
    for (int i : sel) ps.fixed[i] |= s.fix;
    if (stats) stats->supports.push_back({s.path, long(sel.size()), Eigen::Vector3d::Zero()});
  }
  for (const io::LoadCase& lc : d.load_cases) {
    Eigen::Matrix3Xd f = Eigen::Matrix3Xd::Zero(3, n);
    for (const io::Load& l : lc.loads) {
      const std::vector<int> sel = select(l.region);
      if (sel.empty()) throw InputError(l.path + "/region", "selects no particle");
      for (int i : sel) f.col(i) += l.force / double(sel.size());
      if (stats) stats->loads.push_back({l.path, long(sel.size()), l.force / double(sel.size())});
    }
    if (lc.self_weight) f.row(2).array() -= io::particle_self_weight(d);
    if (f.isZero(0))
      throw InputError(lc.path, "every force of the load case is zero: nothing to carry");
    if (const std::string why = solver::excessive_particle_force(f, d.material.youngs_modulus, l0);
        !why.empty())
      throw InputError(lc.path + "/loads", why);
    ps.loads.push_back(std::move(f));
  }

  if (stats) {
    stats->design = std::count(ps.role.begin(), ps.role.end(), 0);
    stats->non_design = n - stats->design;
    stats->void_voxels = static_cast<long>(voids->activeVoxelCount());
    stats->lo = ps.x.rowwise().minCoeff().array() - 0.5 * l0;
    stats->hi = ps.x.rowwise().maxCoeff().array() + 0.5 * l0;
    stats->volume = n * l0 * l0 * l0;
    stats->grid_bytes = bytes;
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stats->notes = std::move(notes);
  }
  return ps;
}

}  // namespace hmps::geometry
