#include "mesh_formats.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>
#include <sstream>

#include "picture.hpp"

namespace hmps::io {

namespace {

template <class T>
void put(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

// pads to a multiple of four bytes with `fill`
void pad4(std::string& s, char fill) {
  while (s.size() % 4) s.push_back(fill);
}

}  // namespace

std::string obj_text(const std::vector<Eigen::Vector3d>& V, const std::vector<std::array<int, 3>>& T,
                     const std::string& comment) {
  std::ostringstream os;
  os.precision(9);
  std::istringstream lines(comment);
  for (std::string l; std::getline(lines, l);) os << "# " << l << "\n";
  for (const auto& v : V) os << "v " << v[0] << " " << v[1] << " " << v[2] << "\n";
  for (const auto& t : T) os << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
  return os.str();
}

std::string ply_binary(const std::vector<Eigen::Vector3d>& V,
                       const std::vector<std::array<int, 3>>& T,
                       const std::vector<VertexScalar>& scalars, const std::string& comment) {
  std::ostringstream h;
  h << "ply\nformat binary_little_endian 1.0\n";
  std::istringstream lines(comment);
  for (std::string l; std::getline(lines, l);) h << "comment " << l << "\n";
  for (const auto& s : scalars) h << "comment " << s.name << " in " << s.unit << "\n";
  h << "element vertex " << V.size() << "\nproperty float x\nproperty float y\nproperty float z\n";
  for (const auto& s : scalars) h << "property float " << s.name << "\n";
  h << "element face " << T.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
  std::string out = h.str();
  out.reserve(out.size() + V.size() * (12 + 4 * scalars.size()) + T.size() * 13);
  for (size_t i = 0; i < V.size(); ++i) {
    for (int a = 0; a < 3; ++a) put(out, static_cast<float>(V[i][a]));
    for (const auto& s : scalars) put(out, static_cast<float>(i < s.values.size() ? s.values[i] : 0));
  }
  for (const auto& t : T) {
    put(out, std::uint8_t(3));
    for (int k = 0; k < 3; ++k) put(out, std::int32_t(t[k]));
  }
  return out;
}

std::string glb(const std::vector<Eigen::Vector3d>& V, const std::vector<std::array<int, 3>>& T,
                const VertexScalar& colour_by, double metres_per_unit,
                const std::string& generator) {
  using nlohmann::json;
  const size_t n = V.size();
  // area-weighted vertex normals
  std::vector<Eigen::Vector3d> normal(n, Eigen::Vector3d::Zero());
  for (const auto& t : T) {
    const Eigen::Vector3d f = (V[t[1]] - V[t[0]]).cross(V[t[2]] - V[t[0]]);
    for (int k = 0; k < 3; ++k) normal[t[k]] += f;
  }
  // the binary buffer: positions, normals, (colours), indices; each view 4-byte aligned
  std::string bin;
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(INFINITY), hi = -lo;
  for (const auto& v : V) {
    const Eigen::Vector3f p = (v * metres_per_unit).cast<float>();
    lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    for (int a = 0; a < 3; ++a) put(bin, p[a]);
  }
  const size_t normals_at = bin.size();
  for (auto& nv : normal) {
    const double len = nv.norm();
    const Eigen::Vector3f u = len > 0 ? (nv / len).cast<float>() : Eigen::Vector3f(0, 0, 1);
    for (int a = 0; a < 3; ++a) put(bin, u[a]);
  }
  const bool coloured = colour_by.values.size() == n && n > 0;
  const size_t colours_at = bin.size();
  if (coloured) {
    const auto [mn, mx] = std::minmax_element(colour_by.values.begin(), colour_by.values.end());
    const double a = *mn, range = std::max(*mx - *mn, 1e-300);
    for (double v : colour_by.values) {
      const auto c = viridis((v - a) / range);
      for (int k = 0; k < 3; ++k) put(bin, std::pow(c[k] / 255.0f, 2.2f));  // linear RGB
    }
  }
  const size_t indices_at = bin.size();
  for (const auto& t : T)
    for (int k = 0; k < 3; ++k) put(bin, std::uint32_t(t[k]));
  pad4(bin, '\0');

  json views = json::array(), accessors = json::array();
  auto view = [&](size_t offset, size_t length, int target) {
    views.push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", length},
                     {"target", target}});
    return int(views.size()) - 1;
  };
  const int vp = view(0, normals_at, 34962), vn = view(normals_at, n * 12, 34962);
  accessors.push_back({{"bufferView", vp}, {"componentType", 5126}, {"count", n}, {"type", "VEC3"},
                       {"min", {lo[0], lo[1], lo[2]}}, {"max", {hi[0], hi[1], hi[2]}}});
  accessors.push_back({{"bufferView", vn}, {"componentType", 5126}, {"count", n}, {"type", "VEC3"}});
  json attributes = {{"POSITION", 0}, {"NORMAL", 1}};
  if (coloured) {
    const int vc = view(colours_at, n * 12, 34962);
    accessors.push_back(
        {{"bufferView", vc}, {"componentType", 5126}, {"count", n}, {"type", "VEC3"}});
    attributes["COLOR_0"] = int(accessors.size()) - 1;
  }
  const int vi = view(indices_at, T.size() * 12, 34963);
  accessors.push_back(
      {{"bufferView", vi}, {"componentType", 5125}, {"count", T.size() * 3}, {"type", "SCALAR"}});
  json doc = {
      {"asset", {{"version", "2.0"}, {"generator", generator}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      // z up (hmps) → y up (glTF): a −90° turn about x
      {"nodes", {{{"mesh", 0}, {"rotation", {-std::sqrt(0.5), 0.0, 0.0, std::sqrt(0.5)}}}}},
      {"materials",
       {{{"pbrMetallicRoughness",
          {{"baseColorFactor", coloured ? json({1.0, 1.0, 1.0, 1.0})
                                        : json({0.8, 0.78, 0.74, 1.0})},
           {"metallicFactor", 0.0},
           {"roughnessFactor", 0.8}}},
         {"doubleSided", false}}}},
      {"meshes",
       {{{"primitives",
          {{{"attributes", attributes}, {"indices", int(accessors.size()) - 1},
            {"material", 0}, {"mode", 4}}}}}}},
      {"accessors", accessors},
      {"bufferViews", views},
      {"buffers", {{{"byteLength", bin.size()}}}}};
  if (coloured)
    doc["meshes"][0]["extras"] = {{"colour", colour_by.name}, {"unit", colour_by.unit}};
  std::string js = doc.dump();
  pad4(js, ' ');
  std::string out;
  put(out, std::uint32_t(0x46546C67));  // "glTF"
  put(out, std::uint32_t(2));
  put(out, std::uint32_t(12 + 8 + js.size() + 8 + bin.size()));
  put(out, std::uint32_t(js.size()));
  put(out, std::uint32_t(0x4E4F534A));  // "JSON"
  out += js;
  put(out, std::uint32_t(bin.size()));
  put(out, std::uint32_t(0x004E4942));  // "BIN\0"
  out += bin;
  return out;
}

std::string csv_points(const Eigen::Matrix3Xd& P, const std::string& unit,
                       const std::vector<VertexScalar>& columns) {
  std::ostringstream os;
  os.precision(10);
  os << "x_" << unit << ",y_" << unit << ",z_" << unit;
  for (const auto& c : columns) os << "," << c.name << "_" << c.unit;
  os << "\n";
  for (Eigen::Index i = 0; i < P.cols(); ++i) {
    os << P(0, i) << "," << P(1, i) << "," << P(2, i);
    for (const auto& c : columns) os << "," << (size_t(i) < c.values.size() ? c.values[i] : 0.0);
    os << "\n";
  }
  return os.str();
}

}  // namespace hmps::io
