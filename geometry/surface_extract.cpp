// Particle sets → triangle surfaces with OpenVDB: the cube union's staircase, or a smooth,
// volume-keeping level set of it, with the distances between the two measured.
#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/LevelSetFilter.h>
#include <openvdb/tools/TopologyToLevelSet.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <algorithm>
#include <cmath>
#include <mutex>

#include "stl.hpp"
#include "surface.hpp"

namespace hmps::geometry {

namespace {

using Grid = openvdb::FloatGrid;

// the particles' cubes of side l0 as r³ subvoxels of size l0/r each: subvoxel c has its centre
// at (c + ½) l0/r, so particle ijk covers c = r·ijk … r·ijk + r − 1
openvdb::BoolGrid::Ptr occupancy(const Eigen::Matrix3Xd& x, double l0, int r) {
  const double hv = l0 / r;
  openvdb::BoolGrid::Ptr mask = openvdb::BoolGrid::create(false);
  openvdb::math::Transform::Ptr xf = openvdb::math::Transform::createLinearTransform(hv);
  xf->postTranslate(openvdb::Vec3d(0.5 * hv));
  mask->setTransform(xf);
  auto acc = mask->getAccessor();
  for (int i = 0; i < x.cols(); ++i) {
    const Eigen::Vector3d q = x.col(i) / l0 - Eigen::Vector3d::Constant(0.5);
    const openvdb::Coord base(r * int(std::lround(q[0])), r * int(std::lround(q[1])),
                              r * int(std::lround(q[2])));
    for (int a = 0; a < r; ++a)
      for (int b = 0; b < r; ++b)
        for (int c = 0; c < r; ++c) acc.setValueOn(base.offsetBy(a, b, c), true);
  }
  return mask;
}

// the cube union's signed distance at the voxel centres, one voxel layer each side: −hv/2
// inside, +hv/2 in the first layer outside, so that every crossing lies exactly on a cube face
Grid::Ptr staircase_level_set(const openvdb::BoolGrid& mask) {
  const double hv = mask.voxelSize()[0];
  const float h = static_cast<float>(0.5 * hv);
  Grid::Ptr ls = Grid::create(3 * h);
  ls->setGridClass(openvdb::GRID_LEVEL_SET);
  ls->setTransform(mask.transform().copy());
  auto in = mask.getConstAccessor();
  auto out = ls->getAccessor();
  for (auto it = mask.cbeginValueOn(); it; ++it) {
    const openvdb::Coord c = it.getCoord();
    out.setValueOn(c, -h);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const openvdb::Coord q = c.offsetBy(dx, dy, dz);
          if (!in.isValueOn(q) && !out.isValueOn(q)) out.setValueOn(q, h);
        }
  }
  return ls;
}

TriangleMesh to_mesh(const Grid& ls, double adaptivity) {
  std::vector<openvdb::Vec3s> pts;
  std::vector<openvdb::Vec3I> tris;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(ls, pts, tris, quads, 0.0, adaptivity);
  TriangleMesh m;
  m.vertices.reserve(pts.size());
  for (const auto& p : pts) m.vertices.emplace_back(p[0], p[1], p[2]);
  // OpenVDB's polygons wind the other way round from counter-clockwise-outward
  for (const auto& t : tris) m.triangles.push_back({int(t[0]), int(t[2]), int(t[1])});
  for (const auto& q : quads) {
    m.triangles.push_back({int(q[0]), int(q[2]), int(q[1])});
    m.triangles.push_back({int(q[0]), int(q[3]), int(q[2])});
  }
  return m;
}

// largest |φ| of the level set `ls` [m] at the points, trilinear; where a point lies beyond the
// narrow band the band's width is returned (a lower bound)
double max_distance(const Grid& ls, const std::vector<Eigen::Vector3d>& points) {
  auto acc = ls.getConstAccessor();
  openvdb::tools::GridSampler<Grid::ConstAccessor, openvdb::tools::BoxSampler> s(
      acc, ls.transform());
  double m = 0;
  for (const auto& p : points) m = std::max(m, double(std::abs(s.wsSample({p[0], p[1], p[2]}))));
  return m;
}

double area(const TriangleMesh& m) {
  double a = 0;
  for (const auto& t : m.triangles)
    a += 0.5 * (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]).norm();
  return a;
}

// φ within ±δ of the cube union's distance, voxel by voxel (Whitaker's constraint for fairing
// a binary volume's surface: the faired surface stays within δ of the staircase, so particle
// centres, l0/2 inside it, stay inside for δ < l0/2)
void constrain(Grid& ls, const Grid& stair, float delta) {
  auto s = stair.getConstAccessor();
  for (auto it = ls.beginValueOn(); it; ++it) {
    const float d = s.getValue(it.getCoord());
    it.setValue(std::clamp(*it, d - delta, d + delta));
  }
}

}  // namespace

ExtractedSurface extract_surface(const Eigen::Matrix3Xd& x, double l0, const SurfaceOptions& o) {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
  const int r = std::max(1, o.refinement);
  const openvdb::BoolGrid::Ptr mask = occupancy(x, l0, r);
  ExtractedSurface out;
  if (o.style == SurfaceStyle::staircase) {
    out.mesh = to_mesh(*staircase_level_set(*mask), 0.0);
    return out;
  }

  // smooth: the cube union's narrow-band distance (wide enough for the filter and for the
  // offset measure: at least one particle each side), mean-curvature flow held within
  // max_offset of it, then an offset that gives back the particles' volume (held again)
  const int half_width = std::max(3, r + 1);
  Grid::Ptr ls = openvdb::tools::topologyToLevelSet(*mask, half_width, o.closing_steps, 0, 0);
  ls->setTransform(mask->transform().copy());
  const Grid::Ptr stair = ls->deepCopy();
  openvdb::tools::LevelSetFilter<Grid> filter(*ls);
  const float delta = static_cast<float>(o.max_offset * l0);
  for (int k = 0; k < o.smoothing_steps; ++k) {
    filter.meanCurvature();
    constrain(*ls, *stair, delta);
  }
  // the volume of the mesh itself (the isosurface cuts corners of the level set's voxels):
  // V(d) ≈ V + A d, two or three offsets reach 0.1 %, as far as the constraint allows
  const double target = double(x.cols()) * l0 * l0 * l0;
  out.mesh = to_mesh(*ls, o.adaptivity);
  for (int k = 0; o.keep_volume && o.smoothing_steps > 0 && k < 3; ++k) {
    const double v = signed_volume(out.mesh), a = area(out.mesh);
    if (!(a > 0) || std::abs(v - target) <= 1e-3 * target) break;
    filter.offset(static_cast<float>(-(target - v) / a));  // φ − d: the surface moves out by d
    constrain(*ls, *stair, delta);
    out.mesh = to_mesh(*ls, o.adaptivity);
  }

  // the two surfaces' distance both ways (at the vertices of each), and the particle centres
  // the smooth surface leaves outside
  const TriangleMesh stair_mesh = to_mesh(*staircase_level_set(*mask), 0.0);
  out.max_offset = std::max(max_distance(*stair, out.mesh.vertices),
                            max_distance(*ls, stair_mesh.vertices));
  auto acc = ls->getConstAccessor();
  openvdb::tools::GridSampler<Grid::ConstAccessor, openvdb::tools::BoxSampler> s(acc,
                                                                                ls->transform());
  for (int i = 0; i < x.cols(); ++i)
    if (s.wsSample({x(0, i), x(1, i), x(2, i)}) > 0) ++out.particles_outside;
  return out;
}

}  // namespace hmps::geometry
