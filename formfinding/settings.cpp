#include "settings.hpp"

#include <cmath>

#include "io/case_format.hpp"
#include "io/json.hpp"

namespace hmps::formfinding {

using io::InputError;
using io::ObjectReader;
using nlohmann::json;

int auto_refinement(double l0, double filter_radius) {
  return static_cast<int>(std::ceil(2 * l0 / filter_radius - 1e-9));
}

Settings read_settings(const io::Domain& d) {
  Settings st;
  if (!d.form_finding.is_null()) {
    const json* fj = &d.form_finding;
    ObjectReader r(*fj, "/form_finding");
    st.min_member_size = r.number("min_member_size", 0.0) * d.unit_scale;
    if (st.min_member_size < 0) throw InputError("/form_finding/min_member_size", "must be >= 0");
    if (const json* ko = r.get("keep_out")) {
      if (!ko->is_array()) throw InputError("/form_finding/keep_out", "expected an array");
      for (size_t k = 0; k < ko->size(); ++k) {
        const std::string p = "/form_finding/keep_out/" + std::to_string(k);
        io::SelectBox b = io::read_select_box((*ko)[k], p, d.unit_scale, d.bodies);
        if (b.kind != io::SelectBox::Kind::box) throw InputError(p, "keep-out regions are boxes");
        st.keep_out.push_back(b);
      }
    }
    Settings& ff = st;
    auto fraction = [&](const char* key, double fallback, bool open_low) {
      const double v = r.number(key, fallback);
      if (!(open_low ? v > 0 : v >= 0) || !(v <= 1))
        throw InputError(r.at(key), open_low ? "must lie in (0, 1]" : "must lie in [0, 1]");
      return v;
    };
    ff.target_volume_fraction = fraction("target_volume_fraction", ff.target_volume_fraction, true);
    ff.evolution_rate = fraction("evolution_rate", ff.evolution_rate, true);
    ff.max_addition_ratio = fraction("max_addition_ratio", ff.max_addition_ratio, false);
    ff.filter_radius = r.number("filter_radius", 0.0) * d.unit_scale;
    if (ff.filter_radius < 0) throw InputError("/form_finding/filter_radius", "must be >= 0");
    if (ff.filter_radius == 0) ff.filter_radius = 3 * d.l0;
    if (ff.filter_radius < d.l0)
      throw InputError("/form_finding/filter_radius", "must be at least l0 (3 l0 is the default)");
    if (const json* h = r.get("history_average")) {
      if (!h->is_boolean())
        throw InputError("/form_finding/history_average", "expected true or false");
      ff.history_average = h->get<bool>();
    }
    ff.convergence_tolerance = r.number("convergence_tolerance", ff.convergence_tolerance);
    if (!(ff.convergence_tolerance > 0))
      throw InputError("/form_finding/convergence_tolerance", "must be > 0");
    ff.max_iterations = static_cast<int>(r.integer("max_iterations", ff.max_iterations));
    if (ff.max_iterations < 1) throw InputError("/form_finding/max_iterations", "must be >= 1");
    ff.inner_tolerance = r.number("inner_tolerance", ff.inner_tolerance);
    if (!(ff.inner_tolerance > 0 && ff.inner_tolerance < 1))
      throw InputError("/form_finding/inner_tolerance", "must lie in (0, 1)");
    ff.decision_tolerance = r.number("decision_tolerance", ff.decision_tolerance);
    if (!(ff.decision_tolerance >= 0 && ff.decision_tolerance < 1))
      throw InputError("/form_finding/decision_tolerance", "must lie in [0, 1) (0: no check)");
    const std::string an = r.string("analysis", "auto", {"auto", "linear", "nonlinear"});
    ff.analysis = an == "linear"      ? InnerAnalysis::linear
                  : an == "nonlinear" ? InnerAnalysis::nonlinear
                                      : InnerAnalysis::automatic;
    ff.nonlinearity_tolerance = r.number("nonlinearity_tolerance", ff.nonlinearity_tolerance);
    if (!(ff.nonlinearity_tolerance > 0))
      throw InputError("/form_finding/nonlinearity_tolerance", "must be > 0");
    ff.nonlinearity_interval =
        static_cast<int>(r.integer("nonlinearity_interval", ff.nonlinearity_interval));
    if (ff.nonlinearity_interval < 1)
      throw InputError("/form_finding/nonlinearity_interval", "must be >= 1");
    ff.min_moment_ratio = r.number("min_moment_ratio", ff.min_moment_ratio);
    if (!(ff.min_moment_ratio >= 0 && ff.min_moment_ratio < 1))
      throw InputError("/form_finding/min_moment_ratio", "must lie in [0, 1)");
    ff.frame_interval = static_cast<int>(r.integer("frame_interval", ff.frame_interval));
    ff.smooth_surface = r.string("surface", "smooth", {"smooth", "staircase"}) == "smooth";
    const std::string bk = r.string("buckling", "off", {"off", "report", "avoid"});
    ff.buckling = bk == "off" ? 0 : bk == "report" ? 1 : 2;
    ff.buckling_interval = static_cast<int>(r.integer("buckling_interval", ff.buckling_interval));
    if (ff.buckling_interval < 1)
      throw InputError("/form_finding/buckling_interval", "must be >= 1");
    ff.buckling_weight = r.number("buckling_weight", ff.buckling_weight);
    if (!(ff.buckling_weight >= 0))
      throw InputError("/form_finding/buckling_weight", "must be >= 0");
    ff.removal_energy = r.string("sensitivity", "removal_energy",
                                 {"removal_energy", "strain_energy"}) == "removal_energy";
    if (const json* fs = r.get("freeze_supports")) {
      if (!fs->is_boolean())
        throw InputError("/form_finding/freeze_supports", "expected true or false");
      ff.freeze_supports = fs->get<bool>();
    }
    ff.analysis_refinement = static_cast<int>(r.integer("analysis_refinement", 0));
    if (ff.analysis_refinement < 0 || ff.analysis_refinement > 4)
      throw InputError("/form_finding/analysis_refinement",
                       "must be 1, 2, 3 or 4 (0: chosen from the filter radius)");
    ff.analysis_refinement_auto = ff.analysis_refinement == 0;
    io::parse_inner_model(r, ff.fit, ff.stabilisation);
    r.finish();
  }
  if (st.filter_radius == 0) st.filter_radius = 3 * d.l0;
  if (st.analysis_refinement_auto) st.analysis_refinement = auto_refinement(d.l0, st.filter_radius);
  return st;
}

}  // namespace hmps::formfinding
