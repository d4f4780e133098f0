// Surface extraction: closed, manifold, outward, self-intersection free; shells, genus, volume.
#include <catch2/catch.hpp>
#include <cmath>

#include "geometry/surface.hpp"
#include "solver/lattice.hpp"

using namespace hmps;

namespace {

// the cube union's surface (the staircase style)
geometry::SurfaceOptions staircase() {
  geometry::SurfaceOptions o;
  o.style = geometry::SurfaceStyle::staircase;
  return o;
}

geometry::MeshReport mesh_of(const Eigen::Matrix3Xd& x, double l0,
                             const geometry::SurfaceOptions& o = staircase()) {
  geometry::TriangleMesh m = geometry::extract_surface(x, l0, o).mesh;
  return geometry::check_and_orient(m);
}

}  // namespace

TEST_CASE("a block gives one closed outward shell of genus 0 near the particle volume",
          "[surface]") {
  const double l0 = 0.01;
  const Eigen::Matrix3Xd x = solver::fill_boxes(
      {solver::Box{Eigen::Vector3d::Zero(), Eigen::Vector3d(0.3, 0.1, 0.2)}}, l0);
  const geometry::MeshReport r = mesh_of(x, l0);
  REQUIRE(r.ok());
  REQUIRE(r.shells == 1);
  REQUIRE(r.genus == 0);
  const double vp = x.cols() * l0 * l0 * l0;
  INFO("mesh volume " << r.volume << " vs particles " << vp);
  // the isosurface of the occupancy level set bevels edges and corners: the mean normal offset
  // |V_mesh − V| / (A l0) stays within the product's tolerance (0.1 l0)
  REQUIRE(std::abs(r.volume - vp) / (r.area * l0) < geometry::SurfaceOptions{}.offset_tolerance);
}

TEST_CASE("a frame has genus 1 and two blocks are two shells", "[surface]") {
  const double l0 = 0.01;
  // a square ring: outer 0.2 x 0.2, hole 0.1 x 0.1, thickness 0.05
  std::vector<solver::Box> ring{{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.2, 0.05, 0.05)},
                                {Eigen::Vector3d(0, 0.15, 0), Eigen::Vector3d(0.2, 0.2, 0.05)},
                                {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.05, 0.2, 0.05)},
                                {Eigen::Vector3d(0.15, 0, 0), Eigen::Vector3d(0.2, 0.2, 0.05)}};
  const geometry::MeshReport r = mesh_of(solver::fill_boxes(ring, l0), l0);
  REQUIRE(r.ok());
  REQUIRE(r.shells == 1);
  REQUIRE(r.genus == 1);
  const geometry::MeshReport two =
      mesh_of(solver::fill_boxes({{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.05, 0.05, 0.05)},
                                  {Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0.15, 0.05, 0.05)}},
                                 l0),
              l0);
  REQUIRE(two.ok());
  REQUIRE(two.shells == 2);
  REQUIRE(two.genus == 0);
}

#include <filesystem>

#include "geometry/voxelize.hpp"

TEST_CASE("every bundled design domain voxelises and meshes with all checks passing",
          "[surface][cases]") {
  namespace fs = std::filesystem;
  int count = 0;
  for (const auto& e : fs::directory_iterator(std::string(HMPS_CASES_DIR) + "/domains")) {
    if (e.path().extension() != ".json") continue;
    ++count;
    geometry::VoxelizeStats st;
    const geometry::ParticleSet ps = geometry::voxelize(io::load_domain(e.path()), &st);
    // the product's surface: smooth, its volume kept, within one l0 of the cube union
    const geometry::ExtractedSurface sf =
        geometry::extract_surface(ps.x, ps.l0, geometry::SurfaceOptions{});
    geometry::TriangleMesh m = sf.mesh;
    const geometry::MeshReport r = geometry::check_and_orient(m);
    INFO(e.path().filename() << ": " << ps.size() << " particles, mesh volume " << r.volume
                             << " vs " << st.volume << ", largest offset "
                             << sf.max_offset / ps.l0 << " l0, " << sf.particles_outside
                             << " particle centres outside");
    REQUIRE(ps.size() > 1000);
    REQUIRE(r.ok());
    REQUIRE(sf.max_offset < geometry::SurfaceOptions{}.max_offset_tolerance * ps.l0);
    REQUIRE(sf.particles_outside == 0);
    REQUIRE(r.shells == 1);
    REQUIRE(std::abs(r.volume - st.volume) / (r.area * ps.l0) <
            geometry::SurfaceOptions{}.offset_tolerance);
  }
  REQUIRE(count >= 4);
}

