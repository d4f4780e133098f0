#pragma once
/// \file What a finished form-finding run leaves for architects and engineers: the STL, an
/// analysis JSON of the form per load case, its re-analysis, and summary.json.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "formfind.hpp"
#include "geometry/stl.hpp"

namespace hmps::formfinding {

/// The analysis JSON (docs/analysis-format.md) of the final form under load case `c`: the
/// particles as lattice boxes (runs along z), the supports and the per-particle loads grouped by
/// equal force, strategy newton.
nlohmann::json form_analysis_json(const io::Domain& domain, const FormFindResult& result, int c);

/// Outcome of write_report.
struct ReportResult {
  bool ok = false;                 ///< the STL passed its checks and the re-analysis converged
  std::string message;             ///< what failed
  nlohmann::json summary;          ///< the summary.json written
  geometry::TriangleMesh surface;  ///< the checked surface, in the domain's units (form.stl's)
};

/// For a converged or iteration-limited run: writes form.stl (in the domain's units, only if the
/// mesh passes its checks), form_<case>.json per load case, re-analyses each of them with the
/// analysis solver (`hmps analyze`'s path) and writes summary.json last (atomically). For a
/// failed run only summary.json.
ReportResult write_report(const io::Domain& domain, const FormFindResult& result,
                          const std::filesystem::path& out_dir);

}  // namespace hmps::formfinding
