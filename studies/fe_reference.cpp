#include "fe_reference.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>

namespace hmps::studies {

namespace fs = std::filesystem;

namespace {

// half-lattice node coordinates (2 ijk + {0, 1, 2}) packed into one key
using NodeKey = std::array<long, 3>;
std::uint64_t pack(const NodeKey& k) {
  constexpr long bias = 1L << 20;
  return (std::uint64_t(k[0] + bias) << 42) | (std::uint64_t(k[1] + bias) << 21) |
         std::uint64_t(k[2] + bias);
}

constexpr int kCorner[8][3] = {{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0},
                               {0, 0, 2}, {2, 0, 2}, {2, 2, 2}, {0, 2, 2}};
constexpr int kEdge[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                              {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};

// the nodes of every voxel (corners, then edge midpoints for C3D20R), numbered from 1
struct Mesh {
  std::vector<NodeKey> node;                 // per node number − 1
  std::vector<std::vector<int>> element;     // per voxel, node numbers
  std::vector<std::vector<NodeKey>> corner;  // per voxel, its node keys
  std::array<long, 3> lo{}, hi{};            // bounding box in half-lattice units
};

Mesh mesh_of(const FeProblem& p, FeElement element) {
  Mesh m;
  std::unordered_map<std::uint64_t, int> number;
  auto node = [&](const NodeKey& k) {
    const auto [it, fresh] = number.emplace(pack(k), static_cast<int>(m.node.size()) + 1);
    if (fresh) m.node.push_back(k);
    return it->second;
  };
  m.lo = {LONG_MAX, LONG_MAX, LONG_MAX};
  m.hi = {LONG_MIN, LONG_MIN, LONG_MIN};
  for (const Eigen::Vector3i& v : p.voxel) {
    std::vector<NodeKey> keys;
    for (const auto& c : kCorner)
      keys.push_back({2L * v[0] + c[0], 2L * v[1] + c[1], 2L * v[2] + c[2]});
    if (element == FeElement::c3d20r)
      for (const auto& e : kEdge)
        keys.push_back({(keys[e[0]][0] + keys[e[1]][0]) / 2, (keys[e[0]][1] + keys[e[1]][1]) / 2,
                        (keys[e[0]][2] + keys[e[1]][2]) / 2});
    std::vector<int> conn;
    for (const NodeKey& k : keys) conn.push_back(node(k));
    m.element.push_back(conn);
    m.corner.push_back(keys);
    for (int a = 0; a < 3; ++a) {
      m.lo[a] = std::min(m.lo[a], 2L * v[a]);
      m.hi[a] = std::max(m.hi[a], 2L * v[a] + 2);
    }
  }
  return m;
}

bool centre_inside(const Eigen::Vector3i& v, double l0, const io::SelectBox& b) {
  for (int a = 0; a < 3; ++a) {
    const double c = (v[a] + 0.5) * l0;
    if (!(b.lo[a] < c && c < b.hi[a])) return false;
  }
  return true;
}

// faces placement: node k lies on every bounding-box face that the box is thin against and
// touches
bool on_faces(const NodeKey& k, const io::SelectBox& b, const Mesh& m, double l0) {
  for (int a = 0; a < 3; ++a) {
    if (b.hi[a] - b.lo[a] > 1.01 * l0) continue;
    const double face_lo = 0.5 * l0 * double(m.lo[a]), face_hi = 0.5 * l0 * double(m.hi[a]);
    if (b.lo[a] <= face_lo + 1e-9 * l0 && k[a] != m.lo[a]) return false;
    if (b.hi[a] >= face_hi - 1e-9 * l0 && k[a] != m.hi[a]) return false;
  }
  return true;
}

std::string unique_dir() {
  static std::atomic<int> counter{0};
  return (fs::temp_directory_path() /
          ("hmps-fe-" + std::to_string(::getpid()) + "-" + std::to_string(counter++)))
      .string();
}

}  // namespace

bool fe_available(const std::string& executable) {
  const std::string cmd = "command -v '" + executable + "' >/dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

FeResult fe_compliance(const FeProblem& p, const FeOptions& o) {
  FeResult r;
  const auto t0 = std::chrono::steady_clock::now();
  if (p.voxel.empty()) {
    r.message = "no voxel";
    return r;
  }
  const Mesh m = mesh_of(p, o.element);
  const double l0 = p.l0;
  std::map<int, std::uint8_t> fixed;     // node → fixed components (bits)
  std::map<int, Eigen::Vector3d> force;  // node → force [N]
  auto add_force = [&](int n, const Eigen::Vector3d& f) {
    auto [it, fresh] = force.emplace(n, Eigen::Vector3d::Zero());
    it->second += f;
  };
  const int nv = static_cast<int>(p.voxel.size());
  if (o.placement == FePlacement::particles) {
    for (int v = 0; v < nv; ++v) {
      const auto& conn = m.element[v];
      if (p.fixed[v])
        for (int n : conn) fixed[n] |= p.fixed[v];
      const Eigen::Vector3d f = p.force.col(v);
      if (f.squaredNorm() > 0)
        for (int n : conn) add_force(n, f / double(conn.size()));
    }
  } else {
    for (const io::Support& s : p.supports) {
      if (s.region.kind != io::SelectBox::Kind::box) {
        r.message = s.path + ": the faces placement takes box regions only";
        return r;
      }
      for (int v = 0; v < nv; ++v)
        if (centre_inside(p.voxel[v], l0, s.region))
          for (size_t c = 0; c < m.corner[v].size(); ++c)
            if (on_faces(m.corner[v][c], s.region, m, l0)) fixed[m.element[v][c]] |= s.fix;
    }
    for (const io::Load& ld : p.loads) {
      if (ld.region.kind != io::SelectBox::Kind::box) {
        r.message = ld.path + ": the faces placement takes box regions only";
        return r;
      }
      std::set<int> nodes;
      for (int v = 0; v < nv; ++v)
        if (centre_inside(p.voxel[v], l0, ld.region))
          for (size_t c = 0; c < m.corner[v].size(); ++c)
            if (on_faces(m.corner[v][c], ld.region, m, l0)) nodes.insert(m.element[v][c]);
      for (int n : nodes) add_force(n, ld.force / double(nodes.size()));
    }
    if (p.self_weight) {
      const Eigen::Vector3d g(0, 0, -p.material.density * 9.81 * l0 * l0 * l0);
      for (int v = 0; v < nv; ++v)
        for (int n : m.element[v]) add_force(n, g / double(m.element[v].size()));
    }
  }
  if (force.empty()) {
    r.message = "no loaded node";
    return r;
  }
  if (fixed.empty()) {
    r.message = "no supported node";
    return r;
  }

  // the deck
  const fs::path dir = unique_dir();
  fs::create_directories(dir);
  {
    std::ofstream f(dir / "form.inp");
    f.precision(12);
    f << std::scientific;
    f << "*NODE, NSET=NALL\n";
    for (size_t n = 0; n < m.node.size(); ++n)
      f << n + 1 << ", " << 0.5 * l0 * double(m.node[n][0]) << ", "
        << 0.5 * l0 * double(m.node[n][1]) << ", " << 0.5 * l0 * double(m.node[n][2]) << "\n";
    f << "*ELEMENT, TYPE=" << (o.element == FeElement::c3d20r ? "C3D20R" : "C3D8I")
      << ", ELSET=EALL\n";
    for (int e = 0; e < nv; ++e) {
      f << e + 1;
      const auto& conn = m.element[e];
      for (size_t k = 0; k < conn.size(); ++k) f << (k == 15 ? ",\n" : ", ") << conn[k];
      f << "\n";
    }
    f << std::defaultfloat << "*MATERIAL, NAME=M\n*ELASTIC\n"
      << std::scientific << p.material.youngs_modulus << ", " << std::defaultfloat
      << p.material.poisson_ratio
      << "\n*SOLID SECTION, ELSET=EALL, MATERIAL=M\n*NSET, NSET=NLOAD\n";
    for (const auto& [n, fv] : force) f << n << "\n";
    f << "*STEP\n*STATIC\n*BOUNDARY\n";
    for (const auto& [n, bits] : fixed)
      for (int a = 0; a < 3; ++a)
        if (bits >> a & 1) f << n << ", " << a + 1 << ", " << a + 1 << ", 0.\n";
    f << "*CLOAD\n" << std::scientific;
    for (const auto& [n, fv] : force)
      for (int a = 0; a < 3; ++a)
        if (fv[a] != 0) f << n << ", " << a + 1 << ", " << fv[a] << "\n";
    f << "*NODE PRINT, NSET=NLOAD\nU\n*END STEP\n";
  }
  const std::string cmd = "cd '" + dir.string() +
                          "' && OMP_NUM_THREADS=" + std::to_string(std::max(1, o.threads)) + " '" +
                          o.executable + "' -i form > ccx.log 2>&1";
  const int rc = std::system(cmd.c_str());
  std::unordered_map<int, Eigen::Vector3d> u;
  {
    std::ifstream dat(dir / "form.dat");
    std::string line;
    while (std::getline(dat, line)) {
      std::istringstream is(line);
      int n;
      double a, b, c;
      std::string rest;
      if (is >> n >> a >> b >> c && !(is >> rest)) u[n] = Eigen::Vector3d(a, b, c);
    }
  }
  std::string log;
  if (rc != 0 || u.size() != force.size()) {
    std::ifstream lf(dir / "ccx.log");
    std::stringstream ss;
    ss << lf.rdbuf();
    log = ss.str();
    if (log.size() > 600) log = "…" + log.substr(log.size() - 600);
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
  if (rc != 0) {
    r.message = "CalculiX (" + o.executable + ") failed with status " + std::to_string(rc) +
                (log.empty() ? "" : ": " + log);
    return r;
  }
  if (u.size() != force.size()) {
    r.message = "CalculiX printed " + std::to_string(u.size()) + " of " +
                std::to_string(force.size()) + " loaded nodes' displacements" +
                (log.empty() ? "" : ": " + log);
    return r;
  }
  for (const auto& [n, fv] : force) r.compliance += fv.dot(u.at(n));
  r.elements = nv;
  r.nodes = static_cast<long>(m.node.size());
  r.fixed_nodes = static_cast<long>(fixed.size());
  r.loaded_nodes = static_cast<long>(force.size());
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.ok = true;
  return r;
}

FeResult form_fe_objective(const io::Domain& d, const formfinding::Sites& s,
                           const std::vector<std::uint8_t>& solid, const FeOptions& o) {
  FeProblem p;
  p.l0 = s.l0;
  p.material = d.material;
  std::vector<int> site;
  for (int i = 0; i < s.n; ++i)
    if (solid[i]) site.push_back(i), p.voxel.push_back(s.ijk[i]), p.fixed.push_back(s.fixed[i]);
  p.supports = d.supports;
  FeResult total;
  total.ok = true;
  for (size_t c = 0; c < d.load_cases.size(); ++c) {
    p.force.resize(3, static_cast<long>(site.size()));
    for (size_t q = 0; q < site.size(); ++q) p.force.col(long(q)) = s.loads[c].col(site[q]);
    p.loads = d.load_cases[c].loads;
    p.self_weight = d.load_cases[c].self_weight;
    const FeResult r = fe_compliance(p, o);
    if (!r.ok) return r;
    total.compliance += d.load_cases[c].weight * r.compliance;
    total.elements = r.elements, total.nodes = r.nodes;
    total.fixed_nodes = r.fixed_nodes, total.loaded_nodes = r.loaded_nodes;
    total.seconds += r.seconds;
  }
  return total;
}

}  // namespace hmps::studies
