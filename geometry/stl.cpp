#include "stl.hpp"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "io/output.hpp"

namespace hmps::geometry {

namespace {

struct VertexKey {
  double x, y, z;
  bool operator<(const VertexKey& o) const {
    if (x != o.x) return x < o.x;
    if (y != o.y) return y < o.y;
    return z < o.z;
  }
};

class Builder {
 public:
  void add(const Eigen::Vector3d (&t)[3]) {
    std::array<int, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      const VertexKey key{t[k][0], t[k][1], t[k][2]};
      auto it = index_.find(key);
      if (it == index_.end()) {
        it = index_.emplace(key, static_cast<int>(mesh_.vertices.size())).first;
        mesh_.vertices.push_back(t[k]);
      }
      tri[k] = it->second;
    }
    mesh_.triangles.push_back(tri);  // degenerate ones too: prepare_solid counts them
  }
  TriangleMesh take() { return std::move(mesh_); }

 private:
  TriangleMesh mesh_;
  std::map<VertexKey, int> index_;
};

}  // namespace

TriangleMesh read_stl(const std::string& file) {
  // a bounded read of a regular file (not a device or a pipe that never ends)
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw std::runtime_error(
        "cannot read STL file " + file + ": " +
        (std::filesystem::exists(file, ec) ? "not a regular file" : "no such file"));
  if (std::filesystem::file_size(file, ec) > kMaxStlBytes || ec)
    throw std::runtime_error("STL file " + file + " is larger than " +
                             std::to_string(kMaxStlBytes >> 20) +
                             " MiB, the limit of an STL input");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read STL file " + file);
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Builder b;
  // binary when the size matches the triangle count of the header
  if (data.size() >= 84) {
    std::uint32_t n = 0;
    std::memcpy(&n, data.data() + 80, 4);
    if (data.size() == 84 + 50ull * n) {
      for (std::uint32_t t = 0; t < n; ++t) {
        const char* p = data.data() + 84 + 50ull * t + 12;
        Eigen::Vector3d v[3];
        for (int k = 0; k < 3; ++k)
          for (int a = 0; a < 3; ++a) {
            float f;
            std::memcpy(&f, p + 12 * k + 4 * a, 4);
            v[k][a] = f;
          }
        if (!v[0].allFinite() || !v[1].allFinite() || !v[2].allFinite())
          throw std::runtime_error("STL file " + file + ": triangle " + std::to_string(t) +
                                   " has a vertex that is not a finite number");
        b.add(v);
      }
      TriangleMesh m = b.take();
      if (m.triangles.empty()) throw std::runtime_error("STL file " + file + " has no triangles");
      return m;
    }
  }
  std::istringstream is(data);
  std::string word;
  if (!(is >> word) || word != "solid")
    throw std::runtime_error("STL file " + file + " is neither binary (size mismatch) nor ASCII");
  Eigen::Vector3d v[3];
  int k = 0;
  while (is >> word) {
    if (word == "vertex") {
      if (k > 2)
        throw std::runtime_error("STL file " + file + ": a facet with more than 3 vertices");
      if (!(is >> v[k][0] >> v[k][1] >> v[k][2]))
        throw std::runtime_error("STL file " + file + ": malformed vertex");
      if (!v[k].allFinite())
        throw std::runtime_error("STL file " + file + ": a vertex that is not a finite number");
      ++k;
    } else if (word == "endfacet") {
      if (k != 3) throw std::runtime_error("STL file " + file + ": a facet without 3 vertices");
      b.add(v);
      k = 0;
    }
  }
  TriangleMesh m = b.take();
  if (m.triangles.empty()) throw std::runtime_error("STL file " + file + " has no triangles");
  return m;
}

void write_stl_binary(const std::string& file, const TriangleMesh& mesh) {
  io::write_file_atomic(file, stl_binary(mesh));
}

std::string stl_binary(const TriangleMesh& mesh, const std::string& title) {
  std::ostringstream out;
  char header[80] = {};
  std::snprintf(header, sizeof header, "%s", title.c_str());
  out.write(header, 80);
  const std::uint32_t n = static_cast<std::uint32_t>(mesh.triangles.size());
  out.write(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    const Eigen::Vector3d nrm = (b - a).cross(c - a).normalized();
    float f[12];
    for (int i = 0; i < 3; ++i) f[i] = static_cast<float>(nrm[i]);
    for (int i = 0; i < 3; ++i)
      f[3 + i] = static_cast<float>(a[i]), f[6 + i] = static_cast<float>(b[i]),
            f[9 + i] = static_cast<float>(c[i]);
    out.write(reinterpret_cast<const char*>(f), 48);
    const std::uint16_t attr = 0;
    out.write(reinterpret_cast<const char*>(&attr), 2);
  }
  return out.str();
}

std::string stl_ascii(const TriangleMesh& mesh, const std::string& title) {
  std::ostringstream os;
  os.precision(9);
  os << "solid " << title << "\n";
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    const Eigen::Vector3d& b = mesh.vertices[t[1]];
    const Eigen::Vector3d& c = mesh.vertices[t[2]];
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    os << "facet normal " << n[0] << " " << n[1] << " " << n[2] << "\nouter loop\n";
    for (const Eigen::Vector3d* v : {&a, &b, &c})
      os << "vertex " << (*v)[0] << " " << (*v)[1] << " " << (*v)[2] << "\n";
    os << "endloop\nendfacet\n";
  }
  os << "endsolid " << title << "\n";
  return os.str();
}

