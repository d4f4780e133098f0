#include "filter.hpp"

namespace hmps::formfinding {

void build_filter(Sites& s, double radius) {
  sites_within(s.x, radius, true, s.filter_offset, s.filter_index);
  s.filter_weight.resize(s.filter_index.size());
  s.filter_weight_sum.assign(s.n, 0.0);
  for (int i = 0; i < s.n; ++i)
    for (int e = s.filter_offset[i]; e < s.filter_offset[i + 1]; ++e) {
      s.filter_weight[e] = radius - (s.x.col(s.filter_index[e]) - s.x.col(i)).norm();
      s.filter_weight_sum[i] += s.filter_weight[e];
    }
}

Eigen::VectorXd filter_sensitivity(const Sites& s, const Eigen::VectorXd& a) {
  Eigen::VectorXd out(s.n);
#pragma omp parallel for schedule(static)
  for (int i = 0; i < s.n; ++i) {
    double num = 0;
    for (int e = s.filter_offset[i]; e < s.filter_offset[i + 1]; ++e)
      num += s.filter_weight[e] * a[s.filter_index[e]];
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
    for (int e = s.filter_offset[j]; e < s.filter_offset[j + 1]; ++e)
      sum += s.filter_weight[e] / wsum[s.filter_index[e]] * d[s.filter_index[e]];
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
