#pragma once
/// \file report.html: one self-contained page per form-finding run (no network when opened):
/// the form in 3-D (three.js from Debian's libjs-three, inlined at build time) coloured by von
/// Mises, the supported and loaded particles as glyphs, the history plot, the load cases with
/// their compliances and re-analyses, the buckling factor, the mesh checks and the time split.

#include <Eigen/Core>
#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace hmps::formfinding {

/// What the page shows (lengths in the domain's unit).
struct HtmlReport {
  nlohmann::json summary;                     ///< summary.json as written
  std::vector<Eigen::Vector3d> vertices;      ///< form.stl's vertices
  std::vector<std::array<int, 3>> triangles;  ///< form.stl's triangles
  std::vector<double> von_mises;              ///< per vertex [Pa] (empty: uncoloured)
  Eigen::Matrix3Xd supported;                 ///< centres of supported particles
  /// Per load case: its name, loaded particle centres and total force [N].
  struct Load {
    std::string name;
    Eigen::Matrix3Xd points;
    Eigen::Vector3d force = Eigen::Vector3d::Zero();
  };
  std::vector<Load> loads;
  std::string history_svg;  ///< history.svg's text
  /// Shaded pictures: (view name, PNG bytes), inlined into the page.
  std::vector<std::pair<std::string, std::string>> pictures;
};

/// Whether three.js was found at build time (else the page shows the shaded PNGs instead).
bool report_has_3d();

/// The page's HTML.
std::string report_html(const HtmlReport& report);

}  // namespace hmps::formfinding
