#include "filter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hmps::formfinding {

void build_filter(Sites& s, double radius, FilterLayout layout) {
  FilterNeighbourhood& fn = s.filter;
  fn = FilterNeighbourhood{};

  // the bounding box of the lattice, padded by the stencil's reach
  const int reach = std::max(0, static_cast<int>(std::ceil(radius / s.l0)));
  Eigen::Vector3i lo = Eigen::Vector3i::Constant(std::numeric_limits<int>::max());
  Eigen::Vector3i hi = Eigen::Vector3i::Constant(std::numeric_limits<int>::min());
  for (int i = 0; i < s.n; ++i) lo = lo.cwiseMin(s.ijk[i]), hi = hi.cwiseMax(s.ijk[i]);
  if (s.n == 0) lo = hi = Eigen::Vector3i::Zero();
  fn.lo = lo - Eigen::Vector3i::Constant(reach);
  fn.dims = (hi - lo).array() + 1 + 2 * reach;
  const double cells = double(fn.dims[0]) * fn.dims[1] * fn.dims[2];

  const bool grid = layout == FilterLayout::grid ||
                    (layout == FilterLayout::automatic && cells <= 16.0 * s.n + double(1 << 22));
  if (grid) {
    // the stencil in lattice order (x slowest, z fastest), which is the sites' order, so that a
    // site's neighbours come in ascending index; the same inclusion rule and weights as a
    // search over the centres (exact where l0 and the centres are binary fractions)
    const double r2 = radius * radius;
    for (int a = -reach; a <= reach; ++a)
      for (int b = -reach; b <= reach; ++b)
        for (int c = -reach; c <= reach; ++c) {
          const Eigen::Vector3d d = Eigen::Vector3d(a, b, c) * s.l0;
          const double d2 = d.squaredNorm();
          if (!(a == 0 && b == 0 && c == 0) && !(d2 > 0 && d2 < r2)) continue;
          fn.step.push_back((std::int64_t(a) * fn.dims[1] + b) * fn.dims[2] + c);
          fn.weight.push_back(radius - d.norm());
        }
    fn.cell_site.assign(static_cast<size_t>(cells), -1);
    for (int i = 0; i < s.n; ++i) fn.cell_site[fn.cell(s.ijk[i])] = i;
  } else {
    // a sparse domain: the neighbourhoods stored per site
    sites_within(s.x, radius, true, fn.offset, fn.index);
    fn.entry_weight.resize(fn.index.size());
    for (int i = 0; i < s.n; ++i)
      for (int e = fn.offset[i]; e < fn.offset[i + 1]; ++e)
        fn.entry_weight[e] = radius - (s.x.col(fn.index[e]) - s.x.col(i)).norm();
  }

  s.filter_weight_sum.assign(s.n, 0.0);
#pragma omp parallel for schedule(static)
  for (int i = 0; i < s.n; ++i) {
    double sum = 0;
    for_each_filter_neighbour(s, i, [&](int, double w) { sum += w; });
    s.filter_weight_sum[i] = sum;
  }
}

Eigen::VectorXd filter_sensitivity(const Sites& s, const Eigen::VectorXd& a) {
  Eigen::VectorXd out(s.n);
#pragma omp parallel for schedule(static)
  for (int i = 0; i < s.n; ++i) {
    double num = 0;
    for_each_filter_neighbour(s, i, [&](int j, double w) { num += w * a[j]; });
    out[i] = num / s.filter_weight_sum[i];
  }
  return out;
}

Eigen::VectorXd filter_transpose(const Sites& s, const Eigen::VectorXd& d) {
  Eigen::VectorXd out(s.n);
  const double* wsum = s.filter_weight_sum.data();
#pragma omp parallel for schedule(static)
  for (int j = 0; j < s.n; ++j) {
    double sum = 0;
    for_each_filter_neighbour(s, j, [&](int i, double w) { sum += w / wsum[i] * d[i]; });
    out[j] = sum;
  }
  return out;
}

void symmetrize(const Sites& s, Eigen::VectorXd& a) {
  std::vector<double> sum(s.n, 0.0);
  std::vector<int> count(s.n, 0);
  for (int i = 0; i < s.n; ++i) sum[s.orbit[i]] += a[i], ++count[s.orbit[i]];
  for (int i = 0; i < s.n; ++i) a[i] = sum[s.orbit[i]] / count[s.orbit[i]];
}

}  // namespace hmps::formfinding
