#include "stl.hpp"

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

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
    if (tri[0] != tri[1] && tri[1] != tri[2] && tri[0] != tri[2]) mesh_.triangles.push_back(tri);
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
  std::ofstream out(file, std::ios::binary);
  if (!out) throw std::runtime_error("cannot write " + file);
  char header[80] = "hmps binary STL";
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
  if (!out) throw std::runtime_error("cannot write " + file);
}

std::string stl_ascii(const TriangleMesh& mesh) {
  std::ostringstream os;
  os.precision(9);
  os << "solid hmps\n";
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
  os << "endsolid hmps\n";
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

}  // namespace hmps::geometry
