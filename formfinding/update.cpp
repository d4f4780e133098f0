#include "update.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "solver/neighbors.hpp"

namespace hmps::formfinding {

long solid_design(const Sites& s, const std::vector<std::uint8_t>& solid) {
  long c = 0;
  for (int i = 0; i < s.n; ++i) c += s.role[i] == 0 && solid[i];
  return c;
}

namespace {

// movable orbits (by representative) with their sizes
struct Orbit {
  int rep;
  int size;
};

std::vector<Orbit> movable_orbits(const Sites& s, const std::vector<std::uint8_t>& pinned) {
  std::vector<int> size(s.n, 0);
  for (int i = 0; i < s.n; ++i)
    if (s.role[i] == 0 && !pinned[i]) ++size[s.orbit[i]];
  std::vector<Orbit> out;
  for (int i = 0; i < s.n; ++i)
    if (size[i] > 0) out.push_back({i, size[i]});
  return out;
}

// orders orbit indices by the sensitivity of their representatives, best first (ties by index)
void sort_best_first(const std::vector<Orbit>& orbits, const Eigen::VectorXd& alpha,
                     std::vector<int>& cand) {
  std::sort(cand.begin(), cand.end(), [&](int a, int b) {
    const double va = alpha[orbits[a].rep], vb = alpha[orbits[b].rep];
    return va != vb ? va > vb : orbits[a].rep < orbits[b].rep;
  });
}

// sets every member of each orbit to the representative's value
void apply_orbits(const Sites& s, const std::vector<std::uint8_t>& pinned,
                  std::vector<std::uint8_t>& solid) {
  for (int i = 0; i < s.n; ++i)
    if (!pinned[i]) solid[i] = solid[s.orbit[i]];
}

// removes whole orbits: a site marked for removal takes its orbit with it
void remove_marked(const Sites& s, const std::vector<std::uint8_t>& mark,
                   const std::vector<std::uint8_t>& pinned, std::vector<std::uint8_t>& solid) {
  std::vector<std::uint8_t> orbit_marked(s.n, 0);
  for (int i = 0; i < s.n; ++i)
    if (mark[i]) orbit_marked[s.orbit[i]] = 1;
  for (int i = 0; i < s.n; ++i)
    if (!pinned[i] && orbit_marked[s.orbit[i]]) solid[i] = 0;
}

// the solid sites face-connected to a supported solid site
std::vector<std::uint8_t> attached(const Sites& s, const std::vector<std::uint8_t>& solid) {
  std::vector<std::uint8_t> reached(s.n, 0);
  std::vector<int> queue;
  for (int i = 0; i < s.n; ++i)
    if (solid[i] && s.fixed[i]) reached[i] = 1, queue.push_back(i);
  for (size_t q = 0; q < queue.size(); ++q)
    for (int j : s.face[queue[q]])
      if (j >= 0 && solid[j] && !reached[j]) reached[j] = 1, queue.push_back(j);
  return reached;
}

// puts back the shortest face path of `previous` sites from the attached part (`reached`, as
// attached() gives it for `solid`) to a cut-off
// pinned site, with the sites within re of the path solid in `previous`, whole orbits; returns the
// sites made solid (0: no path)
long reconnect_one(const Sites& s, const std::vector<std::uint8_t>& previous,
                   const std::vector<std::uint8_t>& pinned,
                   const std::vector<std::uint8_t>& reached, std::vector<std::uint8_t>& solid) {
  // the cut-off components that hold a pinned site are the targets
  std::vector<int> comp(s.n, -1);
  std::vector<std::uint8_t> target_comp;
  for (int i = 0; i < s.n; ++i) {
    if (!solid[i] || reached[i] || comp[i] >= 0) continue;
    const int c = static_cast<int>(target_comp.size());
    bool has_pinned = false;
    std::vector<int> queue{i};
    comp[i] = c;
    for (size_t q = 0; q < queue.size(); ++q) {
      has_pinned |= pinned[queue[q]] != 0;
      for (int j : s.face[queue[q]])
        if (j >= 0 && solid[j] && !reached[j] && comp[j] < 0) comp[j] = c, queue.push_back(j);
    }
    target_comp.push_back(has_pinned);
  }
  // breadth-first from the attached part through the sites of the analysed form
  std::vector<int> parent(s.n, -2), queue;
  for (int i = 0; i < s.n; ++i)
    if (reached[i]) parent[i] = -1, queue.push_back(i);
  int hit = -1;
  for (size_t q = 0; q < queue.size() && hit < 0; ++q)
    for (int j : s.face[queue[q]]) {
      if (j < 0 || parent[j] != -2) continue;
      if (solid[j] && comp[j] >= 0 && target_comp[comp[j]]) {
        parent[j] = queue[q], hit = j;
        break;
      }
      if (previous[j] || solid[j]) parent[j] = queue[q], queue.push_back(j);  // other islands too
    }
  if (hit < 0) return 0;
  std::vector<std::uint8_t> orbit_mark(s.n, 0);
  for (int i = parent[hit]; i >= 0 && !reached[i]; i = parent[i]) {
    orbit_mark[s.orbit[i]] = 1;
    for (int e = s.near_offset[i]; e < s.near_offset[i + 1]; ++e)
      if (previous[s.near_index[e]]) orbit_mark[s.orbit[s.near_index[e]]] = 1;
  }
  long put = 0;
  for (int i = 0; i < s.n; ++i)
    if (orbit_mark[s.orbit[i]] && !solid[i] && s.role[i] == 0) solid[i] = 1, ++put;
  return put;
}

}  // namespace

UpdateCounts beso_update(const Sites& s, const Eigen::VectorXd& alpha, const UpdateOptions& o,
                         const std::vector<std::uint8_t>& pinned,
                         std::vector<std::uint8_t>& solid) {
  const std::vector<Orbit> orbits = movable_orbits(s, pinned);
  long frozen_design = 0;
  for (int i = 0; i < s.n; ++i) frozen_design += s.role[i] == 0 && pinned[i];
  const long want = std::max(0L, o.target_design - frozen_design);
  const long cap = static_cast<long>(std::floor(o.max_addition_ratio * double(s.design_sites)));

  // candidates: solid orbits and addable void orbits, best first (ties by index)
  std::vector<int> cand;
  for (int k = 0; k < static_cast<int>(orbits.size()); ++k) {
    const int r = orbits[k].rep;
    if (solid[r] || !s.no_add[r]) cand.push_back(k);
  }
  sort_best_first(orbits, alpha, cand);
  std::vector<std::uint8_t> pick(orbits.size(), 0);
  long count = 0, added = 0;
  for (int k : cand) {
    if (count >= want) break;
    pick[k] = 1;
    count += orbits[k].size;
    if (!solid[orbits[k].rep]) added += orbits[k].size;
  }
  if (added > cap) {
    // too many additions: the best `cap` void sites, then the best solid ones up to the target
    std::fill(pick.begin(), pick.end(), 0);
    count = added = 0;
    for (int k : cand)
      if (!solid[orbits[k].rep] && added + orbits[k].size <= cap) {
        pick[k] = 1;
        added += orbits[k].size;
      }
    count = added;
    for (int k : cand) {
      if (count >= want) break;
      if (solid[orbits[k].rep]) {
        pick[k] = 1;
        count += orbits[k].size;
      }
    }
  }
  UpdateCounts uc;
  for (size_t k = 0; k < orbits.size(); ++k) {
    const int r = orbits[k].rep;
    if (solid[r] && !pick[k]) uc.removed += orbits[k].size;
    if (!solid[r] && pick[k]) uc.added += orbits[k].size;
    solid[r] = pick[k];
  }
  apply_orbits(s, pinned, solid);
  return uc;
}

CleanupCounts cleanup(const Sites& s, const CleanupOptions& o, std::vector<std::uint8_t>& pinned,
                      std::vector<std::uint8_t>& solid, const std::vector<std::uint8_t>* previous) {
  CleanupCounts cc;
  // member size: opening (erosion then dilation) by a ball of radius ½ min_member_size; sites
  // outside the domain count as void
  if (o.min_member_size > 0) {
    const double rad = 0.5 * o.min_member_size;
    const solver::NeighborLists nl = solver::find_neighbors(s.x, rad * (1 + 1e-9));
    const long reach = static_cast<long>(std::floor(rad / s.l0 + 1e-9));
    // a site's ball is complete when it has every lattice offset within rad
    long ball = 0;
    for (long a = -reach; a <= reach; ++a)
      for (long b = -reach; b <= reach; ++b)
        for (long c = -reach; c <= reach; ++c)
          if (a * a + b * b + c * c > 0 &&
              double(a * a + b * b + c * c) <= std::pow(rad / s.l0, 2) * (1 + 1e-9))
            ++ball;
    std::vector<std::uint8_t> core(s.n, 0), keep(s.n, 0);
    for (int i = 0; i < s.n; ++i) {
      if (!solid[i]) continue;
      long inside = 0;
      bool all = true;
      for (int e = nl.offset[i]; e < nl.offset[i + 1] && all; ++e) {
        all = solid[nl.index[e]] != 0;
        ++inside;
      }
      core[i] = all && inside == ball;
    }
    for (int i = 0; i < s.n; ++i) {
      if (!core[i]) continue;
      keep[i] = 1;
      for (int e = nl.offset[i]; e < nl.offset[i + 1]; ++e) keep[nl.index[e]] = 1;
    }
    std::vector<std::uint8_t> mark(s.n, 0);
    for (int i = 0; i < s.n; ++i)
      if (solid[i] && !keep[i] && !pinned[i] && !s.fixed[i]) mark[i] = 1;  // supports: the rest
    const long before = std::accumulate(solid.begin(), solid.end(), 0L);
    remove_marked(s, mark, pinned, solid);
    cc.thin = before - std::accumulate(solid.begin(), solid.end(), 0L);
  }
  auto remove_unpinned = [&](std::vector<std::uint8_t>& mark) {
    for (int i = 0; i < s.n; ++i)
      if (pinned[s.orbit[i]] || pinned[i]) mark[i] = 0;
    const long before = std::accumulate(solid.begin(), solid.end(), 0L);
    remove_marked(s, mark, pinned, solid);
    // an orbit member may be pinned while another is not: keep pinned sites solid
    for (int i = 0; i < s.n; ++i)
      if (pinned[i]) solid[i] = 1;
    return before - std::accumulate(solid.begin(), solid.end(), 0L);
  };
  // a site's moment ratio depends only on the solid set of its neighbourhood: after the first
  // sweep, only sites that changed, have a changed neighbour or were below the ratio at the
  // last sweep are evaluated again (the same marks as evaluating every site)
  std::vector<std::uint8_t> swept, low;  // the solid set and the marks of the last sweep
  std::vector<std::uint8_t> changed_site(s.n, 0);
  for (int pass = 0; pass < 100; ++pass) {
    long changed = 0;
    // a frozen or pinned site with a thin neighbourhood gets its design neighbours back
    for (int i = 0; i < s.n; ++i) {
      if (!pinned[i] || !solid[i] || moment_ratio(s, solid, i) >= o.min_moment_ratio) continue;
      for (int e = s.near_offset[i]; e < s.near_offset[i + 1]; ++e) {
        const int j = s.near_index[e];
        if (s.role[j] != 0) continue;
        if (pinned[j] && solid[j]) continue;
        for (int q = 0; q < s.n; ++q) {  // the whole orbit (rare: only on such restorations)
          if (s.orbit[q] != s.orbit[j]) continue;
          if (!solid[q]) solid[q] = 1, ++cc.restored, ++changed;
          pinned[q] = 1;
        }
      }
    }
    // singular or ill-conditioned moment matrices, peeled until none is left
    for (int sweep = 0; sweep < 100; ++sweep) {
      std::vector<std::uint8_t> mark(s.n, 0);
      long m = 0;
      const bool again = !swept.empty();
      if (again)
        for (int i = 0; i < s.n; ++i) changed_site[i] = solid[i] != swept[i];
      auto unchanged = [&](int i) {
        if (low[i] || changed_site[i]) return false;
        for (int e = s.near_offset[i]; e < s.near_offset[i + 1]; ++e)
          if (changed_site[s.near_index[e]]) return false;
        return true;
      };
      // every site's ratio from the same solid set: independent, so in parallel
#pragma omp parallel for schedule(static) reduction(+ : m)
      for (int i = 0; i < s.n; ++i)
        if (solid[i] && !pinned[i] && !(again && unchanged(i)) &&
            moment_ratio(s, solid, i) < o.min_moment_ratio)
          mark[i] = 1, ++m;
      swept = solid, low = mark;
      if (m == 0) break;
      const long gone = remove_unpinned(mark);
      cc.singular += gone;
      changed += gone;
      if (gone == 0) break;
    }
    // islands: sites not face-connected to a supported one; a cut-off pinned site first gets
    // the update's cut undone
    std::vector<std::uint8_t> reached = attached(s, solid);
    auto cut_off = [&] {
      for (int i = 0; i < s.n; ++i)
        if (solid[i] && !reached[i] && pinned[i]) return i;
      return -1;
    };
    for (int guard = 0; previous && cut_off() >= 0 && guard < 1000; ++guard) {
      const long put = reconnect_one(s, *previous, pinned, reached, solid);
      if (put == 0) break;
      cc.reconnected += put;
      changed += put;
      reached = attached(s, solid);
    }
    std::vector<std::uint8_t> mark(s.n, 0);
    for (int i = 0; i < s.n; ++i) {
      if (!solid[i] || reached[i]) continue;
      if (pinned[i]) {
        if (cc.problem.empty()) {
          std::ostringstream os;
          os << "the frozen (non-design or loaded) particle at (" << s.x(0, i) << ", " << s.x(1, i)
             << ", " << s.x(2, i)
             << ") m is no longer connected to a support; lower evolution_rate or enlarge"
                " filter_radius";
          cc.problem = os.str();
        }
        continue;
      }
      mark[i] = 1;
    }
    const long gone = remove_unpinned(mark);
    cc.islands += gone;
    changed += gone;
    if (changed == 0) break;
  }
  return cc;
}

void add_counts(CleanupCounts& into, const CleanupCounts& more) {
  into.thin += more.thin, into.singular += more.singular, into.islands += more.islands;
  into.restored += more.restored, into.reconnected += more.reconnected;
  if (into.problem.empty()) into.problem = more.problem;
}

long refill(const Sites& s, const Eigen::VectorXd& alpha, long target, const CleanupOptions& o,
            std::vector<std::uint8_t>& pinned, std::vector<std::uint8_t>& solid,
            std::vector<std::uint8_t>& refused, const std::vector<std::uint8_t>* previous,
            CleanupCounts& counts, int rounds) {
  long offered_total = 0;
  for (int round = 0; round < rounds; ++round) {
    long deficit = target - solid_design(s, solid);
    if (deficit <= 0) break;
    // the best void design orbits that may come back, best first (ties by index)
    const std::vector<Orbit> orbits = movable_orbits(s, pinned);
    std::vector<int> cand;
    for (int k = 0; k < static_cast<int>(orbits.size()); ++k) {
      const int r = orbits[k].rep;
      if (!solid[r] && !s.no_add[r] && !refused[r]) cand.push_back(k);
    }
    if (cand.empty()) break;
    sort_best_first(orbits, alpha, cand);
    const long had = std::accumulate(solid.begin(), solid.end(), 0L);
    for (int k : cand) {
      if (deficit <= 0) break;
      solid[orbits[k].rep] = 1;
      deficit -= orbits[k].size;
    }
    apply_orbits(s, pinned, solid);
    const std::vector<std::uint8_t> offered = solid;
    offered_total += std::accumulate(solid.begin(), solid.end(), 0L) - had;
    add_counts(counts, cleanup(s, o, pinned, solid, previous));
    for (int i = 0; i < s.n; ++i)
      if (offered[i] && !solid[i]) refused[s.orbit[i]] = 1, refused[i] = 1;
  }
  return offered_total;
}

}  // namespace hmps::formfinding
