#pragma once
/// \file Running one benchmark case in a child process of its own, so that its peak memory is
/// its own and not the largest of every case the bench has run.

#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace hmps::bench {

/// What a case run in a child process returned.
struct ChildRun {
  nlohmann::json out;    ///< the case's result (null when the child failed)
  long peak_rss_kb = 0;  ///< the child's peak resident set size (ru_maxrss) [kB]
  std::string error;     ///< why there is no result: the case's exception or the child's death
};

/// Runs `body` in a forked child and returns its JSON through a pipe, with the child's peak RSS.
/// An exception in `body` comes back as `error`. Call it before this process has started
/// OpenMP threads (the runtime's thread pool does not survive a fork).
ChildRun run_in_child(const std::function<nlohmann::json()>& body);

}  // namespace hmps::bench
