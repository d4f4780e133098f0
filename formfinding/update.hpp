#pragma once
/// \file One bidirectional (BESO) update of the solid set, and the rules that keep it analysable.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "sites.hpp"

namespace hmps::formfinding {

/// Settings of one update.
struct UpdateOptions {
  long target_design = 0;         ///< solid design sites wanted after the update
  double max_addition_ratio = 0;  ///< most sites added, as a fraction of the design sites [-]
};

/// What an update changed.
struct UpdateCounts {
  long removed = 0;  ///< solid → void by the sensitivity threshold
  long added = 0;    ///< void → solid by the sensitivity threshold
};

/// BESO threshold update: ranks the movable sites (design, not pinned; void sites in keep-out
/// boxes excluded) by sensitivity `alpha` (already filtered, averaged and symmetrised), whole
/// mirror orbits at a time, and makes the highest-ranked ones solid so that the solid design
/// count is target_design (to within an orbit). When that would add more than
/// max_addition_ratio × design sites, only the best void sites up to that cap are added and
/// the lowest solid ones are removed to meet the target.
UpdateCounts beso_update(const Sites& sites, const Eigen::VectorXd& alpha,
                         const UpdateOptions& options, const std::vector<std::uint8_t>& pinned,
                         std::vector<std::uint8_t>& solid);

/// Settings of the cleanup rules.
struct CleanupOptions {
  double min_moment_ratio = 0.1;  ///< λmin/λmax of A_i below which a design site is removed
  double min_member_size = 0;     ///< opening radius ½ this [m]; 0: no member-size rule
};

/// What the cleanup removed.
struct CleanupCounts {
  long thin = 0;         ///< thinner than min_member_size (morphological opening)
  long singular = 0;     ///< ill-conditioned or singular moment matrix
  long islands = 0;      ///< not face-connected to a supported site
  long restored = 0;     ///< design sites put back around a frozen site with a thin neighbourhood
  long reconnected = 0;  ///< removed sites put back to reconnect a frozen site to a support
  std::string problem;   ///< non-empty when frozen sites fail a rule (names the site)
};

/// Adds the counts of a later cleanup `more` to `into`; `into`'s problem is kept when it has one.
void add_counts(CleanupCounts& into, const CleanupCounts& more);

/// Removes design sites that the inner analysis cannot carry: members thinner than the minimum
/// size (opening by a ball), sites whose moment matrix is ill-conditioned (one-particle sheets
/// and strands), and islands not face-connected to a support, repeated until nothing changes;
/// whole mirror orbits at a time. Pinned sites (initially the frozen ones) are never removed;
/// when a pinned site's own neighbourhood becomes too thin, its design neighbours within re are
/// restored and pinned for the rest of the run (so the update cannot take them again). When a
/// pinned site fails the connectivity rule and `previous` (the solid set before the update) is
/// given, the update's cut is undone where it is narrowest: the shortest face path from the
/// supported part through sites solid in `previous` to the cut-off pinned site is made solid
/// again with the sites within re of it that were solid (whole orbits); without `previous`, or when
/// no such path exists, `problem` says which site is cut off.
CleanupCounts cleanup(const Sites& sites, const CleanupOptions& options,
                      std::vector<std::uint8_t>& pinned, std::vector<std::uint8_t>& solid,
                      const std::vector<std::uint8_t>* previous = nullptr);

/// Tops a form up to `target` solid design sites after a cleanup took it below: the best void
/// design sites by sensitivity `alpha` (whole mirror orbits; none in a keep-out box, none in
/// `refused`) are made solid until the target is met (to within an orbit), then the cleanup runs
/// again; the sites a cleanup removes join `refused`; at most `rounds` times. Returns the sites
/// made solid (those the cleanups took again are in `counts`, to which their counts are added).
long refill(const Sites& sites, const Eigen::VectorXd& alpha, long target,
            const CleanupOptions& options, std::vector<std::uint8_t>& pinned,
            std::vector<std::uint8_t>& solid, std::vector<std::uint8_t>& refused,
            const std::vector<std::uint8_t>* previous, CleanupCounts& counts, int rounds = 4);

/// Number of solid design sites.
long solid_design(const Sites& sites, const std::vector<std::uint8_t>& solid);

}  // namespace hmps::formfinding
