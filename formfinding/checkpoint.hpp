#pragma once
/// \file The loop state of a form-finding run, saved after every iteration (binary, exact).

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "formfind.hpp"

namespace hmps::formfinding {

/// Everything the loop needs to continue exactly where it stopped.
struct Checkpoint {
  std::string domain_file;               ///< absolute path of the domain JSON
  int sites = 0;                         ///< number of sites (checked on resume)
  double l0 = 0;                         ///< spacing [m] (checked on resume)
  int next_iteration = 0;                ///< the iteration to run next
  bool done = false;                     ///< the loop has finished (status below)
  int status = 0;                        ///< Status when done
  std::string message;                   ///< final message when done
  bool linear = true;                    ///< the inner analysis is linear
  long target = 0;                       ///< current target of solid design sites
  double solid_objective = 0;            ///< objective of the full domain [J]
  std::vector<std::uint8_t> solid;       ///< solid mask
  std::vector<std::uint8_t> pinned;      ///< sites the update may not remove
  std::vector<std::uint8_t> warm_valid;  ///< sites whose warm-start displacement is valid
  Eigen::VectorXd alpha_prev;            ///< previous averaged sensitivity (empty: none)
  Eigen::VectorXd buckling_indicator;    ///< the last buckling pass's indicator (empty: none)
  std::vector<Eigen::Matrix3Xd> warm;    ///< per load case, warm-start displacements [m]
  std::vector<IterationRecord> history;
  std::vector<int> frames;  ///< iterations with a ParaView frame
};

/// Writes the checkpoint atomically.
void save_checkpoint(const std::filesystem::path& file, const Checkpoint& c);

/// Reads a checkpoint; throws solver::InputError (path "checkpoint") when it is missing or
/// malformed.
Checkpoint load_checkpoint(const std::filesystem::path& file);

}  // namespace hmps::formfinding
