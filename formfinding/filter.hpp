#pragma once
/// \file The sensitivity filter of the form finder: a distance-weighted mean over a ball of the
/// filter radius (mesh-independent smoothing), and symmetrisation over the mirror orbits.

#include <Eigen/Core>

#include "sites.hpp"

namespace hmps::formfinding {

/// Fills sites.filter_offset, filter_index and filter_weight: per site, the sites within
/// `radius` [m] (itself included) with the weights radius − distance [m]; and per site their
/// sum, filter_weight_sum [m].
void build_filter(Sites& sites, double radius);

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