long open_or_inconsistent_edges(const TriangleMesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  long bad = 0;
  for (const auto& [e, count] : directed) {
    auto it = directed.find({e.second, e.first});
    const int back = it == directed.end() ? 0 : it->second;
    if (count != 1 || back != 1) ++bad;
  }
  return bad;
}

double signed_volume(const TriangleMesh& mesh) {
  double v = 0;
  for (const auto& t : mesh.triangles)
    v += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]]));
  return v / 6;
}

namespace {

// union-find with path halving
int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

// merges vertices closer than tol: a hash grid of cell tol, each vertex joined to the first
// representative found within tol in its 27 neighbouring cells; returns the vertices merged
long weld(TriangleMesh& m, double tol) {
  struct CellHash {
    std::size_t operator()(const Eigen::Vector3i& c) const {
      return std::size_t(c[0]) * 73856093u ^ std::size_t(c[1]) * 19349663u ^
             std::size_t(c[2]) * 83492791u;
    }
  };
  struct CellEq {
    bool operator()(const Eigen::Vector3i& a, const Eigen::Vector3i& b) const { return a == b; }
  };
  std::unordered_map<Eigen::Vector3i, std::vector<int>, CellHash, CellEq> grid;
  const int n = static_cast<int>(m.vertices.size());
  std::vector<int> rep(n), index(n, -1);
  std::vector<Eigen::Vector3d> kept;
  long merged = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d& v = m.vertices[i];
    const Eigen::Vector3i c = (v / tol).array().floor().cast<int>();
    int found = -1;
    for (int dx = -1; dx <= 1 && found < 0; ++dx)
      for (int dy = -1; dy <= 1 && found < 0; ++dy)
        for (int dz = -1; dz <= 1 && found < 0; ++dz) {
          auto it = grid.find(c + Eigen::Vector3i(dx, dy, dz));
          if (it == grid.end()) continue;
          for (int k : it->second)
            if ((kept[k] - v).norm() <= tol) {
              found = k;
              break;
            }
        }
    if (found < 0) {
      found = static_cast<int>(kept.size());
      kept.push_back(v);
      grid[c].push_back(found);
    } else {
      ++merged;
    }
    rep[i] = found;
  }
  for (auto& t : m.triangles)
    for (int& k : t) k = rep[k];
  m.vertices = std::move(kept);
  return merged;
}

}  // namespace

std::vector<Shell> prepare_solid(TriangleMesh m, SolidRepair* repair) {
  SolidRepair r;
  if (m.vertices.empty()) throw std::runtime_error("has no vertex");
  Eigen::Vector3d lo = m.vertices[0], hi = lo;
  for (const auto& v : m.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  const double diag = (hi - lo).norm();
  if (!(diag > 0)) throw std::runtime_error("has no extent (all vertices coincide)");
  // weld seams that differ by rounding, then drop the facets left without area
  r.weld_tolerance = kWeldTolerance * diag;
  r.welded = weld(m, r.weld_tolerance);
  std::vector<std::array<int, 3>> tris;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d& a = m.vertices[t[0]];
    const double area2 = (m.vertices[t[1]] - a).cross(m.vertices[t[2]] - a).norm();
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || !(area2 > 1e-14 * diag * diag))
      ++r.zero_area;
    else
      tris.push_back(t);
  }
  m.triangles = std::move(tris);
  if (m.triangles.empty()) throw std::runtime_error("has no facet of positive area");
  if (const long bad = open_or_inconsistent_edges(m); bad > 0)
    throw std::runtime_error("is not closed (" + std::to_string(bad) +
                             " open or inconsistently oriented edges" +
                             (r.welded ? ", after welding " + std::to_string(r.welded) +
                                             " vertices within " + std::to_string(r.weld_tolerance)
                                       : std::string()) +
                             ")");
  // shells: triangles connected through shared vertices
  const int nv = static_cast<int>(m.vertices.size());
  std::vector<int> parent(nv);
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto& t : m.triangles)
    for (int k = 1; k < 3; ++k) parent[find_root(parent, t[k])] = find_root(parent, t[0]);
  std::map<int, int> shell_of_root;
  std::vector<Shell> shells;
  for (const auto& t : m.triangles) {
    const int root = find_root(parent, t[0]);
    auto [it, fresh] = shell_of_root.emplace(root, static_cast<int>(shells.size()));
    if (fresh) shells.emplace_back();
    shells[it->second].mesh.triangles.push_back(t);
  }
  // each shell with its own vertices; its orientation from the sign of its volume
  int negative = 0;
  std::vector<double> volume;
  for (Shell& s : shells) {
    std::unordered_map<int, int> local;
    for (auto& t : s.mesh.triangles)
      for (int& k : t) {
        auto [it, fresh] = local.emplace(k, static_cast<int>(s.mesh.vertices.size()));
        if (fresh) s.mesh.vertices.push_back(m.vertices[k]);
        k = it->second;
      }
    volume.push_back(signed_volume(s.mesh));
    if (volume.back() < 0) ++negative;
  }
  r.inverted = negative == static_cast<int>(shells.size());
  for (size_t k = 0; k < shells.size(); ++k) {
    Shell& s = shells[k];
    s.cavity = !r.inverted && volume[k] < 0;
    if (volume[k] < 0)
      for (auto& t : s.mesh.triangles) std::swap(t[1], t[2]);
    r.cavities += s.cavity ? 1 : 0;
  }
  r.shells = static_cast<long>(shells.size());
  if (repair) *repair = r;
  return shells;
}

}  // namespace hmps::geometry