TEST_CASE("isotropic remeshing keeps a closed, outward, self-intersection-free surface",
          "[surface]") {
  const double l0 = 0.01;
  const Eigen::Matrix3Xd x = solver::fill_boxes(
      {solver::Box{Eigen::Vector3d::Zero(), Eigen::Vector3d(0.2, 0.1, 0.1)}}, l0);
  geometry::TriangleMesh m = geometry::extract_surface(x, l0, staircase()).mesh;
  REQUIRE(geometry::check_and_orient(m).ok());
  const size_t before = m.triangles.size();
  geometry::isotropic_remesh(m, 0.2 * l0);
  const geometry::MeshReport r = geometry::check_and_orient(m);
  REQUIRE(r.ok());
  REQUIRE(r.shells == 1);
  REQUIRE(m.triangles.size() > before);  // edges shorter than the meshing voxel's: more triangles
  const double vp = x.cols() * l0 * l0 * l0;
  INFO("volume " << r.volume << " vs " << vp << ", mean offset "
                 << std::abs(r.volume - vp) / (r.area * l0) << " l0");
  REQUIRE(std::abs(r.volume - vp) / (r.area * l0) < geometry::SurfaceOptions{}.offset_tolerance);
}

TEST_CASE("a strut two particles thick keeps its section in the mesh", "[surface]") {
  const double l0 = 0.01;
  const Eigen::Matrix3Xd x = solver::fill_boxes(
      {solver::Box{Eigen::Vector3d::Zero(), Eigen::Vector3d(0.4, 0.02, 0.02)}}, l0);
  geometry::TriangleMesh m = geometry::extract_surface(x, l0, staircase()).mesh;
  const geometry::MeshReport r = geometry::check_and_orient(m);
  REQUIRE(r.ok());
  const double vp = x.cols() * l0 * l0 * l0;
  INFO("volume " << r.volume << " vs " << vp);
  // the bevels of the isosurface at half-voxel meshing resolution remove 6.7 % of a 2 x 2 section
  // (meshing at resolution 1 with OpenVDB's topologyToLevelSet removes 42 %)
  REQUIRE(r.volume / vp > 0.92);
  REQUIRE(std::abs(r.volume - vp) / (r.area * l0) < geometry::SurfaceOptions{}.offset_tolerance);
}

namespace {

// share of the triangles whose normal lies within 10° of a coordinate axis
double axis_aligned_share(const geometry::TriangleMesh& m) {
  long aligned = 0;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d n =
        (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]);
    if (n.cwiseAbs().maxCoeff() > std::cos(10 * M_PI / 180) * n.norm()) ++aligned;
  }
  return double(aligned) / double(m.triangles.size());
}

// a slab inclined at 45° in the x-z plane, four particles thick, as a staircase of particles
Eigen::Matrix3Xd inclined_slab(double l0, int n) {
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < 8; ++j)
      for (int k = 0; k < n; ++k)
        if (std::abs(k - i) <= 2) p.push_back(l0 * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5));
  Eigen::Matrix3Xd x(3, p.size());
  for (size_t i = 0; i < p.size(); ++i) x.col(i) = p[i];
  return x;
}

}  // namespace

TEST_CASE("the smooth surface of a staircase is fair, keeps the volume and every particle inside",
          "[surface]") {
  const double l0 = 0.01;
  const Eigen::Matrix3Xd x = inclined_slab(l0, 24);
  const double vp = x.cols() * l0 * l0 * l0;
  const geometry::SurfaceOptions smooth;
  geometry::ExtractedSurface s = geometry::extract_surface(x, l0, smooth);
  geometry::TriangleMesh stair = geometry::extract_surface(x, l0, staircase()).mesh;
  const geometry::MeshReport r = geometry::check_and_orient(s.mesh);
  REQUIRE(r.ok());
  REQUIRE(r.shells == 1);
  const double fair = axis_aligned_share(s.mesh), steps = axis_aligned_share(stair);
  INFO("axis-aligned triangles: smooth " << fair << ", staircase " << steps << "; volume "
                                         << r.volume / vp - 1 << ", largest offset "
                                         << s.max_offset / l0 << " l0");
  // the staircase is made of axis-aligned faces; the faired slab's inclined faces are not
  REQUIRE(steps > 0.4);
  REQUIRE(fair < 0.25 * steps);
  REQUIRE(std::abs(r.volume / vp - 1) < 0.01);
  REQUIRE(s.max_offset <= smooth.max_offset_tolerance * l0);
  REQUIRE(s.particles_outside == 0);
}

TEST_CASE("a strand one particle thick stays one closed shell around its particles",
          "[surface]") {
  const double l0 = 0.01;
  // an L of single particles: along x, then up z
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < 20; ++i) p.push_back(l0 * Eigen::Vector3d(i + 0.5, 0.5, 0.5));
  for (int k = 1; k < 20; ++k) p.push_back(l0 * Eigen::Vector3d(19.5, 0.5, k + 0.5));
  Eigen::Matrix3Xd x(3, p.size());
  for (size_t i = 0; i < p.size(); ++i) x.col(i) = p[i];
  geometry::ExtractedSurface s = geometry::extract_surface(x, l0, geometry::SurfaceOptions{});
  const geometry::MeshReport r = geometry::check_and_orient(s.mesh);
  INFO("volume " << r.volume / (x.cols() * l0 * l0 * l0) - 1 << ", largest offset "
                 << s.max_offset / l0 << " l0, " << s.particles_outside << " outside");
  REQUIRE(r.ok());
  REQUIRE(r.shells == 1);
  REQUIRE(r.genus == 0);
  REQUIRE(s.particles_outside == 0);
  REQUIRE(s.max_offset <= geometry::SurfaceOptions{}.max_offset_tolerance * l0);
}
