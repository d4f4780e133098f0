#pragma once
/// \file The verification studies behind `hmps verify`: the thesis's cases against theory, the
/// elastica, the figure-5 beams, linearised buckling, natural frequencies, the stabilisation
/// and the sensitivity studies. Each prints a markdown table on stdout and returns an exit code
/// (0 success, 1 a run failed, 2 bad input).

#include <nlohmann/json.hpp>
#include <string>

namespace hmps::studies {

/// `hmps verify [--full] [--json FILE] [--out DIR]`.
struct VerifyOptions {
  bool full = false;
  std::string only;            ///< run only the cases whose file name contains this
  bool no_sweep = false;       ///< skip the viscosity sweep
  std::string strategy;        ///< override the cases' strategy (e.g. "newton")
  std::string model = "both";  ///< "seed", "stabilised" or "both"
  /// "linear", or "quadratic": the stabilised model and the beams with the quadratic fit
  /// (Fit::quadratic at its default c) instead
  std::string fit = "linear";
  bool stabilisation_study = false;  ///< run the stabilisation-coefficient study instead
  bool sensitivity_study = false;    ///< run the form finder's sensitivity study instead
  bool no_elastica = false;          ///< skip the elastica rows
  bool no_beams = false;             ///< skip the figure 5 beams
  bool no_buckling = false;          ///< skip the linearised buckling rows
  bool modes = false;                ///< run the natural-frequency study instead
  bool thin_members = false;         ///< run the thin-member study (against CalculiX) instead
  bool suite = false;                ///< run the stated reference suite (stored FE) instead
  bool coarse = false;               ///< with suite: only 5 and 10 particles across
  std::string json_file;
  std::string out_dir = "results/verify";
  std::string cases_dir = HMPS_CASES_DIR;
  int threads = 0;
};
int run_verify(const VerifyOptions& args);
/// The elastica rows of hmps verify: a markdown table and JSON rows; false when a run failed.
bool verify_elastica(const VerifyOptions& args, std::string& markdown, nlohmann::json& rows);
/// The thesis's figure 5 beams in hmps verify (CSV, SVG, VTU, PNG per beam); false on a failure.
bool verify_beams(const VerifyOptions& args, std::string& markdown, nlohmann::json& rows);
/// The linearised buckling rows of hmps verify (columns, portal frame); false on a failure.
bool verify_buckling(const VerifyOptions& args, std::string& markdown, nlohmann::json& rows);
/// `hmps verify --modes`: lowest natural frequencies, seed against stabilised model.
int run_modes_study(const VerifyOptions& args);
/// `hmps verify --stabilisation-study`: cantilever tip deflection against the penalty coefficient.
int run_stabilisation_study(const VerifyOptions& args);
/// `hmps verify --thin-members`: members 2–6 particles thick against FE of the same voxels.
int run_thin_member_study(const VerifyOptions& args);
/// `hmps verify --suite [--coarse]`: the reference suite as stated (face clamps, face loads) at
/// 5, 10 and 20 particles across, both fits, against the stored FE of the stated problem.
int run_stated_suite(const VerifyOptions& args);
/// The suite's case `name` ("l_bracket", "plate_hole", "torsion_bar", "deep_beam",
/// "slender_beam") at `across` particles across its thinnest dimension, as analysis-case JSON.
nlohmann::json stated_suite_case(const std::string& name, int across, bool quadratic);
/// `hmps verify --sensitivity-study`: the form finder's sensitivities against re-solves.
int run_sensitivity_study(const VerifyOptions& args);

}  // namespace hmps::studies
