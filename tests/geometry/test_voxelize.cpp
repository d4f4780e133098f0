// Voxelisation of design domains: exact counts, volumes against analytic values, STL input.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "geometry/stl.hpp"
#include "geometry/voxelize.hpp"
#include "io/json.hpp"

using namespace hmps::geometry;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir() {
  static const fs::path dir = [] {
    fs::path p = fs::temp_directory_path() / ("hmps-geometry-test-" + std::to_string(::getpid()));
    fs::create_directories(p);
    return p;
  }();
  return dir;
}

json domain(double l0, json bodies) {
  return {{"units", "m"},
          {"l0", l0},
          {"material", {{"E", 210e9}, {"poisson", 0.3}, {"density", 7850}}},
          {"bodies", bodies}};
}

ParticleSet run(const json& d, const std::string& name, VoxelizeStats* st = nullptr) {
  const fs::path f = temp_dir() / (name + ".json");
  std::ofstream(f) << d.dump(2);
  return voxelize(hmps::io::load_domain(f), st);
}

std::string error_of(const json& d, const std::string& name) {
  try {
    run(d, name);
  } catch (const hmps::io::InputError& e) {
    return e.what();
  }
  return "";
}

TriangleMesh cube_mesh(double a) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back(a * (i & 1), a * (i >> 1 & 1), a * (i >> 2 & 1));
  const int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                       {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : q) {
    m.triangles.push_back({f[0], f[1], f[2]});
    m.triangles.push_back({f[0], f[2], f[3]});
  }
  return m;
}

TriangleMesh torus_mesh(double R, double r, int nu, int nv, const Eigen::Vector3d& c) {
  TriangleMesh m;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * M_PI * i / nu, v = 2 * M_PI * j / nv;
      m.vertices.push_back(c + Eigen::Vector3d((R + r * std::cos(v)) * std::cos(u),
                                               (R + r * std::cos(v)) * std::sin(u),
                                               r * std::sin(v)));
    }
  auto id = [&](int i, int j) { return (i % nu) * nv + (j % nv); };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

}  // namespace

TEST_CASE("a box gives the exact particle count", "[geometry]") {
  const ParticleSet ps =
      run(domain(0.01, {{{"box", {{"min", {0, 0, 0}}, {"max", {0.1, 0.05, 0.03}}}}}}), "box");
  REQUIRE(ps.size() == 10 * 5 * 3);
  // an unaligned box: centres strictly inside
  const ParticleSet q = run(
      domain(0.01, {{{"box", {{"min", {0.003, 0, 0}}, {"max", {0.052, 0.01, 0.01}}}}}}), "box2");
  REQUIRE(q.size() == 5);  // centres 0.005 .. 0.045
}

TEST_CASE("sphere and cylinder volumes within 1 % at diameter 20 l0", "[geometry]") {
  const double l0 = 0.01, r = 0.1;
  const ParticleSet s =
      run(domain(l0, {{{"sphere", {{"center", {0.013, -0.02, 0.5}}, {"radius", r}}}}}), "sphere");
  const double vs = s.size() * l0 * l0 * l0, es = 4.0 / 3 * M_PI * r * r * r;
  INFO("sphere " << vs << " vs " << es);
  REQUIRE(std::abs(vs / es - 1) < 0.01);
  // caps on cell faces for the axis-aligned one (the cap error l0/L is not a diameter effect)
  for (const json& axis : {json{0.001, 0.002, 0.403}, json{0.501, 0.302, 0.253}}) {
    const ParticleSet c = run(
        domain(l0, {{{"cylinder", {{"p0", {0.001, 0.002, 0.003}}, {"p1", axis}, {"radius", r}}}}}),
        "cylinder");
    const double len =
        (Eigen::Vector3d(axis[0].get<double>(), axis[1].get<double>(), axis[2].get<double>()) -
         Eigen::Vector3d(0.001, 0.002, 0.003))
            .norm();
    const double vc = c.size() * l0 * l0 * l0, ec = M_PI * r * r * len;
    INFO("cylinder to " << axis.dump() << ": " << vc << " vs " << ec);
    REQUIRE(std::abs(vc / ec - 1) < 0.01);
  }
}

