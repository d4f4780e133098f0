#include "domain_format.hpp"

#include <algorithm>
#include <cmath>

#include "case_format.hpp"
#include "json.hpp"

namespace hmps::io {

using nlohmann::json;

namespace {

int read_axis(const std::string& a, const std::string& path) {
  if (a == "x") return 0;
  if (a == "y") return 1;
  if (a == "z") return 2;
  throw InputError(path, "expected \"x\", \"y\" or \"z\"");
}

// a region: {"box": {min, max}}, {"point": [..]}, {"plane": {axis, at}} or
// {"face": {body, side}} (side "-x", "+x", ...; the body must be an earlier box body)
SelectBox read_select_box_impl(const json& v, const std::string& path, double scale,
                               const std::vector<Body>& bodies) {
  ObjectReader r(v, path);
  SelectBox s;
  int kinds = 0;
  if (const json* b = r.get("box")) {
    ++kinds;
    ObjectReader q(*b, path + "/box");
    s.kind = SelectBox::Kind::box;
    s.lo = q.vector3("min") * scale;
    s.hi = q.vector3("max") * scale;
    q.finish();
    if ((s.hi.array() <= s.lo.array()).any())
      throw InputError(path + "/box", "max must exceed min in every component");
  }
  if (r.has("point")) {
    ++kinds;
    s.kind = SelectBox::Kind::point;
    s.point = r.vector3("point") * scale;
  }
  if (const json* p = r.get("plane")) {
    ++kinds;
    ObjectReader q(*p, path + "/plane");
    s.kind = SelectBox::Kind::plane;
    s.axis = read_axis(q.string("axis", ""), path + "/plane/axis");
    s.at = q.number("at") * scale;
    q.finish();
  }
  if (const json* f = r.get("face")) {
    ++kinds;
    ObjectReader q(*f, path + "/face");
    s.kind = SelectBox::Kind::face;
    const std::string name = q.string("body", "");
    const std::string side = q.string("side", "", {"-x", "+x", "-y", "+y", "-z", "+z"});
    q.finish();
    auto it =
        std::find_if(bodies.begin(), bodies.end(), [&](const Body& b) { return b.name == name; });
    if (it == bodies.end()) throw InputError(path + "/face/body", "no body named \"" + name + "\"");
    if (it->shape != Shape::box)
      throw InputError(path + "/face/body", "faces are defined for box bodies only");
    s.axis = read_axis(side.substr(1), path + "/face/side");
    s.side = side[0] == '-' ? -1 : 1;
    s.lo = it->lo;
    s.hi = it->hi;
  }
  if (kinds != 1)
    throw InputError(path, "expected exactly one of \"box\", \"point\", \"plane\", \"face\"");
  r.finish();
  return s;
}

double positive(ObjectReader& r, const std::string& key, double scale) {
  const double v = r.number(key);
  if (!(v > 0)) throw InputError(r.at(key), "must be > 0");
  return v * scale;
}

}  // namespace

SelectBox read_select_box(const json& v, const std::string& path, double scale,
                          const std::vector<Body>& bodies) {
  return read_select_box_impl(v, path, scale, bodies);
}

Domain load_domain(const std::filesystem::path& file) {
  return parse_domain(read_json_file(file.string()), file);
}

Domain parse_domain(const json& doc, const std::filesystem::path& file) {
  Domain d;
  d.file = file;
  d.document = doc;
  ObjectReader root(doc, "");
  d.name = root.string("name", safe_name(file.stem().string()));
  check_name(d.name, "/name");
  root.string("description", "");
  root.string("$schema", "");  // the schema an editor validates the file against
  d.units = root.string("units", "m", {"m", "mm"});
  const double s = d.units == "mm" ? 1e-3 : 1.0;
  d.unit_scale = s;
  d.l0 = positive(root, "l0", s);
  {
    const json* mj = root.get("material");
    if (!mj) throw InputError("/material", "missing required object");
    d.material = parse_material(*mj, "/material");
  }
  const json& bodies = root.array("bodies");
  check_count(bodies, 10000, "/bodies");
  if (bodies.empty()) throw InputError("/bodies", "the domain has no body");
  for (size_t k = 0; k < bodies.size(); ++k) {
    const std::string p = "/bodies/" + std::to_string(k);
    ObjectReader r(bodies[k], p);
    Body b;
    b.path = p;
    b.name = r.string("name", "body" + std::to_string(k));
    check_name(b.name, p + "/name");
    for (const Body& e : d.bodies)
      if (e.name == b.name)
        throw InputError(p + "/name", "another body (" + e.path + ") has the name \"" + b.name +
                                          "\"; faces refer to bodies by name");
    const std::string role = r.string("role", "design", {"design", "non-design", "void"});
    b.role = role == "design" ? Role::design : role == "void" ? Role::void_ : Role::non_design;
    b.op = r.string("op", "add", {"add", "subtract"}) == "add" ? Op::add : Op::subtract;
    int shapes = 0;
    if (const json* v = r.get("box")) {
      ++shapes;
      b.shape = Shape::box;
      ObjectReader q(*v, p + "/box");
      b.lo = q.vector3("min") * s;
      b.hi = q.vector3("max") * s;
      q.finish();
      if ((b.hi.array() <= b.lo.array()).any())
        throw InputError(p + "/box", "max must exceed min in every component");
    }
    if (const json* v = r.get("sphere")) {
      ++shapes;
      b.shape = Shape::sphere;
      ObjectReader q(*v, p + "/sphere");
      b.center = q.vector3("center") * s;
      b.radius = positive(q, "radius", s);
      q.finish();
    }
    if (const json* v = r.get("cylinder")) {
      ++shapes;
      b.shape = Shape::cylinder;
      ObjectReader q(*v, p + "/cylinder");
      b.p0 = q.vector3("p0") * s;
      b.p1 = q.vector3("p1") * s;
      b.radius = positive(q, "radius", s);
      q.finish();
      if ((b.p1 - b.p0).norm() <= 0) throw InputError(p + "/cylinder", "p0 and p1 coincide");
    }
    if (const json* v = r.get("stl")) {
      ++shapes;
      b.shape = Shape::stl;
      if (!v->is_string()) throw InputError(p + "/stl", "expected a file name");
      b.stl = std::filesystem::path(v->get<std::string>());
      if (b.stl.is_relative()) b.stl = file.parent_path() / b.stl;
      b.stl_scale = s;
    }
    if (shapes != 1)
      throw InputError(p,
                       "expected exactly one shape: \"box\", \"sphere\", \"cylinder\" or \"stl\"");
    r.finish();
    d.bodies.push_back(b);
  }
  if (const json* sj = root.get("supports")) {
    if (!sj->is_array()) throw InputError("/supports", "expected an array");
    check_count(*sj, 10000, "/supports");
    for (size_t k = 0; k < sj->size(); ++k) {
      const std::string p = "/supports/" + std::to_string(k);
      ObjectReader r((*sj)[k], p);
      Support sp;
      sp.path = p;
      sp.name = r.string("name", "support" + std::to_string(k));
      check_name(sp.name, p + "/name");
      const json* reg = r.get("region");
      if (!reg) throw InputError(p + "/region", "missing required object");
      sp.region = read_select_box(*reg, p + "/region", s, d.bodies);
      const json* fix = r.get("fix");
      if (!fix) throw InputError(p + "/fix", "missing required array");
      sp.fix = parse_fix(*fix, p + "/fix");
      r.finish();
      d.supports.push_back(sp);
    }
  }
  if (const json* lj = root.get("load_cases")) {
    if (!lj->is_array()) throw InputError("/load_cases", "expected an array");
    check_count(*lj, 64, "/load_cases");  // each is a solve per iteration
    for (size_t k = 0; k < lj->size(); ++k) {
      const std::string p = "/load_cases/" + std::to_string(k);
      ObjectReader r((*lj)[k], p);
      LoadCase lc;
      lc.path = p;
      lc.name = r.string("name", "case" + std::to_string(k));
      check_name(lc.name, p + "/name");
      for (const LoadCase& e : d.load_cases)
        if (e.name == lc.name)
          throw InputError(p + "/name", "another load case (" + e.path + ") has the name \"" +
                                            lc.name + "\"; outputs name the cases");
      lc.weight = r.number("weight", 1.0);
      if (!(lc.weight > 0)) throw InputError(p + "/weight", "must be > 0");
      if (!(lc.weight >= 1e-6 && lc.weight <= 1e6))
        throw InputError(p + "/weight", "must lie in [1e-6, 1e6] (weights are relative)");
      if (const json* sw = r.get("self_weight")) {
        if (!sw->is_boolean()) throw InputError(p + "/self_weight", "expected true or false");
        lc.self_weight = sw->get<bool>();
      }
      if (const json* ls = r.get("loads")) {
        if (!ls->is_array()) throw InputError(p + "/loads", "expected an array");
        check_count(*ls, 10000, p + "/loads");
        for (size_t q = 0; q < ls->size(); ++q) {
          const std::string lp = p + "/loads/" + std::to_string(q);
          ObjectReader lr((*ls)[q], lp);
          Load l;
          l.path = lp;
          const json* reg = lr.get("region");
          if (!reg) throw InputError(lp + "/region", "missing required object");
          l.region = read_select_box(*reg, lp + "/region", s, d.bodies);
          l.force = lr.vector3("force");
          lr.finish();
          lc.loads.push_back(l);
        }
      }
      if (lc.loads.empty() && !lc.self_weight)
        throw InputError(p, "the load case has no load and no self-weight");
      r.finish();
      d.load_cases.push_back(lc);
    }
  }
  if (const json* sj = root.get("symmetry")) {
    d.symmetry_auto = false;
    if (!sj->is_array()) throw InputError("/symmetry", "expected an array");
    for (size_t k = 0; k < sj->size(); ++k) {
      const std::string p = "/symmetry/" + std::to_string(k);
      ObjectReader r((*sj)[k], p);
      SymmetryPlane sp;
      sp.path = p;
      sp.axis = read_axis(r.string("axis", ""), p + "/axis");
      sp.at = r.number("at") * s;
      r.finish();
      // the mirror of a lattice centre must be a lattice centre: at on a face or centre plane
      const double q = 2 * sp.at / d.l0;
      if (std::abs(q - std::round(q)) > 1e-6)
        throw InputError(p + "/at", "must lie on a lattice plane (a multiple of l0/2)");
      for (const SymmetryPlane& q2 : d.symmetry)
        if (q2.axis == sp.axis)
          throw InputError(p + "/axis", "a second symmetry plane on the same axis as " + q2.path);
      d.symmetry.push_back(sp);
    }
  }
  if (const json* fj = root.get("form_finding")) d.form_finding = *fj;
  root.finish();
  return d;
}

}  // namespace hmps::io
