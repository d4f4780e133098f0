#pragma once
/// \file Design domains generated in code: the benchmark problems that benches and tests share.

#include <nlohmann/json.hpp>

namespace hmps::io {

/// The 2 × 1 × 1 m steel cantilever of the SIMP benchmark (TopOpt_in_PETSc's set-up) as a
/// design-domain document at nx × nx/2 × nx/2 particles (l0 = 2 / nx m): E = 210 GPa, ν = 0.3,
/// ρ = 7,850 kg/m³; clamped on the particle layer at x = 0 (support "wall"), a line load of
/// 1 MN in −z on the particles of the edge x = 2 m, z = 0 (load case "edge"); `form_finding`
/// is the document's form_finding object as given.
nlohmann::json cantilever_domain(int nx, const nlohmann::json& form_finding);

}  // namespace hmps::io