TEST_CASE("STL cube (binary) and torus (ASCII) voxelise to their volumes", "[geometry]") {
  const double l0 = 0.01;
  write_stl_binary((temp_dir() / "cube.stl").string(), cube_mesh(0.2));
  const ParticleSet c = run(domain(l0, {{{"stl", "cube.stl"}}}), "stlcube");
  REQUIRE(c.size() == 20 * 20 * 20);
  const TriangleMesh torus = torus_mesh(0.3, 0.1, 128, 64, Eigen::Vector3d(0.001, 0.002, 0.003));
  REQUIRE(open_or_inconsistent_edges(torus) == 0);
  std::ofstream(temp_dir() / "torus.stl") << stl_ascii(torus);
  const ParticleSet t = run(domain(l0, {{{"stl", "torus.stl"}}}), "stltorus");
  const double vt = t.size() * l0 * l0 * l0, mesh = signed_volume(torus);
  INFO("torus " << vt << " vs mesh " << mesh << " vs analytic " << 2 * M_PI * M_PI * 0.3 * 0.01);
  REQUIRE(std::abs(vt / mesh - 1) < 0.01);
}

TEST_CASE("an STL that is not closed is rejected with its path", "[geometry]") {
  TriangleMesh m = cube_mesh(0.1);
  m.triangles.pop_back();
  write_stl_binary((temp_dir() / "open.stl").string(), m);
  REQUIRE_THAT(error_of(domain(0.01, {{{"stl", "open.stl"}}}), "open"),
               Catch::StartsWith("/bodies/0/stl: the mesh in") && Catch::Contains("not closed"));
  REQUIRE_THAT(error_of(domain(0.01, {{{"stl", "missing.stl"}}}), "missing"),
               Catch::StartsWith("/bodies/0/stl: cannot read STL file"));
}

