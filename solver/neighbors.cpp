#include "neighbors.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace hmps::solver {

NeighborLists find_neighbors(const Eigen::Matrix3Xd& x, double radius) {
  const int n = static_cast<int>(x.cols());
  NeighborLists out;
  out.offset.assign(n + 1, 0);
  if (n == 0) return out;

  // bin particles into cells of size radius
  const Eigen::Vector3d lo = x.rowwise().minCoeff();
  const Eigen::Vector3d hi = x.rowwise().maxCoeff();
  Eigen::Vector3i dims;
  for (int a = 0; a < 3; ++a)
    dims[a] = std::max(1, static_cast<int>(std::floor((hi[a] - lo[a]) / radius)) + 1);
  auto cell_of = [&](int i) {
    Eigen::Vector3i c;
    for (int a = 0; a < 3; ++a)
      c[a] = std::min(dims[a] - 1, static_cast<int>((x(a, i) - lo[a]) / radius));
    return c;
  };
  auto flat = [&](const Eigen::Vector3i& c) {
    return (static_cast<long>(c[0]) * dims[1] + c[1]) * dims[2] + c[2];
  };
  std::vector<long> cell(n);
  for (int i = 0; i < n; ++i) cell[i] = flat(cell_of(i));
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return cell[a] < cell[b]; });
  // cell ranges in `order` (sparse: binary search instead of a dense cell array)
  std::vector<long> sorted_cells(n);
  for (int k = 0; k < n; ++k) sorted_cells[k] = cell[order[k]];

  const double r2 = radius * radius;
  std::vector<std::vector<int>> rows(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3i c = cell_of(i);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const Eigen::Vector3i cc = c + Eigen::Vector3i(dx, dy, dz);
          if ((cc.array() < 0).any() || (cc.array() >= dims.array()).any()) continue;
          const long key = flat(cc);
          auto range = std::equal_range(sorted_cells.begin(), sorted_cells.end(), key);
          for (auto it = range.first; it != range.second; ++it) {
            const int j = order[it - sorted_cells.begin()];
            if (j == i) continue;
            const double d2 = (x.col(j) - x.col(i)).squaredNorm();
            if (d2 > 0 && d2 < r2) rows[i].push_back(j);
          }
        }
    std::sort(rows[i].begin(), rows[i].end());
  }
  for (int i = 0; i < n; ++i) out.offset[i + 1] = out.offset[i] + static_cast<int>(rows[i].size());
  out.index.reserve(out.offset[n]);
  for (int i = 0; i < n; ++i) out.index.insert(out.index.end(), rows[i].begin(), rows[i].end());
  return out;
}

}  // namespace hmps::solver
