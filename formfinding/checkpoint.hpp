#pragma once
/// \file The checkpoint: the loop state of a form-finding run, saved after every iteration
/// (binary, exact).

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "loop_state.hpp"

namespace hmps::formfinding {

/// Writes the loop state atomically.
void save_checkpoint(const std::filesystem::path& file, const LoopState& state);

/// Reads a checkpoint; throws io::InputError (path "checkpoint") when it is missing or
/// malformed.
LoopState load_checkpoint(const std::filesystem::path& file);

}  // namespace hmps::formfinding