// a copy of `m` moved by `shift`, its vertex indices offset for appending to another mesh
TriangleMesh moved(TriangleMesh m, const Eigen::Vector3d& shift) {
  for (auto& v : m.vertices) v += shift;
  return m;
}
TriangleMesh joined(const TriangleMesh& a, const TriangleMesh& b) {
  TriangleMesh m = a;
  const int off = static_cast<int>(a.vertices.size());
  m.vertices.insert(m.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (auto t : b.triangles) m.triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
  return m;
}

TEST_CASE(
    "STL repairs: seams welded within rounding, zero-area facets dropped, inside-out "
    "turned, each said",
    "[geometry]") {
  const double l0 = 0.01;
  // seams that differ by 1e-15: closed after welding, and the same particles as the clean cube
  TriangleMesh jitter;
  const TriangleMesh cube = cube_mesh(0.2);
  for (const auto& t : cube.triangles) {  // every facet with its own, slightly moved vertices
    std::array<int, 3> u{};
    for (int k = 0; k < 3; ++k) {
      u[k] = static_cast<int>(jitter.vertices.size());
      jitter.vertices.push_back(cube.vertices[t[k]] +
                                Eigen::Vector3d::Constant(1e-15 * (jitter.triangles.size() % 3)));
    }
    jitter.triangles.push_back(u);
  }
  std::ofstream(temp_dir() / "jitter.stl") << stl_ascii(jitter);
  VoxelizeStats st;
  REQUIRE(run(domain(l0, {{{"stl", "jitter.stl"}}}), "jitter", &st).size() == 20 * 20 * 20);
  REQUIRE_THAT(st.notes.at(0), Catch::Contains("welded"));
  // a zero-area facet (three collinear vertices on an edge) is dropped and said
  TriangleMesh sliver = cube;
  sliver.vertices.emplace_back(0.1, 0, 0);
  sliver.triangles.push_back({0, 8, 1});
  write_stl_binary((temp_dir() / "sliver.stl").string(), sliver);
  REQUIRE(run(domain(l0, {{{"stl", "sliver.stl"}}}), "sliver", &st).size() == 20 * 20 * 20);
  REQUIRE_THAT(st.notes.at(0), Catch::Contains("1 zero-area facets"));
  // inside out: turned, the same particles
  TriangleMesh inverted = cube;
  for (auto& t : inverted.triangles) std::swap(t[1], t[2]);
  write_stl_binary((temp_dir() / "inverted.stl").string(), inverted);
  REQUIRE(run(domain(l0, {{{"stl", "inverted.stl"}}}), "inverted", &st).size() == 20 * 20 * 20);
  REQUIRE_THAT(st.notes.at(0), Catch::Contains("inside out"));
}

TEST_CASE(
    "STL shells: overlapping ones give their union, an inward one is a cavity, one "
    "through itself is rejected",
    "[geometry]") {
  const double l0 = 0.01;
  const TriangleMesh a = cube_mesh(0.2), b = moved(cube_mesh(0.2), {0.1, 0.1, 0.1});
  write_stl_binary((temp_dir() / "pair.stl").string(), joined(a, b));
  VoxelizeStats st;
  // union of two 20³ cubes overlapping in 10³: 2 · 8000 − 1000
  REQUIRE(run(domain(l0, {{{"stl", "pair.stl"}}}), "pair", &st).size() == 15000);
  REQUIRE_THAT(st.notes.back(), Catch::Contains("their union"));
  // a hollow cube: the inner shell inward
  TriangleMesh hole = moved(cube_mesh(0.1), {0.05, 0.05, 0.05});
  for (auto& t : hole.triangles) std::swap(t[1], t[2]);
  write_stl_binary((temp_dir() / "hollow.stl").string(), joined(a, hole));
  REQUIRE(run(domain(l0, {{{"stl", "hollow.stl"}}}), "hollow", &st).size() == 8000 - 1000);
  REQUIRE_THAT(st.notes.back(), Catch::Contains("cavities"));
  // a corner pushed through the opposite faces
  TriangleMesh folded = a;
  folded.vertices[7] = Eigen::Vector3d(-0.1, 0.05, 0.05);
  write_stl_binary((temp_dir() / "folded.stl").string(), folded);
  REQUIRE_THAT(
      error_of(domain(l0, {{{"stl", "folded.stl"}}}), "folded"),
      Catch::StartsWith("/bodies/0/stl: the mesh in") && Catch::Contains("intersects itself"));
}

TEST_CASE("void and subtracted bodies far beyond the solid are clipped to it", "[geometry]") {
  // a void box of 1e30 m and a void cylinder of radius 1e3 m cost nothing and empty the domain
  const json box = {{"box", {{"min", {0, 0, 0}}, {"max", {0.2, 0.2, 0.2}}}}};
  const json huge_void = {{"role", "void"},
                          {"box", {{"min", {-1e30, -1e30, -1e30}}, {"max", {1e30, 1e30, 1e30}}}}};
  REQUIRE_THAT(error_of(domain(0.01, {box, huge_void}), "hugevoid"),
               Catch::Contains("no particle"));
  const json far_cylinder = {
      {"role", "void"},
      {"cylinder", {{"p0", {-1e3, 0.1, 0.1}}, {"p1", {1e3, 0.1, 0.1}}, {"radius", 1e3}}}};
  REQUIRE_THAT(error_of(domain(0.01, {box, far_cylinder}), "farcyl"),
               Catch::Contains("no particle"));
}

TEST_CASE("roles: void is never solid, non-design always", "[geometry]") {
  const double l0 = 0.01;
  json bodies = {{{"name", "block"}, {"box", {{"min", {0, 0, 0}}, {"max", {0.4, 0.1, 0.2}}}}},
                 {{"name", "passage"},
                  {"role", "void"},
                  {"cylinder", {{"p0", {0.2, -0.1, 0}}, {"p1", {0.2, 0.2, 0}}, {"radius", 0.1}}}},
                 {{"name", "deck"},
                  {"role", "non-design"},
                  {"box", {{"min", {0, 0, 0.15}}, {"max", {0.4, 0.1, 0.2}}}}},
                 {{"name", "hole"},
                  {"op", "subtract"},
                  {"box", {{"min", {0, 0, 0}}, {"max", {0.05, 0.1, 0.05}}}}}};
  VoxelizeStats st;
  const ParticleSet ps = run(domain(l0, bodies), "roles", &st);
  REQUIRE(st.non_design == 40 * 10 * 5);
  for (int i = 0; i < ps.size(); ++i) {
    const Eigen::Vector3d x = ps.x.col(i);
    const double radial = std::hypot(x[0] - 0.2, x[2]);
    if (ps.role[i] == 0) {
      REQUIRE(radial >= 0.1 - 1e-12);               // not in the passage
      REQUIRE_FALSE((x[0] < 0.05 && x[2] < 0.05));  // not in the subtracted hole
    }
    if (x[2] > 0.15) REQUIRE(ps.role[i] == 1);  // the deck stays
  }
  REQUIRE(st.design > 0);
}

TEST_CASE("voxelisation is exactly reproducible and unit-independent", "[geometry]") {
  json d =
      domain(0.01, {{{"sphere", {{"center", {0, 0, 0}}, {"radius", 0.08}}}},
                    {{"cylinder", {{"p0", {0, 0, 0}}, {"p1", {0.2, 0.1, 0}}, {"radius", 0.03}}}}});
  const ParticleSet a = run(d, "rep1"), b = run(d, "rep2");
  REQUIRE(a.size() == b.size());
  REQUIRE((a.x - b.x).cwiseAbs().maxCoeff() == 0.0);
  json mm = d;
  mm["units"] = "mm";
  mm["l0"] = 10;
  mm["bodies"][0]["sphere"] = {{"center", {0, 0, 0}}, {"radius", 80}};
  mm["bodies"][1]["cylinder"] = {{"p0", {0, 0, 0}}, {"p1", {200, 100, 0}}, {"radius", 30}};
  const ParticleSet c = run(mm, "mm");
  REQUIRE(c.size() == a.size());
  REQUIRE((c.x - a.x).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("supports and loads that select nothing are errors", "[geometry]") {
  json d = domain(0.01, {{{"box", {{"min", {0, 0, 0}}, {"max", {0.1, 0.1, 0.1}}}}}});
  d["supports"] = {
      {{"region", {{"box", {{"min", {1, 1, 1}}, {"max", {2, 2, 2}}}}}}, {"fix", {"x"}}}};
  REQUIRE_THAT(error_of(d, "sup"), Catch::StartsWith("/supports/0/region: selects no particle"));
  d.erase("supports");
  d["load_cases"] = {{{"name", "wind"},
                      {"loads",
                       {{{"region", {{"box", {{"min", {1, 1, 1}}, {"max", {2, 2, 2}}}}}},
                         {"force", {1, 0, 0}}}}}}};
  REQUIRE_THAT(error_of(d, "load"), Catch::StartsWith("/load_cases/0/loads/0/region: selects no"));
  d = domain(0.01, {{{"sphere", {{"center", {0, 0, 0}}, {"radius", 0.001}}}}});
  REQUIRE_THAT(error_of(d, "empty"), Catch::Contains("empty domain"));
  d = domain(0.01, {{{"cone", 1}}});
  REQUIRE_THAT(error_of(d, "cone"), Catch::StartsWith("/bodies/0: expected exactly one shape"));
}

TEST_CASE("supports and loads by point, plane and body face", "[geometry]") {
  json d =
      domain(0.01, {{{"name", "beam"}, {"box", {{"min", {0, 0, 0}}, {"max", {0.2, 0.05, 0.03}}}}}});
  d["supports"] = {
      {{"region", {{"face", {{"body", "beam"}, {"side", "-x"}}}}}, {"fix", {"x", "y", "z"}}},
      {{"region", {{"plane", {{"axis", "z"}, {"at", 0.0}}}}}, {"fix", {"z"}}}};
  d["load_cases"] = {
      {{"name", "tip"},
       {"loads", {{{"region", {{"point", {0.2, 0.025, 0.03}}}}, {"force", {0, 0, -5}}}}}}};
  const ParticleSet ps = run(d, "regions");
  int face = 0, plane = 0, loaded = 0;
  for (int i = 0; i < ps.size(); ++i) {
    if (ps.fixed[i] == 7) {
      ++face;
      REQUIRE(ps.x(0, i) == Approx(0.005));
    }
    if (ps.fixed[i] & 4) plane += ps.x(2, i) < 0.01 ? 1 : 0;
    if (ps.loads[0].col(i).norm() > 0) {
      ++loaded;
      REQUIRE(ps.loads[0](2, i) == Approx(-5));
    }
  }
  REQUIRE(face == 5 * 3);    // the x = 0 face layer
  REQUIRE(plane == 20 * 5);  // the bottom layer (centres at z = 0.005)
  REQUIRE(loaded == 1);      // a point load on one particle
  d["supports"][0]["region"] = {{"face", {{"body", "nope"}, {"side", "-x"}}}};
  REQUIRE_THAT(error_of(d, "noface"), Catch::StartsWith("/supports/0/region/face/body: no body"));
}

TEST_CASE("symmetry planes are checked against the particle set", "[geometry]") {
  json d = domain(0.01, {{{"box", {{"min", {0, 0, 0}}, {"max", {0.2, 0.05, 0.03}}}}},
                         {{"role", "non-design"},
                          {"box", {{"min", {0, 0, 0.02}}, {"max", {0.2, 0.05, 0.03}}}}}});
  d["symmetry"] = {{{"axis", "x"}, {"at", 0.1}}, {{"axis", "y"}, {"at", 0.025}}};
  REQUIRE(error_of(d, "sym") == "");
  d["symmetry"] = {{{"axis", "z"}, {"at", 0.015}}};  // the non-design top layer has no mirror
  REQUIRE_THAT(error_of(d, "asym"),
               Catch::StartsWith("/symmetry/0: the particle set is not symmetric"));
  d["symmetry"] = {{{"axis", "x"}, {"at", 0.1003}}};
  REQUIRE_THAT(error_of(d, "offlattice"),
               Catch::StartsWith("/symmetry/0/at: must lie on a lattice plane"));
}
