// Surface extraction: closed, manifold, outward, self-intersection free; shells, genus, volume.
#include <catch2/catch.hpp>
#include <cmath>

#include "geometry/surface.hpp"
#include "solver/lattice.hpp"

using namespace hmps;

namespace {

geometry::MeshReport mesh_of(const Eigen::Matrix3Xd& x, double l0) {
  geometry::TriangleMesh m = geometry::extract_surface(x, l0, geometry::SurfaceOptions{});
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
    geometry::TriangleMesh m = geometry::extract_surface(ps.x, ps.l0, geometry::SurfaceOptions{});
    const geometry::MeshReport r = geometry::check_and_orient(m);
    INFO(e.path().filename() << ": " << ps.size() << " particles, mesh volume " << r.volume
                             << " vs " << st.volume);
    REQUIRE(ps.size() > 1000);
    REQUIRE(r.ok());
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
  geometry::TriangleMesh m = geometry::extract_surface(x, l0, geometry::SurfaceOptions{});
  REQUIRE(geometry::check_and_orient(m).ok());
  const size_t before = m.triangles.size();
  geometry::isotropic_remesh(m, 0.5 * l0);
  const geometry::MeshReport r = geometry::check_and_orient(m);
  REQUIRE(r.ok());
  REQUIRE(r.shells == 1);
  REQUIRE(m.triangles.size() > before);  // edges halved: more triangles
  const double vp = x.cols() * l0 * l0 * l0;
  INFO("volume " << r.volume << " vs " << vp << ", mean offset "
                 << std::abs(r.volume - vp) / (r.area * l0) << " l0");
  REQUIRE(std::abs(r.volume - vp) / (r.area * l0) < geometry::SurfaceOptions{}.offset_tolerance);
}

TEST_CASE("a strut two particles thick keeps its section in the mesh", "[surface]") {
  const double l0 = 0.01;
  const Eigen::Matrix3Xd x = solver::fill_boxes(
      {solver::Box{Eigen::Vector3d::Zero(), Eigen::Vector3d(0.4, 0.02, 0.02)}}, l0);
  geometry::TriangleMesh m = geometry::extract_surface(x, l0, geometry::SurfaceOptions{});
  const geometry::MeshReport r = geometry::check_and_orient(m);
  REQUIRE(r.ok());
  const double vp = x.cols() * l0 * l0 * l0;
  INFO("volume " << r.volume << " vs " << vp);
  // the bevels of the isosurface at half-voxel meshing resolution remove 6.7 % of a 2 x 2 section
  // (meshing at resolution 1 with OpenVDB's topologyToLevelSet removes 42 %)
  REQUIRE(r.volume / vp > 0.92);
  REQUIRE(std::abs(r.volume - vp) / (r.area * l0) < geometry::SurfaceOptions{}.offset_tolerance);
}
