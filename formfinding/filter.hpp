#pragma once
/// \file The sensitivity filter of the form finder: a distance-weighted mean over a ball of the
/// filter radius (mesh-independent smoothing), and symmetrisation over the mirror orbits.

#include <Eigen/Core>

#include "sites.hpp"

namespace hmps::formfinding {

/// How build_filter holds the neighbourhoods.
enum class FilterLayout {
  automatic,  ///< the grid, unless it would exceed 16 cells per site beyond 2²² cells
  grid,       ///< the stencil and the grid of site indices
  stored      ///< a list per site (CSR)
};

/// Fills sites.filter: the sites within `radius` [m] of each site (0 < distance < radius, and
/// the site itself) with the weights radius − distance [m], as the lattice offsets of that ball
/// and a grid that finds the site at each offset, or stored per site (`layout`); and per site
/// the sum of its weights, filter_weight_sum [m]. Reads n, l0, ijk and x.
void build_filter(Sites& sites, double radius, FilterLayout layout = FilterLayout::automatic);

/// Calls f(j, w) for every site j in site i's filter neighbourhood (i itself included), in
/// ascending j, with its weight w [m].
template <class F>
inline void for_each_filter_neighbour(const Sites& s, int i, F&& f) {
  const FilterNeighbourhood& fn = s.filter;
  if (fn.cell_site.empty()) {
    for (int e = fn.offset[i]; e < fn.offset[i + 1]; ++e) f(fn.index[e], fn.entry_weight[e]);
    return;
  }
  const int* cell = fn.cell_site.data() + fn.cell(s.ijk[i]);
  const std::int64_t* step = fn.step.data();
  const double* w = fn.weight.data();
  const int m = static_cast<int>(fn.step.size());
  for (int o = 0; o < m; ++o) {
    const int j = cell[step[o]];
    if (j >= 0) f(j, w[o]);
  }
}

/// Filtered sensitivity: out_k = Σ_j w_kj a_j / Σ_j w_kj over the filter neighbourhood, with
/// a_j = 0 on void sites (a mesh-independent smoothing; it also spreads sensitivity to void
/// sites next to the surface, which makes additions possible).
Eigen::VectorXd filter_sensitivity(const Sites& sites, const Eigen::VectorXd& a);

/// The transpose of that filter (without the void-site rule): out_j = Σ_i (w_ij / W_i) d_i with
/// W_i = Σ_k w_ik, the chain rule of a per-site derivative d through the density filter (the
/// weights are symmetric, so j's neighbourhood holds every i whose mean includes j).
Eigen::VectorXd filter_transpose(const Sites& sites, const Eigen::VectorXd& d);

/// Replaces each value by the mean over its mirror orbit (exact symmetry of the update).
void symmetrize(const Sites& sites, Eigen::VectorXd& a);

}  // namespace hmps::formfinding
