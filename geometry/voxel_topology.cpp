#include "voxel_topology.hpp"

#include <algorithm>
#include <unordered_set>

#include "solver/lattice.hpp"

namespace hmps::geometry {

VoxelTopology voxel_topology(const std::vector<Eigen::Vector3i>& voxels) {
  VoxelTopology t;
  if (voxels.empty()) return t;
  // χ: every cell of the union once, counted with the sign (−1)^dimension; a cell of the
  // doubled lattice has the coordinate 2 i + 1 along an axis where it spans the cube's interior,
  // an even one where it lies on a bounding plane
  std::unordered_set<std::int64_t> cells;
  cells.reserve(8 * voxels.size());
  for (const Eigen::Vector3i& v : voxels)
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        for (int c = 0; c < 3; ++c) {
          const Eigen::Vector3i cell = 2 * v + Eigen::Vector3i(a, b, c);
          if (!cells.insert(solver::lattice_key(cell)).second) continue;
          const int dim = (a == 1) + (b == 1) + (c == 1);
          t.euler += dim % 2 == 0 ? 1 : -1;
        }
  // a dense box around the voxels, one void layer beyond them on every side
  Eigen::Vector3i lo = voxels[0], hi = voxels[0];
  for (const Eigen::Vector3i& v : voxels) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  lo -= Eigen::Vector3i::Ones(), hi += Eigen::Vector3i::Ones();
  const Eigen::Vector3i n = hi - lo + Eigen::Vector3i::Ones();
  const long size = long(n.x()) * n.y() * n.z();
  auto at = [&](int i, int j, int k) { return (long(i) * n.y() + j) * n.z() + k; };
  std::vector<std::uint8_t> solid(size, 0), seen(size, 0);
  for (const Eigen::Vector3i& v : voxels) {
    const Eigen::Vector3i q = v - lo;
    solid[at(q.x(), q.y(), q.z())] = 1;
  }
  // components of one kind from every unseen cell of it: solid by 26, void by 6 neighbours
  auto components = [&](bool of_solid, bool corners) {
    long count = 0;
    std::vector<long> queue;
    for (long s = 0; s < size; ++s) {
      if (seen[s] || bool(solid[s]) != of_solid) continue;
      ++count;
      seen[s] = 1;
      queue.assign(1, s);
      for (size_t q = 0; q < queue.size(); ++q) {
        const long c = queue[q];
        const int i = int(c / (long(n.y()) * n.z())), j = int(c / n.z() % n.y()),
                  k = int(c % n.z());
        for (int a = -1; a <= 1; ++a)
          for (int b = -1; b <= 1; ++b)
            for (int d = -1; d <= 1; ++d) {
              const int m = std::abs(a) + std::abs(b) + std::abs(d);
              if (m == 0 || (!corners && m > 1)) continue;
              const int ii = i + a, jj = j + b, kk = k + d;
              if (ii < 0 || jj < 0 || kk < 0 || ii >= n.x() || jj >= n.y() || kk >= n.z()) continue;
              const long e = at(ii, jj, kk);
              if (!seen[e] && bool(solid[e]) == of_solid) seen[e] = 1, queue.push_back(e);
            }
      }
    }
    return count;
  };
  t.pieces = components(true, true);
  // the void layer around the box makes the outside one component, the first found (cell 0)
  t.cavities = components(false, false) - 1;
  t.tunnels = t.pieces + t.cavities - t.euler;
  return t;
}

}  // namespace hmps::geometry
