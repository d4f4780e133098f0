#include "case_format.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

namespace hmps::io {

using namespace hmps::solver;

using nlohmann::json;

namespace {

Region read_region(const json& v, const std::string& path) {
  ObjectReader r(v, path);
  Region out;
  const bool has_box = r.has("box"), has_point = r.has("point");
  if (has_box == has_point) throw InputError(path, "expected exactly one of \"box\" or \"point\"");
  if (has_box) {
    ObjectReader b(*r.get("box"), r.at("box"));
    out.kind = Region::Kind::box;
    out.box.lo = b.vector3("min");
    out.box.hi = b.vector3("max");
    b.finish();
    if ((out.box.hi.array() <= out.box.lo.array()).any())
      throw InputError(r.at("box"), "max must exceed min in every component");
  } else {
    out.kind = Region::Kind::point;
    out.point = r.vector3("point");
  }
  r.finish();
  return out;
}

void read_component(ProbeSpec& p, const std::string& s, const std::string& path) {
  auto axis = [](char c) { return c == 'x' ? 0 : c == 'y' ? 1 : c == 'z' ? 2 : -1; };
  if (p.quantity == ProbeSpec::Quantity::displacement) {
    if (s.size() != 1 || axis(s[0]) < 0)
      throw InputError(path, "expected \"x\", \"y\" or \"z\" for a displacement");
    p.row = axis(s[0]);
  } else {
    if (s.size() != 2 || axis(s[0]) < 0 || axis(s[1]) < 0)
      throw InputError(path, "expected a stress component such as \"xx\" or \"xy\"");
    p.row = axis(s[0]);
    p.col = axis(s[1]);
  }
}

}  // namespace

namespace {

// an optional "face" ("+x" ... "-z") of a constraint or load: its axis and side
void read_face(ObjectReader& r, int& axis, int& side) {
  if (!r.has("face")) return;
  const std::string f = r.string("face", "", {"+x", "-x", "+y", "-y", "+z", "-z"});
  side = f[0] == '+' ? 1 : -1;
  axis = f[1] - 'x';
}

}  // namespace

std::uint8_t parse_fix(const json& v, const std::string& path) {
  if (!v.is_array() || v.empty())
    throw InputError(path, "expected an array of \"x\", \"y\", \"z\"");
  std::uint8_t bits = 0;
  for (size_t k = 0; k < v.size(); ++k) {
    const std::string p = path + "/" + std::to_string(k);
    if (!v[k].is_string()) throw InputError(p, "expected \"x\", \"y\" or \"z\"");
    const std::string s = v[k].get<std::string>();
    const std::uint8_t bit = s == "x" ? kFixX : s == "y" ? kFixY : s == "z" ? kFixZ : 0;
    if (bit != 0 && (bits & bit)) throw InputError(p, "\"" + s + "\" is given twice");
    if (s == "x")
      bits |= kFixX;
    else if (s == "y")
      bits |= kFixY;
    else if (s == "z")
      bits |= kFixZ;
    else
      throw InputError(p, "unknown component \"" + s + "\" (expected \"x\", \"y\" or \"z\")");
  }
  return bits;
}

void parse_inner_model(ObjectReader& r, solver::Fit& fit, double& stabilisation) {
  fit = r.string("fit", "linear", {"linear", "quadratic"}) == "quadratic" ? solver::Fit::quadratic
                                                                          : solver::Fit::linear;
  stabilisation =
      r.number("stabilisation",
               fit == solver::Fit::quadratic ? solver::kQuadraticStabilisation : stabilisation);
  if (!(stabilisation >= 0 && stabilisation <= 100))
    throw InputError(r.at("stabilisation"), "must lie in [0, 100]");
}

Material parse_material(const json& v, const std::string& path) {
  ObjectReader m(v, path);
  Material out;
  out.youngs_modulus = m.number("E");
  out.poisson_ratio = m.number("poisson");
  out.density = m.number("density");
  m.finish();
  // ranges of real materials (foams to diamond), so that no product of them overflows
  if (!(out.youngs_modulus > 0)) throw InputError(path + "/E", "must be > 0 [Pa]");
  if (!(out.youngs_modulus >= 1 && out.youngs_modulus <= 1e14))
    throw InputError(path + "/E", "must lie in [1, 1e14] Pa (rubber 1e6, steel 2.1e11)");
  if (!(out.poisson_ratio > -1 && out.poisson_ratio < 0.5))
    throw InputError(path + "/poisson", "must lie in (-1, 0.5)");
  if (!(out.poisson_ratio <= 0.49))
    throw InputError(path + "/poisson",
                     "must be at most 0.49: the particle model locks for nearly incompressible "
                     "materials");
  if (!(out.density > 0)) throw InputError(path + "/density", "must be > 0 [kg/m^3]");
  if (!(out.density >= 1e-3 && out.density <= 1e6))
    throw InputError(path + "/density", "must lie in [1e-3, 1e6] kg/m^3 (steel 7850)");
  return out;
}

AnalysisCase parse_case(const json& doc, const std::filesystem::path& file) {
  AnalysisCase c;
  c.file = file;
  ObjectReader root(doc, "");
  c.name = root.string("name", file.stem().string());
  root.string("description", "");
  root.string("$schema", "");  // the schema an editor validates the file against

  {  // material
    const json* mj = root.get("material");
    if (!mj) throw InputError("/material", "missing required object");
    c.material = parse_material(*mj, "/material");
  }
  {  // lattice
    const json* lj = root.get("lattice");
    if (!lj) throw InputError("/lattice", "missing required object");
    ObjectReader l(*lj, "/lattice");
    c.l0 = l.number("l0");
    if (!(c.l0 > 0)) throw InputError("/lattice/l0", "must be > 0 [m]");
    c.re_factor = l.number("re_factor", 2.1);
    if (!(c.re_factor > 1 && c.re_factor < 6))
      throw InputError("/lattice/re_factor", "must lie in (1, 6)");
    c.refinement = static_cast<int>(l.integer("refinement", 1));
    if (c.refinement < 1 || c.refinement > 4)
      throw InputError("/lattice/refinement", "must be 1, 2, 3 or 4");
    c.l0 /= c.refinement;
    parse_inner_model(l, c.fit, c.stabilisation);
    const json& boxes = l.array("boxes");
    check_count(boxes, 10000, "/lattice/boxes");
    for (size_t k = 0; k < boxes.size(); ++k) {
      const std::string p = "/lattice/boxes/" + std::to_string(k);
      ObjectReader b(boxes[k], p);
      Box box;
      box.lo = b.vector3("min");
      box.hi = b.vector3("max");
      b.finish();
      if ((box.hi.array() <= box.lo.array()).any())
        throw InputError(p, "max must exceed min in every component");
      c.boxes.push_back(box);
    }
    l.finish();
  }
  if (const json* cj = root.get("constraints")) {
    if (!cj->is_array()) throw InputError("/constraints", "expected an array");
    check_count(*cj, 10000, "/constraints");
    for (size_t k = 0; k < cj->size(); ++k) {
      const std::string p = "/constraints/" + std::to_string(k);
      ObjectReader r((*cj)[k], p);
      ConstraintSpec s;
      s.path = p;
      const json* reg = r.get("region");
      if (!reg) throw InputError(p + "/region", "missing required object");
      s.region = read_region(*reg, p + "/region");
      const json* fix = r.get("fix");
      if (!fix) throw InputError(p + "/fix", "missing required array");
      s.fix = parse_fix(*fix, p + "/fix");
      read_face(r, s.face_axis, s.face_side);
      r.finish();
      c.constraints.push_back(s);
    }
  }
  if (const json* lj = root.get("loads")) {
    if (!lj->is_array()) throw InputError("/loads", "expected an array");
    check_count(*lj, 10000, "/loads");
    for (size_t k = 0; k < lj->size(); ++k) {
      const std::string p = "/loads/" + std::to_string(k);
      ObjectReader r((*lj)[k], p);
      LoadSpec s;
      s.path = p;
      const json* reg = r.get("region");
      if (!reg) throw InputError(p + "/region", "missing required object");
      s.region = read_region(*reg, p + "/region");
      s.force = r.vector3("force");
      read_face(r, s.face_axis, s.face_side);
      r.finish();
      c.loads.push_back(s);
    }
  }
  if (const json* sj = root.get("solver")) {
    ObjectReader s(*sj, "/solver");
    const std::string st =
        s.string("strategy", "newton", {"relaxation", "load_increment", "newton", "fire", "adr"});
    c.solver.strategy = st == "relaxation"       ? Strategy::relaxation
                        : st == "load_increment" ? Strategy::load_increment
                        : st == "fire"           ? Strategy::fire
                        : st == "adr"            ? Strategy::adr
                                                 : Strategy::newton;
    c.solver.alpha = s.optional_number("alpha");
    if (c.solver.alpha && !(*c.solver.alpha > 0)) throw InputError("/solver/alpha", "must be > 0");
    c.solver.nu = s.optional_number("viscosity");
    if (c.solver.nu && !(*c.solver.nu >= 0))
      throw InputError("/solver/viscosity", "must be >= 0 [m^2/s]");
    c.solver.tolerance = s.number("tolerance", 1e-6);
    if (!(c.solver.tolerance > 0 && c.solver.tolerance < 1))
      throw InputError("/solver/tolerance", "must lie in (0, 1)");
    c.solver.max_steps = s.integer("max_steps", c.solver.max_steps);
    if (c.solver.max_steps < 1) throw InputError("/solver/max_steps", "must be >= 1");
    c.solver.ramp_time = s.number("ramp_time", 0.0);
    if (!(c.solver.ramp_time >= 0)) throw InputError("/solver/ramp_time", "must be >= 0 [s]");
    c.solver.threads = static_cast<int>(s.integer("threads", 0));
    {
      const std::string p =
          s.string("preconditioner", "multigrid", {"multigrid", "block_jacobi", "none"});
      c.solver.preconditioner = p == "multigrid"      ? Preconditioner::multigrid
                                : p == "block_jacobi" ? Preconditioner::block_jacobi
                                                      : Preconditioner::none;
      const std::string mc = s.string("multigrid_cycle", "automatic", {"automatic", "v", "w"});
      c.solver.multigrid_cycle = mc == "v"   ? solver::MultigridCycle::v
                                 : mc == "w" ? solver::MultigridCycle::w
                                             : solver::MultigridCycle::automatic;
    }
    s.finish();
  }
  if (const json* oj = root.get("output")) {
    ObjectReader o(*oj, "/output");
    c.output.history_interval = o.integer("history_interval", 100);
    if (c.output.history_interval < 1) throw InputError("/output/history_interval", "must be >= 1");
    c.output.vtu_interval = o.integer("vtu_interval", 0);
    if (const json* pj = o.get("probes")) {
      if (!pj->is_array()) throw InputError("/output/probes", "expected an array");
      check_count(*pj, 1000, "/output/probes");
      for (size_t k = 0; k < pj->size(); ++k) {
        const std::string p = "/output/probes/" + std::to_string(k);
        ObjectReader r((*pj)[k], p);
        ProbeSpec pr;
        pr.path = p;
        pr.name = r.string("name", "probe" + std::to_string(k));
        const std::string q = r.string("quantity", "displacement", {"displacement", "stress"});
        pr.quantity =
            q == "displacement" ? ProbeSpec::Quantity::displacement : ProbeSpec::Quantity::stress;
        if (!r.has("component")) throw InputError(p + "/component", "missing required string");
        read_component(pr, r.string("component", ""), p + "/component");
        const json* reg = r.get("region");
        if (!reg) throw InputError(p + "/region", "missing required object");
        pr.region = read_region(*reg, p + "/region");
        r.finish();
        c.output.probes.push_back(pr);
      }
    }
    o.finish();
  }
  root.finish();
  return c;
}

AnalysisCase load_case(const std::filesystem::path& file) {
  return parse_case(read_json_file(file.string()), file);
}

}  // namespace hmps::io
