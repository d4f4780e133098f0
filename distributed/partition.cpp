#include "partition.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "solver/quadratic.hpp"

namespace hmps::distributed {

using solver::Model;

std::vector<int> slab_owners(const Model& m, int parts) {
  if (parts < 1 || parts > m.n)
    throw PartitionError("cannot split " + std::to_string(m.n) + " particles into " +
                         std::to_string(parts) + " parts");
  std::vector<int> order(m.n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return m.X(0, a) < m.X(0, b); });
  std::vector<int> owner(m.n);
  for (int k = 0; k < m.n; ++k)
    owner[order[k]] = static_cast<int>(static_cast<long>(k) * parts / m.n);
  return owner;
}

int halo_radii(const Model& m) { return m.quadratic() || m.bond_penalty() ? 3 : 2; }

Part make_part(const Model& m, const std::vector<int>& owners, int part) {
  if (m.mirrored()) throw PartitionError("a mirrored model (symmetric part) is not partitioned");
  if (static_cast<int>(owners.size()) != m.n)
    throw PartitionError("the owners do not match the model's particles");
  // the owned slab's x range, widened by what the force of an owned particle reaches
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int i = 0; i < m.n; ++i)
    if (owners[i] == part) lo = std::min(lo, m.X(0, i)), hi = std::max(hi, m.X(0, i));
  if (!(lo <= hi)) throw PartitionError("part " + std::to_string(part) + " owns no particle");
  const double reach = halo_radii(m) * m.re + 1e-6 * m.l0;
  Part p;
  for (int i = 0; i < m.n; ++i)
    if (m.X(0, i) >= lo - reach && m.X(0, i) <= hi + reach) {
      if (owners[i] == part) p.owned.push_back(static_cast<int>(p.local.size()));
      p.local.push_back(i);
    }
  // the local particles in the whole model's order, so that a row whose neighbours are all
  // local is found in the same order and built with the same arithmetic
  const int n = static_cast<int>(p.local.size());
  Eigen::Matrix3Xd X(3, n), load(3, n);
  std::vector<std::uint8_t> fixed(n);
  for (int k = 0; k < n; ++k) {
    X.col(k) = m.X.col(p.local[k]);
    load.col(k) = m.load.col(p.local[k]);
    fixed[k] = m.fixed[p.local[k]];
  }
  solver::BuildOptions bo;
  bo.lift_singular = true;
  bo.lifted = &p.lifted;
  // the radius factor whose product with l0 is the whole model's re to the bit
  double factor = m.re / m.l0;
  while (factor * m.l0 > m.re) factor = std::nextafter(factor, 0.0);
  while (factor * m.l0 < m.re) factor = std::nextafter(factor, 1e300);
  p.model = solver::build_model(X, m.l0, factor, m.material, std::move(fixed), std::move(load), bo);
  p.model.stabilisation = m.stabilisation;
  p.model.penalty = m.penalty;
  if (!m.scale.empty()) {
    p.model.scale.resize(n);
    for (int k = 0; k < n; ++k) p.model.scale[k] = m.scale[p.local[k]];
  }
  if (m.quadratic()) solver::make_quadratic(p.model);
  return p;
}

}  // namespace hmps::distributed
