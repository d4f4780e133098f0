#include "lattice.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

namespace hmps::solver {

double estimate_box_sites(const std::vector<Box>& boxes, double l0) {
  double n = 0;
  for (const Box& b : boxes)
    n += ((b.hi - b.lo).cwiseMax(0.0) / l0 + Eigen::Vector3d::Constant(1)).prod();
  return n;
}

double physical_memory() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), size = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && size > 0 ? double(pages) * double(size) : 0.0;
}

double default_particle_limit(double bytes_per_particle) {
  const double memory = physical_memory();
  return memory > 0 ? std::min(kDefaultMaxParticles, memory / bytes_per_particle)
                    : kDefaultMaxParticles;
}

Eigen::Matrix3Xd fill_boxes(const std::vector<Box>& boxes, double l0) {
  std::vector<std::array<long, 3>> keys;
  for (const Box& b : boxes) {
    // index range of cell centres strictly inside (with a tiny tolerance against round-off)
    std::array<long, 3> k0{}, k1{};
    for (int a = 0; a < 3; ++a) {
      const double eps = 1e-9;
      k0[a] = static_cast<long>(std::ceil(b.lo[a] / l0 - 0.5 + eps));
      k1[a] = static_cast<long>(std::floor(b.hi[a] / l0 - 0.5 - eps));
    }
    for (long i = k0[0]; i <= k1[0]; ++i)
      for (long j = k0[1]; j <= k1[1]; ++j)
        for (long k = k0[2]; k <= k1[2]; ++k) keys.push_back({i, j, k});
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  Eigen::Matrix3Xd x(3, static_cast<Eigen::Index>(keys.size()));
  for (size_t p = 0; p < keys.size(); ++p)
    for (int a = 0; a < 3; ++a) x(a, static_cast<Eigen::Index>(p)) = (keys[p][a] + 0.5) * l0;
  return x;
}

WeightedFill fill_boxes_weighted(const std::vector<Box>& boxes, double l0) {
  const double eps = 1e-9;  // relative to l0: a centre within eps l0 of a face lies on it
  // (site, box) for every site inside or on the boundary of a box; the boxes that hold no site
  // (thinner than l0 between two planes of centres) apart
  std::vector<std::pair<std::array<long, 3>, int>> entries;
  std::vector<int> siteless;
  for (int bi = 0; bi < static_cast<int>(boxes.size()); ++bi) {
    const Box& b = boxes[bi];
    std::array<long, 3> k0{}, k1{};
    for (int a = 0; a < 3; ++a) {
      k0[a] = static_cast<long>(std::ceil(b.lo[a] / l0 - 0.5 - eps));
      k1[a] = static_cast<long>(std::floor(b.hi[a] / l0 - 0.5 + eps));
    }
    if (k0[0] > k1[0] || k0[1] > k1[1] || k0[2] > k1[2]) siteless.push_back(bi);
    for (long i = k0[0]; i <= k1[0]; ++i)
      for (long j = k0[1]; j <= k1[1]; ++j)
        for (long k = k0[2]; k <= k1[2]; ++k) entries.push_back({{i, j, k}, bi});
  }
  std::sort(entries.begin(), entries.end());
  std::vector<std::array<long, 3>> keys;  // the sites, each once, sorted
  std::vector<size_t> first;              // each site's first entry
  for (size_t e = 0; e < entries.size(); ++e)
    if (keys.empty() || entries[e].first != keys.back())
      keys.push_back(entries[e].first), first.push_back(e);
  first.push_back(entries.size());
  auto has = [&](std::array<long, 3> k) { return std::binary_search(keys.begin(), keys.end(), k); };
  // each site-less box to the sites within l0 of it (only those can it take a ray on from), so
  // that a site searches only the site-less boxes next to it: (site, box), sorted
  std::vector<std::pair<size_t, int>> attached;
  for (int bi : siteless) {
    const Box& b = boxes[bi];
    std::array<long, 3> k0{}, k1{};
    for (int a = 0; a < 3; ++a) {
      k0[a] = static_cast<long>(std::floor((b.lo[a] - l0) / l0 - 0.5));
      k1[a] = static_cast<long>(std::ceil((b.hi[a] + l0) / l0 - 0.5));
    }
    for (long i = k0[0]; i <= k1[0]; ++i)
      for (long j = k0[1]; j <= k1[1]; ++j)
        for (long k = k0[2]; k <= k1[2]; ++k) {
          const auto it = std::lower_bound(keys.begin(), keys.end(), std::array<long, 3>{i, j, k});
          if (it != keys.end() && *it == std::array<long, 3>{i, j, k})
            attached.push_back({static_cast<size_t>(it - keys.begin()), bi});
        }
  }
  std::sort(attached.begin(), attached.end());
  // along the ray from centre c of site s in direction side · e_a: how far the union of the
  // boxes reaches, at most l0, chained end to end. A box that takes the ray on from c holds c
  // or holds no site at all (one that reached the next centre would make it a site) and lies
  // within l0 of c, so only those are searched
  std::vector<int> near;
  auto reach = [&](size_t s, const Eigen::Vector3d& c, int a, int side) {
    near.clear();
    for (size_t e = first[s]; e < first[s + 1]; ++e) near.push_back(entries[e].second);
    for (auto it = std::lower_bound(attached.begin(), attached.end(), std::make_pair(s, -1));
         it != attached.end() && it->first == s; ++it)
      near.push_back(it->second);
    double r = 0;
    for (bool grew = true; grew && r < l0;) {
      grew = false;
      for (int bi : near) {
        const Box& b = boxes[bi];
        bool across = true;
        for (int t = 0; t < 3; ++t)
          if (t != a) across = across && c[t] >= b.lo[t] - eps * l0 && c[t] <= b.hi[t] + eps * l0;
        if (!across) continue;
        const double from = side > 0 ? b.lo[a] - c[a] : c[a] - b.hi[a];
        const double to = side > 0 ? b.hi[a] - c[a] : c[a] - b.lo[a];
        if (from <= r + eps * l0 && to > r + eps * l0) r = std::min(to, l0), grew = true;
      }
    }
    return r < eps * l0 ? 0.0 : r;
  };
  WeightedFill f;
  std::vector<double> reaches;
  std::vector<std::array<long, 3>> kept;
  for (size_t s = 0; s < keys.size(); ++s) {
    const std::array<long, 3>& k = keys[s];
    const Eigen::Vector3d c =
        (Eigen::Vector3d(double(k[0]), double(k[1]), double(k[2])).array() + 0.5).matrix() * l0;
    double w = 1, rr[6];
    for (int a = 0; a < 3; ++a)
      for (int side = 0; side < 2; ++side) {
        std::array<long, 3> nb = k;
        nb[a] += side ? 1 : -1;
        double r = has(nb) ? 0.5 * l0 : std::min(reach(s, c, a, side ? 1 : -1), l0);
        if (std::abs(r - 0.5 * l0) < eps * l0) r = 0.5 * l0;  // a voxel-aligned face
        rr[2 * a + side] = r;
      }
    for (int a = 0; a < 3; ++a) w *= (rr[2 * a] + rr[2 * a + 1]) / l0;
    if (!(w > eps)) continue;
    kept.push_back(k);
    f.weight.push_back(w);
    if (w != 1) ++f.weighted;
    reaches.insert(reaches.end(), rr, rr + 6);
  }
  const Eigen::Index n = static_cast<Eigen::Index>(kept.size());
  f.X.resize(3, n);
  for (Eigen::Index p = 0; p < n; ++p)
    for (int a = 0; a < 3; ++a) f.X(a, p) = (kept[p][a] + 0.5) * l0;
  f.reach = Eigen::Map<const Eigen::Matrix<double, 6, Eigen::Dynamic>>(reaches.data(), 6, n);
  return f;
}

}  // namespace hmps::solver
