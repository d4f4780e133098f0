// The only translation unit that includes CGAL (Polygon Mesh Processing): ~1.5 GB and a minute
// to compile.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>

#include <array>
#include <vector>

#include "surface.hpp"

namespace hmps::geometry {

namespace PMP = CGAL::Polygon_mesh_processing;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;

namespace {

// a triangle mesh as CGAL's polygon soup
struct Soup {
  std::vector<Point> points;
  std::vector<std::array<std::size_t, 3>> polys;
  explicit Soup(const TriangleMesh& tm) {
    for (const auto& v : tm.vertices) points.emplace_back(v[0], v[1], v[2]);
    for (const auto& t : tm.triangles)
      polys.push_back({std::size_t(t[0]), std::size_t(t[1]), std::size_t(t[2])});
  }
};

Mesh to_cgal(const TriangleMesh& tm) {
  const Soup soup(tm);
  Mesh mesh;
  PMP::polygon_soup_to_polygon_mesh(soup.points, soup.polys, mesh);
  return mesh;
}

TriangleMesh from_cgal(const Mesh& mesh) {
  TriangleMesh out;
  std::vector<int> index(mesh.number_of_vertices() + mesh.number_of_removed_vertices(), -1);
  for (auto v : mesh.vertices()) {
    index[v.idx()] = static_cast<int>(out.vertices.size());
    const Point& p = mesh.point(v);
    out.vertices.emplace_back(p.x(), p.y(), p.z());
  }
  for (auto f : mesh.faces()) {
    std::array<int, 3> t{};
    int k = 0;
    for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh))
      if (k < 3) t[k++] = index[v.idx()];
    if (k == 3) out.triangles.push_back(t);
  }
  return out;
}

}  // namespace

void isotropic_remesh(TriangleMesh& tm, double target_edge, int iterations) {
  Mesh mesh = to_cgal(tm);
  PMP::isotropic_remeshing(faces(mesh), target_edge, mesh,
                           CGAL::parameters::number_of_iterations(iterations));
  mesh.collect_garbage();
  tm = from_cgal(mesh);
}

bool self_intersects(const TriangleMesh& tm) {
  Soup soup(tm);
  auto& [points, polys] = soup;
  // a vertex shared by two cones (closed by edges, not manifold): duplicated first
  if (!PMP::is_polygon_soup_a_polygon_mesh(polys)) PMP::orient_polygon_soup(points, polys);
  Mesh mesh;
  PMP::polygon_soup_to_polygon_mesh(points, polys, mesh);
  return PMP::does_self_intersect(mesh);
}

MeshReport check_and_orient(TriangleMesh& tm) {
  MeshReport rep;
  Soup soup(tm);
  auto& [points, polys] = soup;
  // repair the soup, orient it consistently, make it a mesh
  PMP::repair_polygon_soup(points, polys);
  rep.manifold = PMP::orient_polygon_soup(points, polys);
  Mesh mesh;
  PMP::polygon_soup_to_polygon_mesh(points, polys, mesh);
  rep.closed = CGAL::is_closed(mesh);
  if (rep.closed) PMP::orient_to_bound_a_volume(mesh);
  rep.self_intersecting = PMP::does_self_intersect(mesh);
  rep.volume = rep.closed ? PMP::volume(mesh) : 0.0;
  rep.outward = rep.closed && rep.volume > 0;
  rep.area = PMP::area(mesh);
  auto fcc = mesh.add_property_map<Mesh::Face_index, std::size_t>("f:cc", 0).first;
  rep.shells = static_cast<long>(PMP::connected_components(mesh, fcc));
  rep.vertices = static_cast<long>(mesh.number_of_vertices());
  rep.triangles = static_cast<long>(mesh.number_of_faces());
  const long chi = static_cast<long>(mesh.number_of_vertices()) -
                   static_cast<long>(mesh.number_of_edges()) +
                   static_cast<long>(mesh.number_of_faces());
  rep.genus = (2 * rep.shells - chi) / 2;
  tm = from_cgal(mesh);
  return rep;
}

}  // namespace hmps::geometry
